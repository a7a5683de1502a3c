//! Turns integrated joint angles into the rows of trajectory.csv (physics.md §7): rates,
//! exact accelerations, torques, base and end-effector motion, energy and power.

use num_dual::Dual64;

use super::{Problem, ZetaLaw, partition_error};
use crate::error::Result;
use crate::model::inverse_dynamics;
use crate::model::momentum::dot;
use crate::model::scalar::values;
use crate::trajectory::{Sample, Trajectory};

/// Samples a plan whose joint angles at the output times are `thetas`.
///
/// θ̈ is the exact derivative of the planned rates along the motion,
/// θ̈ = ∂θ̇/∂θ·θ̇ + ∂θ̇/∂t (the law's ζ̈ included), from one forward-mode dual evaluation in the
/// direction (θ̇, 1); torques come from the free-floating inverse dynamics with that θ̈.
pub fn sample_plan<L: ZetaLaw>(problem: &Problem, law: &L, thetas: &[Vec<f64>]) -> Result<Trajectory> {
    let model = problem.model;
    let n = model.n_joints();
    let a = model.n_arms();
    let mut samples = Vec::with_capacity(thetas.len());
    let mut energy = 0.0;
    let mut prev_abs_power: Option<(f64, f64)> = None;
    for (i, theta) in thetas.iter().enumerate() {
        let t = problem.sample_time(i);
        let (affine, zeta, dq) = problem.rates(law, theta, t).map_err(|f| partition_error(f, t))?;
        // exact θ̈ along (θ̇, 1)
        let th_d: Vec<Dual64> = theta.iter().zip(&dq).map(|(&q, &v)| Dual64::new(q, v)).collect();
        let (_, _, dq_d) = problem
            .rates(law, &th_d, Dual64::new(t, 1.0))
            .map_err(|f| partition_error(f, t))?;
        let ddq: Vec<f64> = dq_d.iter().map(|x| x.eps).collect();
        let inertia = &affine.inertia;
        let kin = &affine.kin;
        let omega0 = inertia.base_rate(&dq);
        let id = inverse_dynamics(model, problem.phi0, theta, omega0, &dq, &ddq);
        let power = dot(&id.tau, &dq);
        let abs_power: f64 = id.tau.iter().zip(&dq).map(|(x, y)| (x * y).abs()).sum();
        if let Some((tp, pp)) = prev_abs_power {
            energy += 0.5 * (t - tp) * (pp + abs_power);
        }
        prev_abs_power = Some((t, abs_power));

        // base: r0 = r_c − ρ_c, ṙ0 = −ẑ×ρ_c ω0 − J_c θ̇
        let jc_dq = [
            inertia.jc.iter().zip(&dq).map(|(c, v)| c[0] * v).sum::<f64>(),
            inertia.jc.iter().zip(&dq).map(|(c, v)| c[1] * v).sum::<f64>(),
        ];
        let base = [
            problem.r_c[0] - kin.rho_c[0],
            problem.r_c[1] - kin.rho_c[1],
            problem.phi0,
            kin.rho_c[1] * omega0 - jc_dq[0],
            -kin.rho_c[0] * omega0 - jc_dq[1],
            omega0,
        ];
        let te = crate::linalg::mat_vec(&affine.jg, 3 * a, n, &dq);
        let mut ee = Vec::with_capacity(a);
        for k in 0..a {
            let first = model.offset(k);
            let nk = model.arms[k].links.len();
            let rate = omega0 + dq[first..first + nk].iter().sum::<f64>();
            ee.push([
                problem.r_c[0] + kin.ee[k][0] - kin.rho_c[0],
                problem.r_c[1] + kin.ee[k][1] - kin.rho_c[1],
                kin.ee_angle[k],
                te[3 * k],
                te[3 * k + 1],
                rate,
            ]);
        }
        samples.push(Sample {
            t,
            q: theta.clone(),
            ke: inertia.kinetic_energy(omega0, &dq),
            dq,
            ddq,
            tau: id.tau,
            zeta: values(&zeta),
            base,
            ee,
            power,
            energy,
        });
    }
    Ok(Trajectory { n_joints: n, n_arms: a, samples })
}
