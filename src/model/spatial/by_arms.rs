//! The reactionless law's inputs in second-order numbers, arm by arm: what
//! [`RobotModel::update_law`](crate::model::RobotModel::update_law) forms, for the implicit
//! route's one second-order pass (docs/planners.md, "Hessian B").
//!
//! That pass needs, with their Hessians over all n joints, the rows of C (J_v and Ĩ_bm), the
//! joint axes (J_ω), the grasp points, ρ_c, and the bodies' origins, CoMs and I_i^W (for the
//! bodies' velocities). Every one of them but ρ_c and Ĩ_bm depends on one arm's joints only.
//! Positions are relative to the root frame's origin o, and about o, for joint j with axis z_j
//! at p_j and the bodies b outward of it (composite mass M_j, first moment h_j^o = Σ m_b c_b,
//! rotational inertia K_j^o = Σ I_b^W + m_b [c_b]×ᵀ[c_b]×), a unit rate of θ_j alone gives
//!
//! ```text
//! P_j = z_j × (h_j^o − M_j p_j)              (linear momentum, M J_c's column j)
//! L_j^o = K_j^o z_j − h_j^o × (z_j × p_j)    (angular momentum about o)
//! ```
//!
//! both of arm k's joints alone, and so are J_v's columns z_j × (e_k − p_j) − P_j / M. Only the
//! angular momentum about the system CoM couples the arms: with s_b = c_b − ρ_c,
//! Σ m_b s_b × (z_j × (c_b − p_j)) = Σ m_b c_b × (…) − ρ_c × Σ m_b z_j × (c_b − p_j), so Ĩ_bm's
//! column j is L_j = L_j^o − ρ_c × P_j (docs/model.md §2).
//!
//! The arms' own quantities are computed in one pass of second-order numbers over as many lanes
//! as the longest arm, each arm's joint i on lane i: no quantity of that pass mixes two arms
//! (its ρ_c, which would, is not read), so the arms can share the lanes. Each is then embedded on
//! its arm's lanes of the whole robot, where ρ_c and Ĩ_bm are formed. A quantity of a 7-joint
//! arm costs 36 numbers instead of 120 per operation on the 14-joint dual arm.
//!
//! The data filled is what the law reads: the kinematics' origins, CoMs, axes, grasp points and
//! ρ_c, the inertia's I_i^W, J_c and Ĩ_bm, and J_v. The attitudes, joint positions, Ĩ_b, the spin
//! Ĩ_b⁻¹Ĩ_bm, H and J_g are left empty.

use super::SpatialModel;
use super::algebra::{add, cross, scale_f, sub, zero3};
use super::jacobian::linear_jacobian_into;
use super::robot::SpatialData;
use crate::model::dual2::Dual2Sym;
use crate::model::robot::Attitude;

/// The lanes of the per-arm pass: the longest arm it serves.
pub const ARM_LANES: usize = 7;

/// The per-arm pass's numbers.
pub type ArmDual = Dual2Sym<ARM_LANES, { ARM_LANES * (ARM_LANES + 1) / 2 }>;

/// Whether [`update_law`] serves `model` over `lanes` lanes: n ≤ `lanes` and no arm longer
/// than [`ARM_LANES`].
pub fn serves(model: &SpatialModel, lanes: usize) -> bool {
    model.n_joints() <= lanes && model.arms.iter().all(|arm| arm.len <= ARM_LANES)
}

/// The law's inputs at θ (θ_q on lane q of N) into `data`, and J_ω's rows into `hands`
/// (3A × n row-major), with `arms` as the per-arm pass's scratch (module docs). Needs
/// [`serves`]`(model, N)`.
pub fn update_law<const N: usize, const H: usize>(
    model: &SpatialModel,
    data: &mut SpatialData<Dual2Sym<N, H>>,
    arms: &mut SpatialData<ArmDual>,
    attitude: &Attitude,
    theta: &[f64],
    hands: &mut Vec<Dual2Sym<N, H>>,
) {
    let n = model.n_joints();
    // every arm's joint i on lane i
    let local: Vec<ArmDual> = theta
        .iter()
        .enumerate()
        .map(|(j, &v)| ArmDual::variable(v, j - model.arm_start(j)))
        .collect();
    let SpatialData { kin: ak, inertia: ai, jv: ajv, .. } = arms;
    ak.update(model, &attitude.rotation(), &local);
    // about o: the composites' ρ_c set to o (the shared lanes' ρ_c mixes the arms)
    ak.rho_c = zero3();
    ai.update_momentum(model, ak);
    linear_jacobian_into(model, ak, ai, ajv);

    // joint j's quantities go to its arm's lanes; body 0 (the base) has none
    let lanes = |j: usize| (model.arm_start(j), model.arms[model.arm_of(j)].len);
    let body = |b: usize| if b == 0 { (0, 0) } else { lanes(b - 1) };
    let one = |x: &ArmDual, (offset, len): (usize, usize)| x.embed::<N, H>(offset, len);
    let vec3 = |v: &[ArmDual; 3], at| v.map(|x| one(&x, at));

    let SpatialData { kin, inertia, jg, jv } = data;
    let m_total = model.total_mass();
    kin.rot.clear();
    kin.joint.clear();
    kin.ee_rot.clear();
    kin.origin.clear();
    kin.origin.extend(ak.origin.iter().enumerate().map(|(b, v)| vec3(v, body(b))));
    kin.com.clear();
    kin.com.extend(ak.com.iter().enumerate().map(|(b, v)| vec3(v, body(b))));
    kin.axis.clear();
    kin.axis.extend(ak.axis.iter().enumerate().map(|(j, v)| vec3(v, lanes(j))));
    kin.ee.clear();
    kin.ee.extend(model.arms.iter().zip(&ak.ee).map(|(arm, v)| vec3(v, (arm.offset, arm.len))));
    // ρ_c = Σ m_b c_b / M, summed in the kinematics' order
    let mut mc = scale_f(kin.com[0], model.bodies[0].mass);
    for (c, b) in kin.com.iter().zip(&model.bodies).skip(1) {
        mc = add(mc, scale_f(*c, b.mass));
    }
    let rho_c = scale_f(mc, 1.0 / m_total);
    kin.rho_c = rho_c;

    inertia.n = n;
    inertia.ib = [zero3(); 3];
    inertia.spin.clear();
    inertia.h.clear();
    inertia.iw.clear();
    inertia.iw.extend(ai.iw.iter().enumerate().map(|(b, m)| m.map(|r| vec3(&r, body(b)))));
    inertia.jc.clear();
    inertia.jc.extend(ai.jc.iter().enumerate().map(|(j, v)| vec3(v, lanes(j))));
    // Ĩ_bm's column j about ρ_c: L_j^o − ρ_c × P_j, P_j = M J_c's column j
    inertia.ibm.resize(3 * n, Dual2Sym::from_re(0.0));
    for j in 0..n {
        let at = lanes(j);
        let about_o = [0, 1, 2].map(|r| one(&ai.ibm[r * n + j], at));
        let l = sub(about_o, cross(rho_c, scale_f(inertia.jc[j], m_total)));
        for (r, v) in l.into_iter().enumerate() {
            inertia.ibm[r * n + j] = v;
        }
    }

    // J_v's column j depends on joint j's arm only (its own grasp point's rows, or −J_c's)
    jv.clear();
    jv.extend(ajv.iter().enumerate().map(|(e, x)| one(x, lanes(e % n))));
    jg.clear();
    hands.clear();
    hands.resize(3 * model.n_arms() * n, Dual2Sym::from_re(0.0));
    for (arm, rows) in model.arms.iter().zip(hands.chunks_exact_mut(3 * n)) {
        for j in arm.offset..arm.offset + arm.len {
            for r in 0..3 {
                rows[r * n + j] = kin.axis[j][r];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotModel;
    use crate::model::robot::seeded;

    type D14 = Dual2Sym<14, 105>;

    fn close(a: f64, b: f64, scale: f64) -> bool {
        (a - b).abs() <= 1e-12 * scale.max(1e-300)
    }

    /// Entry by entry against the generic pass over all 14 lanes (every operation on every
    /// lane): the rows of C, J_ω, the grasp points, ρ_c, and the kinetic energy of a rate whose
    /// derivatives span both arms, all to 1e-12 of each quantity's largest entry, on the
    /// spatial dual arm (arm 2 on lanes 7..14) away from its start.
    #[test]
    fn the_arms_pass_matches_the_generic_pass() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join("spatial_dual_arm.toml");
        let sc = crate::scenario::load(&path, &[]).expect("scenario");
        let robot = match &sc.robot {
            crate::model::Robot::Spatial(m) => m,
            crate::model::Robot::Planar(_) => panic!("a spatial robot"),
        };
        assert!(serves(robot, 14) && robot.n_arms() == 2 && robot.arms[1].offset == 7);
        let attitude = sc.initial.attitude;
        let theta: Vec<f64> = sc
            .initial
            .joint_angles
            .iter()
            .enumerate()
            .map(|(i, a)| a + 0.07 * (i as f64 - 6.5))
            .collect();
        let (mut generic, mut by_arms) = (robot.empty_data::<D14>(), robot.empty_data::<D14>());
        let mut arms = robot.empty_data::<ArmDual>();
        let (mut hands_g, mut hands_a) = (Vec::new(), Vec::new());
        robot.update_law(&mut generic, &attitude, &seeded(&theta), &mut hands_g);
        update_law(robot, &mut by_arms, &mut arms, &attitude, &theta, &mut hands_a);
        let rows = (3 * robot.n_arms() + 3) * robot.n_joints();
        let (mut c_g, mut c_a) = (vec![D14::from_re(0.0); rows], vec![D14::from_re(0.0); rows]);
        robot.constraint_into(&generic, &mut c_g);
        robot.constraint_into(&by_arms, &mut c_a);
        let rates: Vec<D14> = (0..14)
            .map(|i| {
                let mut g = [0.0; 14];
                g[(i * 5) % 14] = 0.3 - 0.04 * i as f64;
                D14::new(0.01 * (i as f64 - 4.0), g, [0.0; 105])
            })
            .collect();
        let ke = |d: &SpatialData<D14>| vec![robot.joint_ke_from_rates(d, &rates)];
        let flat = |v: &[[D14; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
        for (name, a, b) in [
            ("C", c_g, c_a),
            ("J_w", hands_g, hands_a),
            ("grasp points", flat(&generic.kin.ee), flat(&by_arms.kin.ee)),
            ("rho_c", generic.kin.rho_c.to_vec(), by_arms.kin.rho_c.to_vec()),
            ("kinetic energy", ke(&generic), ke(&by_arms)),
        ] {
            assert_eq!(a.len(), b.len(), "{name}");
            let big = |f: &dyn Fn(&D14) -> f64| a.iter().map(f).fold(0.0, f64::max);
            let re = big(&|x| x.re.abs());
            let g = big(&|x| x.g.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            let h = big(&|x| x.h.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            assert!(g > 0.0 && h > 0.0, "{name}: derivatives present");
            for (e, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(close(x.re, y.re, re), "{name}[{e}]: {} vs {}", x.re, y.re);
                for (k, (p, q)) in x.g.iter().zip(&y.g).enumerate() {
                    assert!(close(*p, *q, g), "{name}[{e}] lane {k}: {p} vs {q}");
                }
                for (k, (p, q)) in x.h.iter().zip(&y.h).enumerate() {
                    assert!(close(*p, *q, h), "{name}[{e}] hessian {k}: {p} vs {q}");
                }
            }
        }
    }
}
