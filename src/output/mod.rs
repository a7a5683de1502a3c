//! The output layer: CSV files (the only layer that touches the csv crate), comparisons and plots.

pub mod atomic;
pub mod compare;
pub mod csv_io;
pub mod journal;
pub mod plot;
pub mod simulation;
