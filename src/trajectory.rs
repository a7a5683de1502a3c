//! A planned (or simulated) motion sampled on the output grid, and the per-run summary figures.
//! Planners fill these; the output layer writes them as `trajectory.csv` and `summary.csv`
//! (docs/outputs.md), and reads them back for `compare`, `plot` and `simulate`.
//!
//! A planner hands its rows, in time order and as they are produced, to a [`SampleSink`] opened
//! by the [`SinkFactory`] of its options: [`Collect`] keeps them as a [`Trajectory`] (the
//! library's default), the output layer streams them to trajectory.csv, [`Discard`] drops them
//! (a sweep wants the summary only). The summary figures are accumulated as the rows pass.

use std::any::Any;
use std::fmt;
use std::sync::Arc;

use crate::error::Result;
use crate::plan::PlannerKind;

/// One row of trajectory.csv. SI units: s, rad, rad/s, rad/s², N·m, m, m/s, J, W.
///
/// The row's vectors are held one after the other in one buffer, in the columns' order
/// (docs/outputs.md): θ, θ̇, θ̈, τ (n each), ζ̇, the base's frame, then each end-effector's frame.
/// A row is one allocation, whatever the number of arms.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// s
    pub t: f64,
    /// J, system kinetic energy
    pub ke: f64,
    /// W, Σ τ_i θ̇_i
    pub power: f64,
    /// J, cumulative ∫ Σ|τ_i θ̇_i| dt (trapezoid)
    pub energy: f64,
    /// θ | θ̇ | θ̈ | τ | ζ̇ | base | ee_1 … ee_A
    values: Vec<f64>,
    /// n, the number of joints
    n_joints: usize,
    /// the number of ζ̇ components
    n_zeta: usize,
    /// values per frame
    frame_len: usize,
}

/// A row's vectors apart, for building a [`Sample`] from named parts (readers, tests).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampleParts {
    /// s
    pub t: f64,
    /// rad, joint angles θ (n)
    pub q: Vec<f64>,
    /// rad/s, θ̇ (n)
    pub dq: Vec<f64>,
    /// rad/s², θ̈ (n)
    pub ddq: Vec<f64>,
    /// N·m, joint torques (n)
    pub tau: Vec<f64>,
    /// rad/s, ζ̇ (ang·A)
    pub zeta: Vec<f64>,
    /// the base's frame, in the columns of [`Space::frame_columns`]
    pub base: Vec<f64>,
    /// per arm: the end-effector's frame, in the same columns
    pub ee: Vec<Vec<f64>>,
    /// J
    pub ke: f64,
    /// W
    pub power: f64,
    /// J
    pub energy: f64,
}

/// A row's vectors, writable in place: what a sampler fills ([`Sample::zeroed`]).
#[derive(Debug)]
pub struct SampleMut<'a> {
    pub q: &'a mut [f64],
    pub dq: &'a mut [f64],
    pub ddq: &'a mut [f64],
    pub tau: &'a mut [f64],
    pub zeta: &'a mut [f64],
    pub base: &'a mut [f64],
    /// the end-effectors' frames, one after the other
    pub ee: &'a mut [f64],
}

impl From<SampleParts> for Sample {
    /// Panics when `q`, `dq`, `ddq` and `tau` differ in length, or the frames do, or the base
    /// frame is empty.
    fn from(p: SampleParts) -> Sample {
        let (n, frame) = (p.q.len(), p.base.len());
        assert!(
            [p.dq.len(), p.ddq.len(), p.tau.len()].iter().all(|&l| l == n)
                && frame > 0
                && p.ee.iter().all(|e| e.len() == frame),
            "a sample's joint vectors, and its frames, have one length each"
        );
        let mut values = Vec::with_capacity(4 * n + p.zeta.len() + frame * (1 + p.ee.len()));
        for part in [&p.q, &p.dq, &p.ddq, &p.tau, &p.zeta, &p.base].into_iter().chain(&p.ee) {
            values.extend_from_slice(part);
        }
        Sample {
            t: p.t,
            ke: p.ke,
            power: p.power,
            energy: p.energy,
            values,
            n_joints: n,
            n_zeta: p.zeta.len(),
            frame_len: frame,
        }
    }
}

impl Sample {
    /// A row at `t` of `n` joints, `n_arms` arms and `space`'s frames, every value 0.
    pub fn zeroed(t: f64, n: usize, n_arms: usize, space: Space) -> Sample {
        let (zeta, frame) = (n_arms * space.zeta_per_arm(), space.frame_len());
        Sample {
            t,
            ke: 0.0,
            power: 0.0,
            energy: 0.0,
            values: vec![0.0; 4 * n + zeta + frame * (1 + n_arms)],
            n_joints: n,
            n_zeta: zeta,
            frame_len: frame,
        }
    }

    /// A row from its t, then its vectors in the columns' order (θ, θ̇, θ̈, τ, ζ̇, base, each
    /// end-effector), then KE, power and energy: a row of trajectory.csv as read. `None` when
    /// `values` does not hold `n` joints, `zeta` ζ̇ components and whole frames of `frame`.
    pub fn from_columns(
        t: f64,
        values: Vec<f64>,
        [n, zeta, frame]: [usize; 3],
        [ke, power, energy]: [f64; 3],
    ) -> Option<Sample> {
        let frames = values.len().checked_sub(4 * n + zeta)?;
        (frame > 0 && frames % frame == 0 && frames >= frame).then_some(Sample {
            t,
            ke,
            power,
            energy,
            values,
            n_joints: n,
            n_zeta: zeta,
            frame_len: frame,
        })
    }

    /// rad, joint angles θ (n)
    pub fn q(&self) -> &[f64] {
        &self.values[..self.n_joints]
    }

    /// rad/s, θ̇ (n)
    pub fn dq(&self) -> &[f64] {
        &self.values[self.n_joints..2 * self.n_joints]
    }

    /// rad/s², θ̈, the exact time derivative of the planned rates (n)
    pub fn ddq(&self) -> &[f64] {
        &self.values[2 * self.n_joints..3 * self.n_joints]
    }

    /// N·m, joint torques from the free-floating inverse dynamics (n)
    pub fn tau(&self) -> &[f64] {
        &self.values[3 * self.n_joints..4 * self.n_joints]
    }

    /// rad/s, the ζ̇ the planner used (ang·A: one per arm planar, three per arm spatial)
    pub fn zeta(&self) -> &[f64] {
        &self.values[4 * self.n_joints..4 * self.n_joints + self.n_zeta]
    }

    /// The base's frame, in the columns of [`Space::frame_columns`]: planar [x (m), y (m),
    /// angle (rad), vx (m/s), vy (m/s), rate ω0 (rad/s)]
    pub fn base(&self) -> &[f64] {
        let at = 4 * self.n_joints + self.n_zeta;
        &self.values[at..at + self.frame_len]
    }

    /// Arm `k`'s end-effector frame, in the base's columns. Panics past the last arm.
    pub fn ee(&self, k: usize) -> &[f64] {
        let at = 4 * self.n_joints + self.n_zeta + (k + 1) * self.frame_len;
        &self.values[at..at + self.frame_len]
    }

    /// The end-effectors' frames, arm by arm.
    pub fn ees(&self) -> std::slice::ChunksExact<'_, f64> {
        self.ee_values().chunks_exact(self.frame_len)
    }

    /// The end-effectors' frames one after the other (A frames).
    pub fn ee_values(&self) -> &[f64] {
        &self.values[4 * self.n_joints + self.n_zeta + self.frame_len..]
    }

    /// The number of arms (end-effector frames).
    pub fn n_arms(&self) -> usize {
        (self.values.len() - 4 * self.n_joints - self.n_zeta) / self.frame_len - 1
    }

    /// Every vector value in the columns' order: θ, θ̇, θ̈, τ, ζ̇, base, each end-effector.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The row's vectors, writable.
    pub fn parts_mut(&mut self) -> SampleMut<'_> {
        let (n, zeta, frame) = (self.n_joints, self.n_zeta, self.frame_len);
        let (q, rest) = self.values.split_at_mut(n);
        let (dq, rest) = rest.split_at_mut(n);
        let (ddq, rest) = rest.split_at_mut(n);
        let (tau, rest) = rest.split_at_mut(n);
        let (zeta, rest) = rest.split_at_mut(zeta);
        let (base, ee) = rest.split_at_mut(frame);
        SampleMut { q, dq, ddq, tau, zeta, base, ee }
    }

    /// The row's vectors apart.
    pub fn to_parts(&self) -> SampleParts {
        SampleParts {
            t: self.t,
            q: self.q().to_vec(),
            dq: self.dq().to_vec(),
            ddq: self.ddq().to_vec(),
            tau: self.tau().to_vec(),
            zeta: self.zeta().to_vec(),
            base: self.base().to_vec(),
            ee: self.ees().map(<[f64]>::to_vec).collect(),
            ke: self.ke,
            power: self.power,
            energy: self.energy,
        }
    }

    /// Makes the frames' quaternions (spatial rows) hemisphere-continuous with `prev`, the
    /// quaternions of the row before (empty at t = 0, where qw ≥ 0 is kept), by flipping the sign
    /// of any that points away from its predecessor; `prev` becomes this row's.
    pub fn continue_quaternions(&mut self, space: Space, prev: &mut Vec<[f64; 4]>) {
        if space != Space::Spatial {
            return;
        }
        let at = 4 * self.n_joints + self.n_zeta;
        let frames = self.values[at..].chunks_exact_mut(self.frame_len);
        let first = prev.is_empty();
        for (i, frame) in frames.enumerate() {
            let q = &mut frame[3..7];
            if first {
                if q[0] < 0.0 {
                    q.iter_mut().for_each(|x| *x = -*x);
                }
                prev.push([q[0], q[1], q[2], q[3]]);
                continue;
            }
            let p = prev[i];
            if q.iter().zip(&p).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
                q.iter_mut().for_each(|x| *x = -*x);
            }
            prev[i] = [q[0], q[1], q[2], q[3]];
        }
    }
}

/// Which kind of robot a trajectory's frame columns describe (docs/outputs.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Space {
    /// x, y, angle, vx, vy, rate per frame; one ζ̇ component per arm
    #[default]
    Planar,
    /// x, y, z, the unit quaternion qw, qx, qy, qz, vx, vy, vz, wx, wy, wz per frame; three ζ̇
    /// components per arm
    Spatial,
}

impl Space {
    /// The columns of one frame (the base, or an end-effector), unprefixed.
    pub const fn frame_columns(self) -> &'static [&'static str] {
        match self {
            Space::Planar => &["x", "y", "angle", "vx", "vy", "rate"],
            Space::Spatial => {
                &["x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"]
            }
        }
    }

    /// Values per frame.
    pub const fn frame_len(self) -> usize {
        self.frame_columns().len()
    }

    /// ζ̇ components per arm.
    pub const fn zeta_per_arm(self) -> usize {
        match self {
            Space::Planar => 1,
            Space::Spatial => 3,
        }
    }

    /// m, a frame's position coordinates.
    pub fn position(self, frame: &[f64]) -> &[f64] {
        match self {
            Space::Planar => &frame[0..2],
            Space::Spatial => &frame[0..3],
        }
    }

    /// m/s, a frame's velocity coordinates.
    pub fn velocity(self, frame: &[f64]) -> &[f64] {
        match self {
            Space::Planar => &frame[3..5],
            Space::Spatial => &frame[7..10],
        }
    }

    /// rad/s, the magnitude of a frame's angular velocity.
    pub fn angular_speed(self, frame: &[f64]) -> f64 {
        match self {
            Space::Planar => frame[5].abs(),
            Space::Spatial => frame[10..13].iter().map(|w| w * w).sum::<f64>().sqrt(),
        }
    }
}

/// A whole sampled motion: `samples` rows evenly spaced from t = 0 to t = T inclusive.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    pub n_joints: usize,
    pub n_arms: usize,
    pub space: Space,
    pub samples: Vec<Sample>,
}

impl Trajectory {
    /// No samples yet.
    pub fn empty(n_joints: usize, n_arms: usize, space: Space) -> Trajectory {
        Trajectory { n_joints, n_arms, space, samples: Vec::new() }
    }
}

/// Where the rows of one plan go, in time order, as they are produced.
pub trait SampleSink: Send {
    /// The next row.
    fn push(&mut self, sample: Sample) -> Result<()>;

    /// Work on each row that does not depend on the rows before it, done on the thread that
    /// sampled the row, beside the integration (a file formats the row's text there). None, the
    /// default: every row comes through [`SampleSink::push`] alone.
    fn preparer(&self) -> Option<Arc<dyn RowPreparer>> {
        None
    }

    /// The next row, with what [`SampleSink::preparer`]'s preparer made of it.
    fn push_prepared(&mut self, sample: Sample, prepared: Vec<u8>) -> Result<()> {
        let _ = prepared;
        self.push(sample)
    }

    /// The sink itself, for the code that opened it to take it back (a file to commit).
    fn into_any(self: Box<Self>) -> Box<dyn Any + Send>;
}

/// Prepares a row for its sink before the rows before it are known: everything but the running
/// actuator energy (summed in time order) and, for a spatial row, the quaternion signs (chosen
/// for continuity with the row before). None leaves the whole row to [`SampleSink::push`].
pub trait RowPreparer: Send + Sync {
    fn prepare(&self, sample: &Sample) -> Option<Vec<u8>>;
}

/// Opens a sink for each plan a planner produces. A planner that tries several plans (the
/// optimal planner's refinements) writes each into a sink of its own and keeps one; the others
/// are dropped.
pub trait SinkFactory: Send + Sync {
    fn open(&self, n_joints: usize, n_arms: usize, space: Space) -> Result<Box<dyn SampleSink>>;
}

/// Keeps every row: a [`Trajectory`] (the library's default).
#[derive(Debug, Clone, Copy, Default)]
pub struct Collect;

/// Keeps no row.
#[derive(Debug, Clone, Copy, Default)]
pub struct Discard;

impl SampleSink for Trajectory {
    fn push(&mut self, sample: Sample) -> Result<()> {
        self.samples.push(sample);
        Ok(())
    }

    fn into_any(self: Box<Self>) -> Box<dyn Any + Send> {
        self
    }
}

impl SinkFactory for Collect {
    fn open(&self, n_joints: usize, n_arms: usize, space: Space) -> Result<Box<dyn SampleSink>> {
        Ok(Box::new(Trajectory::empty(n_joints, n_arms, space)))
    }
}

impl SampleSink for Discard {
    fn push(&mut self, _: Sample) -> Result<()> {
        Ok(())
    }

    fn into_any(self: Box<Self>) -> Box<dyn Any + Send> {
        self
    }
}

impl SinkFactory for Discard {
    fn open(&self, _: usize, _: usize, _: Space) -> Result<Box<dyn SampleSink>> {
        Ok(Box::new(Discard))
    }
}

/// The outcome of a planner run: the `status` column of summary.csv (docs/outputs.md, "Status
/// words and exit codes"). [`Status::as_str`] is the word written; [`Status::parse`] reads it
/// back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// planned, every bound met (nominal, local)
    Ok,
    /// the SQP met its tolerance and the written plan meets every bound (optimal)
    Converged,
    /// `optimal.max_iterations` reached before convergence
    MaxIterations,
    /// the bounds cannot all be met
    Infeasible,
    /// a numerical breakdown, or a non-finite figure in the plan
    NumericalError,
    /// an arm is stretched or folded (its attitude-fixed linear rows near rank loss)
    SingularJacobian,
    /// no reactionless joint motion moves the end-effectors as asked (C near rank loss)
    SingularDependent,
    /// ζ̇ no longer fixes the motion (J_ω N near rank loss); the robot itself is regular
    DegenerateZetaLaw,
    /// the written plan breaks a joint limit, `zeta_bound` or `joint_rate_limit`
    LimitViolated,
}

impl Status {
    /// Every status, in the order of docs/outputs.md's table.
    pub const ALL: [Status; 9] = [
        Status::Ok,
        Status::Converged,
        Status::MaxIterations,
        Status::Infeasible,
        Status::NumericalError,
        Status::SingularJacobian,
        Status::SingularDependent,
        Status::DegenerateZetaLaw,
        Status::LimitViolated,
    ];

    /// The word written to summary.csv and printed in messages.
    pub const fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Converged => "converged",
            Status::MaxIterations => "max_iterations",
            Status::Infeasible => "infeasible",
            Status::NumericalError => "numerical_error",
            Status::SingularJacobian => "singular_jacobian",
            Status::SingularDependent => "singular_dependent",
            Status::DegenerateZetaLaw => "degenerate_zeta_law",
            Status::LimitViolated => "limit_violated",
        }
    }

    /// The status written as `word`, if `word` is one.
    pub fn parse(word: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|s| s.as_str() == word)
    }

    /// True for a plan that met everything asked of it (`ok`, `converged`).
    pub fn is_success(self) -> bool {
        matches!(self, Status::Ok | Status::Converged)
    }
}

impl fmt::Display for Status {
    /// The word, padded like a string (`{:<18}`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.as_str())
    }
}

/// Compares with the word (`status == "ok"`), as a script reading summary.csv would.
impl PartialEq<&str> for Status {
    fn eq(&self, word: &&str) -> bool {
        self.as_str() == *word
    }
}

/// One row of summary.csv (docs/outputs.md#summarycsv). Numeric fields are `None` for a run that failed
/// before it produced a plan; they are written as empty fields, never as NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub scenario: String,
    pub planner: PlannerKind,
    pub status: Status,
    /// s
    pub horizon: f64,
    /// the planner's cost: J of docs/model.md §6 for optimal, ke_integral otherwise
    pub objective: Option<f64>,
    /// J·s
    pub ke_integral: Option<f64>,
    /// J
    pub actuator_energy: Option<f64>,
    /// W
    pub peak_power: Option<f64>,
    /// J
    pub final_ke: Option<f64>,
    /// rad/s
    pub max_base_rate: Option<f64>,
    /// m
    pub capture_pos_err: Option<f64>,
    /// m/s
    pub capture_vel_err: Option<f64>,
    /// rad/s
    pub peak_joint_rate: Option<f64>,
    /// s, wall time of the planner
    pub solve_seconds: f64,
    /// SQP iterations (0 for planners without iterations)
    pub iterations: usize,
}

impl Summary {
    /// The row of a run that produced no figures: its status, empty numeric fields.
    pub fn failed(
        scenario: &str,
        planner: PlannerKind,
        status: Status,
        horizon: f64,
        iterations: usize,
        solve_seconds: f64,
    ) -> Summary {
        Summary {
            scenario: scenario.to_string(),
            planner,
            status,
            horizon,
            objective: None,
            ke_integral: None,
            actuator_energy: None,
            peak_power: None,
            final_ke: None,
            max_base_rate: None,
            capture_pos_err: None,
            capture_vel_err: None,
            peak_joint_rate: None,
            solve_seconds,
            iterations,
        }
    }

    /// The column names of summary.csv, in order.
    pub const COLUMNS: [&'static str; 15] = [
        "scenario",
        "planner",
        "status",
        "horizon",
        "objective",
        "ke_integral",
        "actuator_energy",
        "peak_power",
        "final_ke",
        "max_base_rate",
        "capture_pos_err",
        "capture_vel_err",
        "peak_joint_rate",
        "solve_seconds",
        "iterations",
    ];
}

/// The column names of trajectory.csv for `n` joints and `a` arms of the robot kind `space`, in
/// order (docs/outputs.md#trajectorycsv).
pub fn trajectory_columns(n: usize, a: usize, space: Space) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for p in ["q", "dq", "ddq", "tau"] {
        c.extend((1..=n).map(|i| format!("{p}{i}")));
    }
    c.extend((1..=a * space.zeta_per_arm()).map(|k| format!("zeta{k}")));
    for s in space.frame_columns() {
        c.push(format!("base_{s}"));
    }
    for k in 1..=a {
        for s in space.frame_columns() {
            c.push(format!("ee{k}_{s}"));
        }
    }
    c.extend(["ke", "power", "energy"].map(String::from));
    c
}

#[cfg(test)]
mod tests {
    use super::{Sample, SampleParts, Space, Status};

    #[test]
    fn status_words_read_back_as_written() {
        let words = Status::ALL.map(Status::as_str);
        assert_eq!(
            words,
            [
                "ok",
                "converged",
                "max_iterations",
                "infeasible",
                "numerical_error",
                "singular_jacobian",
                "singular_dependent",
                "degenerate_zeta_law",
                "limit_violated",
            ]
        );
        for s in Status::ALL {
            assert_eq!(Status::parse(s.as_str()), Some(s));
            assert_eq!(s.to_string(), s.as_str());
            assert_eq!(s.is_success(), matches!(s, Status::Ok | Status::Converged), "{s}");
        }
        for word in ["OK", "ok ", "", "differ", "sweep_failed"] {
            assert_eq!(Status::parse(word), None, "{word:?}");
        }
        assert_eq!(format!("{:<18}|", Status::LimitViolated), "limit_violated    |");
        assert!(Status::Converged == "converged" && Status::Converged != "ok");
    }

    /// Each vector of a row lands where its accessor reads it, for both layouts: from named
    /// parts, written in place, and read back as columns.
    #[test]
    fn a_sample_keeps_each_vector_in_its_place() {
        for (space, n, a) in [(Space::Planar, 6, 2), (Space::Spatial, 14, 3), (Space::Planar, 3, 1)]
        {
            let (z, f) = (a * space.zeta_per_arm(), space.frame_len());
            let mut next = 0.0;
            let mut v = |len: usize| -> Vec<f64> {
                (0..len)
                    .map(|_| {
                        next += 1.0;
                        next
                    })
                    .collect()
            };
            let parts = SampleParts {
                t: 0.5,
                q: v(n),
                dq: v(n),
                ddq: v(n),
                tau: v(n),
                zeta: v(z),
                base: v(f),
                ee: (0..a).map(|_| v(f)).collect(),
                ke: 1.5,
                power: -2.0,
                energy: 3.0,
            };
            let s = Sample::from(parts.clone());
            assert_eq!(s.to_parts(), parts, "{space:?}");
            assert_eq!(
                (s.q(), s.dq(), s.ddq(), s.tau()),
                (&parts.q[..], &parts.dq[..], &parts.ddq[..], &parts.tau[..])
            );
            assert_eq!((s.zeta(), s.base(), s.n_arms()), (&parts.zeta[..], &parts.base[..], a));
            for k in 0..a {
                assert_eq!(s.ee(k), &parts.ee[k][..]);
            }
            // the values are the columns between t and ke, in order: 1, 2, 3, …
            let count = 4 * n + z + f * (1 + a);
            assert_eq!(s.values(), &(1..=count).map(|i| i as f64).collect::<Vec<_>>()[..]);
            assert_eq!(s.ee_values(), &s.values()[4 * n + z + f..]);

            let mut w = Sample::zeroed(0.5, n, a, space);
            let row = w.parts_mut();
            row.q.copy_from_slice(&parts.q);
            row.dq.copy_from_slice(&parts.dq);
            row.ddq.copy_from_slice(&parts.ddq);
            row.tau.copy_from_slice(&parts.tau);
            row.zeta.copy_from_slice(&parts.zeta);
            row.base.copy_from_slice(&parts.base);
            row.ee.copy_from_slice(&parts.ee.concat());
            (w.ke, w.power, w.energy) = (1.5, -2.0, 3.0);
            assert_eq!(w, s);

            let read = Sample::from_columns(0.5, s.values().to_vec(), [n, z, f], [1.5, -2.0, 3.0]);
            assert_eq!(read.as_ref(), Some(&s));
            // a row one value short (a partial frame), or without the base frame, is refused; one
            // with the base frame and no end-effector is a row of no arms
            let short = s.values()[..count - 1].to_vec();
            assert_eq!(Sample::from_columns(0.5, short, [n, z, f], [0.0; 3]), None);
            assert_eq!(Sample::from_columns(0.5, vec![0.0; 4 * n + z], [n, z, f], [0.0; 3]), None);
            let base_only = s.values()[..4 * n + z + f].to_vec();
            let none = Sample::from_columns(0.5, base_only, [n, z, f], [0.0; 3]).expect("no arms");
            assert_eq!((none.n_arms(), none.ees().len(), none.base()), (0, 0, s.base()));
        }
    }
}
