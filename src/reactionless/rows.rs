//! The rows of the task constraint C = [J_v; Ĩ_bm] and of J_ω that the reactionless law uses
//! (docs/spatial.md "Rows dependent by construction").
//!
//! Some robots have rows that are dependent for every configuration: a planar robot written as
//! URDF (every joint about z, every CoM in one plane) has C's z task rows and Ĩ_bm's x and y rows
//! identically zero, and J_ω's x and y rows too. Such rows are not a singularity, and the law
//! cannot scale or factor them. They are found once, at θ0 and at [`RANDOM_CONFIGURATIONS`]
//! pseudo-random configurations, and the selection is frozen for the whole plan: a row is dropped
//! only when it is dependent at every one of them, so a configuration that is singular by
//! accident (θ0 with a stretched arm) keeps its rows and is reported as the singularity it is.
//!
//! The tests are scale-free ([`DEPENDENT_ROW_TOLERANCE`]):
//! * a row of C is dependent at a configuration when its norm is at most the tolerance times the
//!   largest row norm of its block (task rows, momentum rows), or when its unit row has a
//!   component of at most the tolerance orthogonal to the unit rows kept before it (C's rows in
//!   order: arm 1's linear rows, arm 2's, …, then the momentum rows: Gram–Schmidt reveals the rank
//!   in that order);
//! * a row of J_ω (a component of ζ̇) is dropped when its norm is at most the tolerance times the
//!   largest row norm of J_ω at every configuration. Only vanishing rows go: the ζ̇ law's
//!   least-squares objective ‖J_ω θ̇ − ζ̇‖² is unchanged by them up to a constant, which is not
//!   true of a dependent row that does not vanish.

use std::ops::Range;

use crate::error::{Error, Result};
use crate::model::{Attitude, Dims, Robot, RobotModel};

/// The scale-free tolerance of the dependence tests (see the module docs). Far below any
/// singularity threshold (`plan.dependent_threshold`), far above round-off.
pub const DEPENDENT_ROW_TOLERANCE: f64 = 1e-9;

/// Configurations beside θ0 at which dependence is tested.
pub const RANDOM_CONFIGURATIONS: usize = 3;

/// The rows the law uses: which rows of C (lin·A task rows, then mom momentum rows), and which
/// rows of J_ω (the components of ζ̇, ang·A), in increasing order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rows {
    dims: Dims,
    arms: usize,
    joints: usize,
    /// kept rows of C, indices into its lin·A + mom rows
    constraint: Vec<usize>,
    /// how many of `constraint` are task rows (they come first)
    task: usize,
    /// per arm, the positions of its kept task rows in the reduced C
    arm_rows: Vec<Range<usize>>,
    /// kept rows of J_ω: the components of ζ̇ the law uses, indices into ang·A
    hand: Vec<usize>,
    /// the dropped rows of C that vanish at every configuration tested (the others depend on
    /// the kept rows without vanishing)
    vanishing: Vec<usize>,
}

impl Rows {
    /// No robot: the rows of a partition before its first update.
    pub const NONE: Rows = Rows {
        dims: Dims::PLANAR,
        arms: 0,
        joints: 0,
        constraint: Vec::new(),
        task: 0,
        arm_rows: Vec::new(),
        hand: Vec::new(),
        vanishing: Vec::new(),
    };

    /// Every row of C and J_ω.
    pub fn all(robot: &Robot) -> Rows {
        let (dims, a) = (robot.dims(), robot.n_arms());
        let (constraint, hand) =
            ((0..dims.constraint_rows(a)).collect(), (0..dims.ang * a).collect());
        Rows::from_kept((dims, a, robot.n_joints()), constraint, hand, Vec::new())
    }

    fn from_kept(
        (dims, arms, joints): (Dims, usize, usize),
        constraint: Vec<usize>,
        hand: Vec<usize>,
        vanishing: Vec<usize>,
    ) -> Rows {
        let task_total = dims.lin * arms;
        let task = constraint.iter().filter(|&&i| i < task_total).count();
        let mut arm_rows = Vec::with_capacity(arms);
        let mut start = 0;
        for k in 0..arms {
            let count = constraint[..task].iter().filter(|&&i| i / dims.lin == k).count();
            arm_rows.push(start..start + count);
            start += count;
        }
        Rows { dims, arms, joints, constraint, task, arm_rows, hand, vanishing }
    }

    /// The selection for `robot` starting at θ0 (see the module docs).
    pub fn select(robot: &Robot, attitude: &Attitude, theta0: &[f64]) -> Rows {
        let (n, a, dims) = (robot.n_joints(), robot.n_arms(), robot.dims());
        let (task_total, m) = (dims.lin * a, dims.constraint_rows(a));
        let mut configurations = vec![theta0.to_vec()];
        let mut rng = SplitMix64(0x005e_ed0f_c075);
        for _ in 0..RANDOM_CONFIGURATIONS {
            configurations
                .push((0..n).map(|_| std::f64::consts::PI * (2.0 * rng.unit() - 1.0)).collect());
        }
        let mut data = robot.empty_data::<f64>();
        let (mut cs, mut hands) = (Vec::new(), Vec::new());
        for theta in &configurations {
            robot.update(&mut data, attitude, theta, false);
            let mut c = vec![0.0; m * n];
            robot.constraint_into(&data, &mut c);
            cs.push(c);
            let (lin, ang) = (dims.lin, dims.ang);
            let jg = robot.generalized_jacobian(&data);
            let rows: Vec<f64> = (0..ang * a)
                .map(|z| {
                    let at = (z / ang * (lin + ang) + lin + z % ang) * n;
                    norm(&jg[at..at + n])
                })
                .collect();
            hands.push(rows);
        }

        // Gram–Schmidt in row order at every configuration; a row is kept when it is independent
        // of the rows kept before it at one configuration at least
        let mut bases: Vec<Vec<Vec<f64>>> = vec![Vec::new(); configurations.len()];
        let (mut constraint, mut vanishing) = (Vec::with_capacity(m), Vec::new());
        for i in 0..m {
            let block = if i < task_total { 0..task_total } else { task_total..m };
            let mut residuals = Vec::with_capacity(configurations.len());
            let mut vanishes = true;
            for (c, basis) in cs.iter().zip(&bases) {
                let largest =
                    block.clone().map(|j| norm(&c[j * n..(j + 1) * n])).fold(0.0, f64::max);
                let row = &c[i * n..(i + 1) * n];
                let size = norm(row);
                if !(size > DEPENDENT_ROW_TOLERANCE * largest) {
                    residuals.push(None);
                    continue;
                }
                vanishes = false;
                let mut u: Vec<f64> = row.iter().map(|x| x / size).collect();
                // twice, for orthogonality to round-off
                for _ in 0..2 {
                    for q in basis {
                        let s: f64 = u.iter().zip(q).map(|(x, y)| x * y).sum();
                        u.iter_mut().zip(q).for_each(|(x, y)| *x -= s * y);
                    }
                }
                let rest = norm(&u);
                residuals.push((rest > DEPENDENT_ROW_TOLERANCE).then(|| {
                    u.iter_mut().for_each(|x| *x /= rest);
                    u
                }));
            }
            if residuals.iter().any(Option::is_some) {
                constraint.push(i);
                for (basis, r) in bases.iter_mut().zip(residuals) {
                    basis.extend(r);
                }
            } else if vanishes {
                vanishing.push(i);
            }
        }
        let hand = (0..dims.ang * a)
            .filter(|&z| {
                hands.iter().any(|rows| {
                    let largest = rows.iter().copied().fold(0.0, f64::max);
                    rows[z] > DEPENDENT_ROW_TOLERANCE * largest
                })
            })
            .collect();
        Rows::from_kept((dims, a, n), constraint, hand, vanishing)
    }

    /// True when no row is dropped.
    pub fn is_all(&self) -> bool {
        self.constraint.len() == self.dims.constraint_rows(self.arms)
            && self.hand.len() == self.dims.ang * self.arms
    }

    /// The kept rows of C, indices into its lin·A + mom rows.
    pub fn constraint(&self) -> &[usize] {
        &self.constraint
    }

    /// The number of kept rows of C.
    pub fn constraint_len(&self) -> usize {
        self.constraint.len()
    }

    /// The number of kept task rows (the first rows of the reduced C).
    pub fn task_len(&self) -> usize {
        self.task
    }

    /// Arm k's kept task rows: their positions in the reduced C.
    pub fn arm_rows(&self, k: usize) -> Range<usize> {
        self.arm_rows[k].clone()
    }

    /// The kept rows of J_ω: the components of ζ̇ the law uses, indices into ang·A.
    pub fn hand(&self) -> &[usize] {
        &self.hand
    }

    /// Z, the length of the law's ζ̇ (the kept rows of J_ω).
    pub fn zeta_len(&self) -> usize {
        self.hand.len()
    }

    /// The full ζ̇ (ang·A components, the order of `plan.zeta`) of the law's ζ̇: zero on the
    /// dropped components.
    pub fn expand_zeta(&self, zeta: &[f64]) -> Vec<f64> {
        let mut full = vec![0.0; self.dims.ang * self.arms];
        self.expand_zeta_into(zeta.iter().copied(), &mut full);
        full
    }

    /// [`Self::expand_zeta`] into `full` (ang·A long), from the kept components in order.
    pub fn expand_zeta_into(&self, zeta: impl Iterator<Item = f64>, full: &mut [f64]) {
        full.fill(0.0);
        for (&z, v) in self.hand.iter().zip(zeta) {
            full[z] = v;
        }
    }

    /// The law's ζ̇ of a full one (the kept components).
    pub fn reduce_zeta(&self, full: &[f64]) -> Vec<f64> {
        self.hand.iter().map(|&z| full[z]).collect()
    }

    /// The dropped task rows as (arm, axis), and the dropped momentum rows' axes.
    fn dropped(&self) -> (Vec<(usize, usize)>, Vec<usize>) {
        let (lin, task_total) = (self.dims.lin, self.dims.lin * self.arms);
        let all = 0..task_total + self.dims.mom;
        let gone: Vec<usize> = all.filter(|i| !self.constraint.contains(i)).collect();
        let task = gone.iter().filter(|&&i| i < task_total).map(|&i| (i / lin, i % lin)).collect();
        let momentum = gone.iter().filter(|&&i| i >= task_total).map(|&i| i - task_total).collect();
        (task, momentum)
    }

    /// A one-line account of the dropped rows for messages ("" when none is dropped).
    pub fn describe_dropped(&self) -> String {
        let (task, momentum) = self.dropped();
        let mut parts: Vec<String> =
            task.iter().map(|&(k, ax)| format!("arm {}'s {} task row", k + 1, axis(ax))).collect();
        let spin = |ax: usize| if self.dims.mom == 1 { "z" } else { axis(ax) };
        parts.extend(momentum.iter().map(|&ax| format!("the {} row of I_bm", spin(ax))));
        let hands: Vec<usize> =
            (0..self.dims.ang * self.arms).filter(|z| !self.hand.contains(z)).collect();
        parts.extend(hands.iter().map(|&z| format!("zeta{}", z + 1)));
        parts.join(", ")
    }

    /// Refuses a task the kept rows cannot carry out (exit 2): a dropped momentum row that
    /// does not vanish (the joints cannot both do the task and leave the base attitude alone
    /// about that axis); a grasp point asked to move, or to arrive with a velocity, along a
    /// dropped task row; a `plan.zeta` component on a dropped row of J_ω. `start` is each grasp
    /// point's position at t = 0; `tolerance` the capture tolerance (m, and m/s).
    pub fn check_task(
        &self,
        start: &[[f64; 3]],
        grapple: &[[f64; 3]],
        capture_velocity: &[[f64; 3]],
        zeta: &[f64],
        tolerance: f64,
    ) -> Result<()> {
        let (task, momentum) = self.dropped();
        let task_total = self.dims.lin * self.arms;
        if self.constraint.len() > self.joints {
            return Err(Error::invalid(
                "robot",
                format!(
                    "C = [J_v; I_bm] has {} rows that are not dependent by construction, more than the robot's {} \
                     joints: C never has full row rank, so no joint motion moves the grasp points as asked and \
                     leaves the base attitude alone",
                    self.constraint.len(),
                    self.joints
                ),
            ));
        }
        if let Some(&ax) = momentum.iter().find(|&&ax| !self.vanishing.contains(&(task_total + ax)))
        {
            let spin = if self.dims.mom == 1 { "z" } else { axis(ax) };
            return Err(Error::invalid(
                "robot",
                format!(
                    "the {spin} row of I_bm depends on the other rows of C = [J_v; I_bm] at every configuration \
                     ({} independent rows of {}): no joint motion moves the grasp points as asked and leaves the \
                     base attitude alone about {spin}",
                    self.constraint.len(),
                    task_total + self.dims.mom
                ),
            ));
        }
        for &(k, ax) in &task {
            let offset = grapple[k][ax] - start[k][ax];
            if !(offset.abs() <= tolerance) {
                return Err(Error::invalid(
                    "target.grapple",
                    format!(
                        "arm {}'s grapple point is {offset:.6e} m from its start along {}, but no joint motion \
                         moves its grasp point along {}: the {} task row of C vanishes or depends on the others \
                         at every configuration (a row dependent by construction, docs/spatial.md)",
                        k + 1,
                        axis(ax),
                        axis(ax),
                        axis(ax)
                    ),
                ));
            }
            let v = capture_velocity[k][ax];
            if !(v.abs() <= tolerance) {
                return Err(Error::invalid(
                    "target.capture_velocity",
                    format!(
                        "arm {}'s capture velocity is {v:.6e} m/s along {} (given, or w_t x (g - c) from \
                         target.tumble_rate), but no joint motion moves its grasp point along {} (a row \
                         dependent by construction, docs/spatial.md)",
                        k + 1,
                        axis(ax),
                        axis(ax)
                    ),
                ));
            }
        }
        for (z, &v) in zeta.iter().enumerate() {
            if v != 0.0 && !self.hand.contains(&z) {
                return Err(Error::invalid(
                    "plan.zeta",
                    format!(
                        "zeta{} = {v} asks hand {} to turn about {}, which no joint motion does (that row of \
                         J_w vanishes at every configuration; docs/spatial.md): set it to 0",
                        z + 1,
                        z / self.dims.ang + 1,
                        axis(z % self.dims.ang + 3 - self.dims.ang)
                    ),
                ));
            }
        }
        Ok(())
    }
}

fn axis(i: usize) -> &'static str {
    ["x", "y", "z"][i]
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// SplitMix64: the pseudo-random configurations, the same on every run and machine.
struct SplitMix64(u64);

impl SplitMix64 {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}
