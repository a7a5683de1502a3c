//! Physics identities of the model (docs/model.md §2–3), each derived two ways.
mod common;

use rpl::model::momentum::dot;
use rpl::model::{Inertia, Kinematics, Model, generalized_jacobian, inverse_dynamics};

/// A few configurations: the paper start and some arbitrary ones (rad).
fn configurations() -> Vec<Vec<f64>> {
    let sc = common::paper();
    vec![
        sc.initial.joint_angles.clone(),
        vec![0.3, -0.7, 1.1, -2.0, 0.4, 0.9],
        vec![1.2, 0.5, -0.8, -1.5, 1.3, -0.2],
    ]
}

/// The shipped planar robots' scenarios: the paper's, three_arms, four_links and one_arm.
fn planar_scenarios() -> Vec<rpl::scenario::Scenario> {
    let mut scenarios = vec![common::paper()];
    for file in ["three_arms.toml", "four_links.toml", "one_arm.toml"] {
        scenarios.push(
            rpl::scenario::load(&std::path::Path::new("scenarios").join(file), &[]).expect(file),
        );
    }
    scenarios
}

fn ee_inertial(model: &Model, phi0: f64, theta: &[f64], r_c: [f64; 2]) -> Vec<f64> {
    let kin = Kinematics::<f64>::new(model, phi0, theta);
    let mut out = Vec::new();
    for (k, e) in kin.ee.iter().enumerate() {
        out.push(r_c[0] + e[0] - kin.rho_c[0]);
        out.push(r_c[1] + e[1] - kin.rho_c[1]);
        out.push(kin.ee_angle[k]);
    }
    out
}

/// Base attitude change along θ(s) = θ + s·v, s ∈ [0, eps], from L = 0 (Simpson's rule).
fn attitude_change(model: &Model, phi0: f64, theta: &[f64], v: &[f64], eps: f64) -> f64 {
    let rate = |s: f64| {
        let th: Vec<f64> = theta.iter().zip(v).map(|(a, b)| a + s * b).collect();
        let inertia = Inertia::new(model, &Kinematics::new(model, phi0, &th));
        inertia.base_rate(v)
    };
    // ω0 does not depend on φ0 (rotation invariance), so the integral is explicit
    eps / 6.0 * (rate(0.0) + 4.0 * rate(0.5 * eps) + rate(eps))
}

#[test]
fn generalized_jacobian_equals_finite_differences_under_momentum_consistent_base_motion() {
    let sc = common::paper();
    let model = &sc.robot.planar().unwrap();
    let r_c = [0.3, -0.2];
    let eps = 1e-5;
    for theta in configurations() {
        let kin = Kinematics::<f64>::new(model, 0.1, &theta);
        let inertia = Inertia::new(model, &kin);
        let jg = generalized_jacobian(model, &kin, &inertia);
        let n = model.n_joints();
        for j in 0..n {
            let mut v = vec![0.0; n];
            v[j] = 1.0;
            let up: Vec<f64> = theta.iter().zip(&v).map(|(a, b)| a + eps * b).collect();
            let dn: Vec<f64> = theta.iter().zip(&v).map(|(a, b)| a - eps * b).collect();
            let dphi_up = attitude_change(model, 0.1, &theta, &v, eps);
            let dphi_dn =
                attitude_change(model, 0.1, &theta, &v.iter().map(|x| -x).collect::<Vec<_>>(), eps);
            let xu = ee_inertial(model, 0.1 + dphi_up, &up, r_c);
            let xd = ee_inertial(model, 0.1 + dphi_dn, &dn, r_c);
            let col_norm: f64 =
                (0..3 * model.n_arms()).map(|r| jg[r * n + j].powi(2)).sum::<f64>().sqrt();
            for r in 0..3 * model.n_arms() {
                let fd = (xu[r] - xd[r]) / (2.0 * eps);
                let err = (fd - jg[r * n + j]).abs() / col_norm;
                assert!(
                    err < 1e-7,
                    "J_g[{r}][{j}] = {} vs finite difference {fd} (rel {err:e})",
                    jg[r * n + j]
                );
            }
        }
    }
}

#[test]
fn coupling_momentum_equals_angular_momentum_summed_body_by_body() {
    let sc = common::paper();
    let model = &sc.robot.planar().unwrap();
    let eps = 1e-6;
    let theta_dot = [0.11, -0.05, 0.2, -0.13, 0.07, 0.02];
    for theta in configurations() {
        for omega0 in [0.0, 0.03] {
            let kin = Kinematics::<f64>::new(model, 0.2, &theta);
            let inertia = Inertia::new(model, &kin);
            // positions relative to the (fixed) system CoM along the motion, body by body
            let at = |s: f64| {
                let th: Vec<f64> = theta.iter().zip(&theta_dot).map(|(a, b)| a + s * b).collect();
                let k = Kinematics::<f64>::new(model, 0.2 + s * omega0, &th);
                let pos: Vec<[f64; 2]> =
                    k.rho.iter().map(|r| [r[0] - k.rho_c[0], r[1] - k.rho_c[1]]).collect();
                (pos, k.angle)
            };
            let (p0, _) = at(0.0);
            let (pu, au) = at(eps);
            let (pd, ad) = at(-eps);
            let mut masses = vec![(model.base.mass, model.base.inertia)];
            for arm in &model.arms {
                masses.extend(arm.links.iter().map(|l| (l.mass, l.inertia)));
            }
            let (mut l, mut px, mut py) = (0.0, 0.0, 0.0);
            for (i, &(m, inertia_i)) in masses.iter().enumerate() {
                let v = [(pu[i][0] - pd[i][0]) / (2.0 * eps), (pu[i][1] - pd[i][1]) / (2.0 * eps)];
                let w = (au[i] - ad[i]) / (2.0 * eps);
                l += inertia_i * w + m * (p0[i][0] * v[1] - p0[i][1] * v[0]);
                px += m * v[0];
                py += m * v[1];
            }
            let model_l = inertia.angular_momentum(omega0, &theta_dot);
            assert!(
                (model_l - l).abs() < 1e-8 * l.abs().max(1.0),
                "L: model {model_l} vs bodies {l}"
            );
            assert!((inertia.ib * omega0 + dot(&inertia.ibm, &theta_dot) - l).abs() < 1e-8);
            // finite-difference velocities carry round-off ~1e-10 m/s on 520 kg
            assert!(px.abs() < 1e-7 && py.abs() < 1e-7, "linear momentum ({px}, {py})");
        }
    }
}

#[test]
fn inertia_matrix_is_symmetric_positive_definite_and_gives_the_body_kinetic_energy() {
    let sc = common::paper();
    let model = &sc.robot.planar().unwrap();
    let theta_dot = [0.11, -0.05, 0.2, -0.13, 0.07, 0.02];
    let eps = 1e-6;
    for theta in configurations() {
        let inertia = Inertia::new(model, &Kinematics::<f64>::new(model, 0.0, &theta));
        let n = model.n_joints();
        for r in 0..n {
            for c in 0..n {
                assert!((inertia.h[r * n + c] - inertia.h[c * n + r]).abs() < 1e-12);
            }
            assert!(inertia.h[r * n + r] > 0.0);
        }
        // KE body by body with ω0 = 0, from finite-difference velocities
        let at = |s: f64| {
            let th: Vec<f64> = theta.iter().zip(&theta_dot).map(|(a, b)| a + s * b).collect();
            let k = Kinematics::<f64>::new(model, 0.0, &th);
            let pos: Vec<[f64; 2]> =
                k.rho.iter().map(|r| [r[0] - k.rho_c[0], r[1] - k.rho_c[1]]).collect();
            (pos, k.angle)
        };
        let (pu, au) = at(eps);
        let (pd, ad) = at(-eps);
        let mut masses = vec![(model.base.mass, model.base.inertia)];
        for arm in &model.arms {
            masses.extend(arm.links.iter().map(|l| (l.mass, l.inertia)));
        }
        let mut ke = 0.0;
        for (i, &(m, ii)) in masses.iter().enumerate() {
            let vx = (pu[i][0] - pd[i][0]) / (2.0 * eps);
            let vy = (pu[i][1] - pd[i][1]) / (2.0 * eps);
            let w = (au[i] - ad[i]) / (2.0 * eps);
            ke += 0.5 * (m * (vx * vx + vy * vy) + ii * w * w);
        }
        let model_ke = inertia.joint_ke(&theta_dot);
        assert!(common::rel(model_ke, ke) < 1e-8, "KE {model_ke} vs {ke}");
    }
}

/// Inverse dynamics against the energy balance: τ·θ̇ = dKE/dt along any motion, and the base
/// torque balance d/dt L = 0 (checked by finite differences of L along the motion).
#[test]
fn inverse_dynamics_power_equals_rate_of_kinetic_energy() {
    let sc = common::paper();
    let model = &sc.robot.planar().unwrap();
    // θ(t) = θ0 + a t + b t², φ0(t) from L = 0 is not needed: we feed ω0 and check the torques'
    // power against dT/dt of the full (φ0, θ) system with ω0 following from the returned ω̇0.
    let theta0 = configurations()[1].clone();
    let a = [0.11, -0.05, 0.2, -0.13, 0.07, 0.02];
    let b = [0.03, 0.01, -0.02, 0.04, -0.05, 0.01];
    for &omega0 in &[0.0, 0.05] {
        let state = |t: f64| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
            let th = (0..6).map(|i| theta0[i] + a[i] * t + b[i] * t * t).collect();
            let dq = (0..6).map(|i| a[i] + 2.0 * b[i] * t).collect();
            let ddq = (0..6).map(|i| 2.0 * b[i]).collect();
            (th, dq, ddq)
        };
        let (th, dq, ddq) = state(0.0);
        let id = inverse_dynamics(model, 0.0, &th, omega0, &dq, &ddq);
        // KE along the motion with ω0(t) = ω0 + ω̇0 t (first order is what the check needs)
        let ke_at = |t: f64| {
            let (th, dq, _) = state(t);
            let inertia = Inertia::new(model, &Kinematics::<f64>::new(model, 0.0, &th));
            inertia.kinetic_energy(omega0 + id.base_accel * t, &dq)
        };
        let h = 1e-5;
        let dke = (ke_at(h) - ke_at(-h)) / (2.0 * h);
        let power = dot(&id.tau, &dq);
        assert!(
            (dke - power).abs() < 1e-8 * power.abs().max(1e-3),
            "power {power} vs dKE/dt {dke}"
        );
        // and L stays constant: dL/dt = 0
        let l_at = |t: f64| {
            let (th, dq, _) = state(t);
            let inertia = Inertia::new(model, &Kinematics::<f64>::new(model, 0.0, &th));
            inertia.angular_momentum(omega0 + id.base_accel * t, &dq)
        };
        let dl = (l_at(h) - l_at(-h)) / (2.0 * h);
        assert!(dl.abs() < 1e-8, "dL/dt = {dl}");
    }
}

#[test]
fn joint_kinetic_energy_from_body_velocities_equals_the_inertia_matrix_form() {
    // ½θ̇ᵀHθ̇ two ways: from H, and from the link velocities and J_c of a partition formed
    // without H (the Hessian's hyper-dual passes use the second); on the shipped robots
    for sc in &planar_scenarios() {
        let model = &sc.robot.planar().unwrap();
        let n = model.n_joints();
        for (k, theta) in configurations().into_iter().enumerate() {
            let theta: Vec<f64> = (0..n).map(|j| theta[j % theta.len()] + 0.1 * j as f64).collect();
            let dq: Vec<f64> = (0..n).map(|j| ((j + k) as f64 * 0.7).sin() * 0.2).collect();
            let kin = Kinematics::<f64>::new(model, 0.2, &theta);
            let full = Inertia::new(model, &kin);
            let mut coupling = Inertia::empty();
            coupling.update_coupling(model, &kin);
            assert!(coupling.h.is_empty());
            let (a, b) = (full.joint_ke(&dq), coupling.joint_ke_from_rates(model, &kin, &dq));
            assert!(a > 0.0);
            assert!((a - b).abs() <= 1e-13 * a, "n = {n}: {a} vs {b}");
            // the coupling itself is the full inertia's
            assert_eq!((coupling.ib, &coupling.ibm, &coupling.jc), (full.ib, &full.ibm, &full.jc));
        }
    }
}

/// The kinetic energy's inner products u_pᵀHu_q from the bodies' velocities (what the local law
/// reads) against those of the inertia matrix, on f64 and along a motion on dual numbers (the
/// dual parts are the derivatives the samples' θ̈ carry), on the shipped planar robots.
#[test]
fn kinetic_energy_inner_products_from_body_velocities_equal_the_inertia_matrix_form() {
    use num_dual::Dual64;
    for sc in &planar_scenarios() {
        let model = &sc.robot.planar().unwrap();
        let n = model.n_joints();
        for (c, theta) in configurations().into_iter().enumerate() {
            let theta: Vec<f64> = (0..n).map(|j| theta[j % theta.len()] + 0.1 * j as f64).collect();
            let dq: Vec<f64> = (0..n).map(|j| ((j + c) as f64 * 0.9).cos() * 0.3).collect();
            for k in [1, 2, 3] {
                let vectors: Vec<f64> =
                    (0..n * k).map(|i| ((i * 7 + c) as f64 * 0.37).sin()).collect();
                // f64: against u_p · (H u_q)
                let kin = Kinematics::<f64>::new(model, 0.2, &theta);
                let full = Inertia::new(model, &kin);
                let mut coupling = Inertia::empty();
                coupling.update_coupling(model, &kin);
                let (mut scratch, mut out) = (Vec::new(), Vec::new());
                coupling.products_from_rates(model, &kin, &vectors, k, &mut scratch, &mut out);
                let hu = |q: usize| -> Vec<f64> {
                    (0..n)
                        .map(|r| dot(&full.h[r * n..(r + 1) * n], &vectors[q * n..(q + 1) * n]))
                        .collect()
                };
                for p in 0..k {
                    for q in 0..k {
                        let want = dot(&vectors[p * n..(p + 1) * n], &hu(q));
                        let scale = (dot(&vectors[p * n..(p + 1) * n], &hu(p))
                            * dot(&vectors[q * n..(q + 1) * n], &hu(q)))
                        .sqrt();
                        let got = out[p * k + q];
                        assert!(
                            (got - want).abs() <= 1e-13 * scale,
                            "n = {n}, k = {k}: {got} vs {want}"
                        );
                    }
                }
                // dual numbers along θ̇: the derivative of u_pᵀH(θ)u_q is u_pᵀḢu_q
                let th_d: Vec<Dual64> =
                    theta.iter().zip(&dq).map(|(&q, &v)| Dual64::new(q, v)).collect();
                let kin_d = Kinematics::new(model, Dual64::from(0.2), &th_d);
                let full_d = Inertia::new(model, &kin_d);
                let mut coupling_d = Inertia::empty();
                coupling_d.update_coupling(model, &kin_d);
                let vectors_d: Vec<Dual64> = vectors.iter().map(|&x| Dual64::from(x)).collect();
                let (mut scratch_d, mut out_d) = (Vec::new(), Vec::new());
                coupling_d.products_from_rates(
                    model,
                    &kin_d,
                    &vectors_d,
                    k,
                    &mut scratch_d,
                    &mut out_d,
                );
                let hdot_scale = full_d.h.iter().fold(0.0f64, |m, x| m.max(x.eps.abs()));
                for p in 0..k {
                    for q in 0..k {
                        let (up, uq) = (&vectors[p * n..(p + 1) * n], &vectors[q * n..(q + 1) * n]);
                        let want: f64 = (0..n)
                            .map(|r| {
                                up[r] * (0..n).map(|s| full_d.h[r * n + s].eps * uq[s]).sum::<f64>()
                            })
                            .sum();
                        let got = out_d[p * k + q];
                        assert_eq!(got.re, out[p * k + q], "real parts are the f64 evaluation's");
                        let bound =
                            1e-12 * hdot_scale * dot(up, up).sqrt() * dot(uq, uq).sqrt() * n as f64;
                        assert!(
                            (got.eps - want).abs() <= bound,
                            "n = {n}: d/dt {} vs {want}",
                            got.eps
                        );
                    }
                }
            }
        }
    }
}

/// The torques of the inverse dynamics (formed without H) against the Euler–Lagrange equations
/// differenced from the kinetic energy of the inertia matrix: τ = d/dt ∂T/∂θ̇ − ∂T/∂θ with
/// ∂T/∂θ̇ = Ĩ_bmᵀω0 + Hθ̇ differenced along the motion and ∂T/∂θ by central differences at fixed
/// rates; and the returned ω̇0 keeps L constant (its first row).
#[test]
fn inverse_dynamics_torques_equal_the_euler_lagrange_equations_of_the_inertia_matrix() {
    let sc = common::paper();
    let model = &sc.robot.planar().unwrap();
    let n = model.n_joints();
    let ke = |th: &[f64], omega0: f64, dq: &[f64]| {
        Inertia::new(model, &Kinematics::<f64>::new(model, 0.0, th)).kinetic_energy(omega0, dq)
    };
    let momentum = |th: &[f64], omega0: f64, dq: &[f64]| -> Vec<f64> {
        let i = Inertia::new(model, &Kinematics::<f64>::new(model, 0.0, th));
        (0..n).map(|r| i.ibm[r] * omega0 + dot(&i.h[r * n..(r + 1) * n], dq)).collect()
    };
    for theta in configurations() {
        for &omega0 in &[0.0, 0.05] {
            let dq = [0.11, -0.05, 0.2, -0.13, 0.07, 0.02];
            let ddq = [0.03, 0.01, -0.02, 0.04, -0.05, 0.01];
            let id = inverse_dynamics(model, 0.0, &theta, omega0, &dq, &ddq);
            let h = 1e-5;
            let along = |t: f64| {
                let th: Vec<f64> =
                    (0..n).map(|i| theta[i] + dq[i] * t + 0.5 * ddq[i] * t * t).collect();
                let v: Vec<f64> = (0..n).map(|i| dq[i] + ddq[i] * t).collect();
                momentum(&th, omega0 + id.base_accel * t, &v)
            };
            let (plus, minus) = (along(h), along(-h));
            let scale = id.tau.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for j in 0..n {
                let d_momentum = (plus[j] - minus[j]) / (2.0 * h);
                let shifted = |s: f64| {
                    let mut th = theta.clone();
                    th[j] += s;
                    ke(&th, omega0, &dq)
                };
                let grad = (shifted(h) - shifted(-h)) / (2.0 * h);
                let want = d_momentum - grad;
                assert!(
                    (id.tau[j] - want).abs() <= 1e-7 * scale,
                    "ω0 = {omega0}, τ{}: {} vs {want}",
                    j + 1,
                    id.tau[j]
                );
            }
        }
    }
}
