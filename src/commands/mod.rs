//! One module per command. Each takes its plain config (crate::config), prints its report and
//! returns `Err` for a non-zero exit: bad input (exit 2) or failed work (exit 1).

/// `println!` for the commands' reports, through [`print_out`].
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::commands::print_out(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` for the commands' notes, through [`print_err`].
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::commands::print_err(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub mod compare;
pub mod plan;
pub mod plot;
pub mod progress;
pub mod simulate;
pub mod sweep;

/// Writes a report to stdout. One that cannot be written (its reader stopped reading:
/// `rpl plan … | head -1`) is dropped: the work goes on, its files are written and the exit code
/// is the work's (docs/scripting.md, "Exit codes"), where `print!` would panic.
pub fn print_out(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_fmt(args);
}

/// [`print_out`] for stderr: notes, warnings and the error line.
pub fn print_err(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let _ = std::io::stderr().lock().write_fmt(args);
}
