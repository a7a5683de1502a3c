//! The verification figures of `rpl simulate` and their documented tolerances.
//!
//! # Figures (all recorded at the plan's sample times)
//! * `attitude_drift` = max_t |φ0(t) − φ0(0)| (rad).
//! * `max_base_rate` = max_t |ω0(t)| (rad/s).
//! * `angular_momentum_drift` = max_t |L(t) − L(0)| (N·m·s), L about the system CoM.
//! * `linear_momentum_drift` = max_t ‖p(t)‖ (N·s); the system starts at rest, so p(0) = 0.
//! * `energy_balance_err` = max_t |W(t) − (KE(t) − KE(0))| / max(max_t KE, 1e-300), with
//!   W = ∫ Σ τ_i θ̇_i dt integrated as an extra state. Taking the maximum over all samples (not only
//!   the final one) is stricter than the end-point balance; the peak KE normalizes it because KE(T)
//!   of a capture may be small.
//! * `capture_pos_err` = max over arms and axes of |ee_k(T) − g_k| (m) against the scenario's
//!   grapple points.
//! * `max_joint_deviation` = max over samples and joints of |θ_sim − θ_plan| (rad).
//!
//! # Tolerances
//! Two kinds of error separate a simulation from its plan:
//! 1. *Integration error* (DOP853 at rtol 1e-12) is at round-off level and does not depend on the
//!    plan's sampling. Momentum and energy are conserved by the exact dynamics whatever the
//!    torques are, so their figures only see this error: `angular_momentum_drift ≤ 1e-10 N·m·s`,
//!    `linear_momentum_drift ≤ 1e-10 N·s` and `energy_balance_err ≤ 1e-8` are fixed. A wrong plan
//!    does not break them; they check the simulator itself.
//! 2. *Torque interpolation error*: the plan's torques are exact at the samples and linear in
//!    between, which differs from the true torque by O(h²) (h = sample spacing); the motion then
//!    deviates by O(h²). The attitude, base-rate, capture and joint-deviation tolerances are
//!    therefore `floor + C·h²`, with C and the floor fixed so that the tolerance equals the
//!    issue's bound at h = 0.01 s (100 Hz: |ω0| ≤ 5e-8 rad/s, drift ≤ 5e-7 rad, capture ≤ 2e-5 m)
//!    and at h = 0.001 s (1 kHz: 1e-9 rad/s, 1e-8 rad, 1e-6 m). The joint deviation uses the
//!    same law as the capture error scaled to 1e-4 rad at 100 Hz and 5e-6 rad at 1 kHz (a joint
//!    error reaches the tip through lever arms of up to the arm's length, ≈ 3 m for the paper).
//!
//! # Calibration (tests/simulate.rs, a reactionless rest-to-rest plan of the paper robot, 30 s)
//! | figure | 100 Hz correct | tolerance | 1 kHz correct | tolerance | torques ×1.01 | link mass +1 % |
//! |---|---|---|---|---|---|---|
//! | attitude_drift (rad) | 6.8e-9 | 5.0e-7 | 6.8e-11 | 1.0e-8 | 9.5e-5 | 9.7e-5 |
//! | max_base_rate (rad/s) | 1.7e-9 | 5.0e-8 | 1.7e-11 | 1.0e-9 | 3.5e-5 | 9.7e-6 |
//! | angular_momentum_drift (N·m·s) | 6e-15 | 1e-10 | 5e-14 | 1e-10 | 9e-15 | 1e-14 |
//! | linear_momentum_drift (N·s) | 9e-15 | 1e-10 | 4e-14 | 1e-10 | 7e-15 | 1e-14 |
//! | energy_balance_err | 2e-15 | 1e-8 | 6e-15 | 1e-8 | 2e-15 | 4e-15 |
//! | capture_pos_err (m) | 5.1e-7 | 2.0e-5 | 5.1e-9 | 1.0e-6 | 1.2e-2 | 2.8e-3 |
//! | max_joint_deviation (rad) | 4.9e-7 | 1.0e-4 | 4.9e-9 | 5.0e-6 | 1.1e-2 | 5.2e-3 |
//!
//! The interpolation figures fall exactly as h² (×100 from 100 Hz to 1 kHz). A correct plan sits
//! 30–200× inside its tolerance; a 1 %-wrong plan (torques × 1.01, or a link mass changed by 1 %
//! after planning) lands 140–35 000× outside on the base-rate, attitude, capture and joint figures,
//! at both rates. The floors (1 kHz values) keep margin for plans whose torques vary faster than
//! this test's, and for the planner's own integration error.

/// The seven verification figures (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    pub attitude_drift: f64,
    pub max_base_rate: f64,
    pub angular_momentum_drift: f64,
    pub linear_momentum_drift: f64,
    pub energy_balance_err: f64,
    pub capture_pos_err: f64,
    pub max_joint_deviation: f64,
}

/// One tolerance per figure; a figure passes when `value ≤ tolerance` (NaN never passes).
pub type Tolerances = Figures;

/// `floor + C·h²` through (0.01 s, at_100hz) and (0.001 s, at_1khz).
fn h2_law(h: f64, at_100hz: f64, at_1khz: f64) -> f64 {
    let (h100, h1k) = (1e-2f64, 1e-3f64);
    let c = (at_100hz - at_1khz) / (h100 * h100 - h1k * h1k);
    let floor = at_1khz - c * h1k * h1k;
    let tol = floor + c * h * h;
    // exactly the stated bounds at (and between) the two anchor rates, whatever the rounding
    if h <= h100 * (1.0 + 1e-9) { tol.min(at_100hz) } else { tol }
}

impl Figures {
    /// The documented tolerances for a plan sampled every `h` seconds (module docs).
    pub fn for_step(h: f64) -> Tolerances {
        Figures {
            attitude_drift: h2_law(h, 5e-7, 1e-8),
            max_base_rate: h2_law(h, 5e-8, 1e-9),
            angular_momentum_drift: 1e-10,
            linear_momentum_drift: 1e-10,
            energy_balance_err: 1e-8,
            capture_pos_err: h2_law(h, 2e-5, 1e-6),
            max_joint_deviation: h2_law(h, 1e-4, 5e-6),
        }
    }

    /// `(name, value)` of every figure, in verification.csv order.
    pub fn named(&self) -> [(&'static str, f64); 7] {
        [
            ("attitude_drift", self.attitude_drift),
            ("max_base_rate", self.max_base_rate),
            ("angular_momentum_drift", self.angular_momentum_drift),
            ("linear_momentum_drift", self.linear_momentum_drift),
            ("energy_balance_err", self.energy_balance_err),
            ("capture_pos_err", self.capture_pos_err),
            ("max_joint_deviation", self.max_joint_deviation),
        ]
    }

    /// Every figure against its tolerance, in verification.csv order.
    pub fn checks(&self, tolerances: &Tolerances) -> Vec<Check> {
        self.named()
            .iter()
            .zip(tolerances.named())
            .map(|(&(name, value), (_, tolerance))| Check {
                name,
                value,
                tolerance,
                passed: value <= tolerance,
            })
            .collect()
    }
}

/// One figure against its tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check {
    pub name: &'static str,
    pub value: f64,
    pub tolerance: f64,
    pub passed: bool,
}

impl std::fmt::Display for Check {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let rel = if self.passed { "≤" } else { "exceeds" };
        write!(f, "{} = {:.3e} {rel} its tolerance {:.3e}", self.name, self.value, self.tolerance)
    }
}
