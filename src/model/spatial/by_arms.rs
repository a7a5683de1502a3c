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
//! The joint kinetic energy ½uᵀHu of rates u goes arm by arm too ([`joint_ke`]): for joints j ≤ l
//! of one arm H_jl = z_j·L_l − (z_j × q_j)·P_l − P_j·P_l / M with q_j = p_j − ρ_c
//! (`momentum.rs`), and with L_l = L_l^o − ρ_c × P_l the ρ_c terms cancel, so
//! H_jl = A_jl − P_j·P_l / M with A_jl = z_j·L_l^o − (z_j × p_j)·P_l of one arm's joints alone, and
//! across arms H_jl = −P_j·P_l / M. So ½uᵀHu = ½ Σ_arms Σ_jl A_jl u_j u_l − |Σ_j P_j u_j|² / (2M).
//!
//! The data filled is what the law reads of it: the kinematics' axes, grasp points and ρ_c, the
//! inertia's J_c and Ĩ_bm, and J_v. The kinetic energy reads the per-arm pass ([`joint_ke`]); the
//! attitudes, positions, I_i^W, Ĩ_b, the spin Ĩ_b⁻¹Ĩ_bm, H and J_g are left empty.

use super::SpatialModel;
use super::algebra::{add, cross, dot, scale_f, sub, zero3};
use super::jacobian::{axis_rows_into, linear_jacobian_into};
use super::robot::SpatialData;
use crate::model::dual2::{Dual2Sym, packed_index};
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

    // joint j's quantities go to its arm's lanes
    let lanes = |j: usize| body_lanes(model, j + 1);
    let one = |x: &ArmDual, (offset, len): (usize, usize)| x.embed::<N, H>(offset, len);
    let vec3 = embed3::<N, H>;

    let SpatialData { kin, inertia, jg, jv } = data;
    let m_total = model.total_mass();
    for v in [&mut kin.rot, &mut kin.ee_rot] {
        v.clear();
    }
    for v in [&mut kin.joint, &mut kin.origin, &mut kin.com] {
        v.clear();
    }
    kin.axis.clear();
    kin.axis.extend(ak.axis.iter().enumerate().map(|(j, v)| vec3(v, lanes(j))));
    kin.ee.clear();
    kin.ee.extend(model.arms.iter().zip(&ak.ee).map(|(arm, v)| vec3(v, (arm.offset, arm.len))));
    // ρ_c = Σ m_b c_b / M: each arm's first moment over its own lanes, then the arms together
    let mut mc = scale_f(vec3(&ak.com[0], body_lanes(model, 0)), model.bodies[0].mass);
    for arm in &model.arms {
        let bodies = arm.offset + 1..arm.offset + arm.len + 1;
        let first = bodies
            .fold(zero3::<ArmDual>(), |acc, b| add(acc, scale_f(ak.com[b], model.bodies[b].mass)));
        mc = add(mc, vec3(&first, (arm.offset, arm.len)));
    }
    let rho_c = scale_f(mc, 1.0 / m_total);
    kin.rho_c = rho_c;

    inertia.n = n;
    inertia.ib = [zero3(); 3];
    inertia.spin.clear();
    inertia.h.clear();
    inertia.iw.clear();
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
    axis_rows_into(model, kin, hands);
}

/// ½uᵀHu at the configuration whose per-arm pass `arms` holds ([`update_law`] at the same θ),
/// for rates u = F + Sδ over N lanes (module docs). Rates with a second-order part take the
/// bodies' velocities instead, the pass's origins, CoMs and I_i^W embedded.
///
/// A_jl(θ + δ) is second order in its arm's lanes, and u_j u_l is F_jF_l plus
/// (F_jS_l + F_lS_j)·δ plus (S_j·δ)(S_l·δ). So Σ_jl A_jl u_j u_l (A symmetric) to second order
/// is Σ A_jl F_jF_l (its arm's lanes), plus 2 Σ_l b_l S_l·δ with b_l = Σ_j A_lj F_j (b_l's value
/// in the gradient, its gradient in the Hessian as b_l,g S_lᵀ + S_l b_l,gᵀ), plus
/// 2 Σ_jl A_jl S_j S_lᵀ in the Hessian: f64 work beside one pass over 7 lanes. J_c u likewise.
pub fn joint_ke<const N: usize, const H: usize>(
    model: &SpatialModel,
    arms: &SpatialData<ArmDual>,
    u: &[Dual2Sym<N, H>],
) -> Dual2Sym<N, H> {
    if u.iter().any(|x| x.h.iter().any(|&v| v != 0.0)) {
        return bodies_ke(model, arms, u);
    }
    let n = model.n_joints();
    let SpatialData { kin, inertia, .. } = arms;
    let m_total = model.total_mass();
    let zero = Dual2Sym::<N, H>::from_re(0.0);
    let mut twice_local = zero;
    let mut jc_u = [zero; 3];
    for arm in &model.arms {
        let (offset, len) = (arm.offset, arm.len);
        let joints = offset..offset + len;
        let (f, s): (Vec<f64>, Vec<[f64; N]>) = joints.clone().map(|j| (u[j].re, u[j].g)).unzip();
        // per joint of the arm: z_j × p_j, P_j and L_j^o; then A_jl = A_lj
        let w: Vec<[ArmDual; 3]> =
            joints.clone().map(|j| cross(kin.axis[j], kin.joint[j])).collect();
        let p: Vec<[ArmDual; 3]> =
            joints.clone().map(|j| scale_f(inertia.jc[j], m_total)).collect();
        let lo: Vec<[ArmDual; 3]> =
            joints.clone().map(|j| [0, 1, 2].map(|r| inertia.ibm[r * n + j])).collect();
        let mut a = vec![ArmDual::from_re(0.0); len * len];
        for j in 0..len {
            for l in j..len {
                let v = dot(kin.axis[offset + j], lo[l]) - dot(w[j], p[l]);
                (a[j * len + l], a[l * len + j]) = (v, v);
            }
        }
        // b_l = Σ_j A_lj F_j; Σ_jl A_jl F_j F_l = Σ_l b_l F_l
        let b: Vec<ArmDual> = (0..len)
            .map(|l| (0..len).fold(ArmDual::from_re(0.0), |acc, j| acc + a[l * len + j] * f[j]))
            .collect();
        let local = b.iter().zip(&f).fold(ArmDual::from_re(0.0), |acc, (&bl, &fl)| acc + bl * fl);
        let mut part = local.embed::<N, H>(offset, len);
        let pairs: Vec<([f64; ARM_LANES], f64)> = b.iter().map(|x| (x.g, x.re)).collect();
        add_first_order(&mut part, offset, &pairs, &s, 2.0);
        // 2 Σ_jl A_jl S_j S_lᵀ = 2 Σ_j S_j c_jᵀ with c_j = Σ_l A_jl S_l
        for (j, sj) in s.iter().enumerate() {
            let mut c = [0.0; N];
            for (l, sl) in s.iter().enumerate() {
                let ajl = 2.0 * a[j * len + l].re;
                c.iter_mut().zip(sl).for_each(|(x, &v)| *x += ajl * v);
            }
            // the sum over j is symmetric: its upper triangle row by row
            for (i, &si) in sj.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                let row = packed_index(N, i, i);
                for (h, &ck) in part.h[row..row + N - i].iter_mut().zip(&c[i..]) {
                    *h += si * ck;
                }
            }
        }
        twice_local += part;
        // J_c u: Σ_j jc_j F_j over the arm's lanes, Σ_j jc_j S_j·δ
        for (r, v) in jc_u.iter_mut().enumerate() {
            let jc_f = (0..len)
                .fold(ArmDual::from_re(0.0), |acc, j| acc + inertia.jc[offset + j][r] * f[j]);
            let mut part = jc_f.embed::<N, H>(offset, len);
            let pairs: Vec<([f64; ARM_LANES], f64)> = (0..len)
                .map(|j| (inertia.jc[offset + j][r].g, inertia.jc[offset + j][r].re))
                .collect();
            add_first_order(&mut part, offset, &pairs, &s, 1.0);
            *v += part;
        }
    }
    // |Σ_j P_j u_j|² / (2M) = (M / 2) |J_c u|²
    (twice_local - dot(jc_u, jc_u) * m_total) * 0.5
}

/// ½uᵀHu from the bodies' velocities, the per-arm pass's origins, CoMs, axes and I_i^W embedded
/// on their arms' lanes.
fn bodies_ke<const N: usize, const H: usize>(
    model: &SpatialModel,
    arms: &SpatialData<ArmDual>,
    u: &[Dual2Sym<N, H>],
) -> Dual2Sym<N, H> {
    let place = |b: usize| body_lanes(model, b);
    let vec3 = embed3::<N, H>;
    let mut bodies = SpatialData::<Dual2Sym<N, H>>::empty();
    let (kin, inertia) = (&mut bodies.kin, &mut bodies.inertia);
    let (from_kin, from_inertia) = (&arms.kin, &arms.inertia);
    kin.origin.extend(from_kin.origin.iter().enumerate().map(|(b, v)| vec3(v, place(b))));
    kin.com.extend(from_kin.com.iter().enumerate().map(|(b, v)| vec3(v, place(b))));
    kin.axis.extend(from_kin.axis.iter().enumerate().map(|(j, v)| vec3(v, place(j + 1))));
    let iw = from_inertia.iw.iter().enumerate().map(|(b, m)| m.map(|r| vec3(&r, place(b))));
    inertia.iw.extend(iw);
    inertia.joint_ke_from_rates(model, kin, u)
}

/// The lanes of the whole robot that body `b`'s quantities take: (offset, count) of its arm's
/// joints, none for the base (body 0).
fn body_lanes(model: &SpatialModel, b: usize) -> (usize, usize) {
    match b {
        0 => (0, 0),
        _ => (model.arm_start(b - 1), model.arms[model.arm_of(b - 1)].len),
    }
}

/// A 3-vector of the per-arm pass embedded on the lanes `at` = (offset, count) of N.
fn embed3<const N: usize, const H: usize>(
    v: &[ArmDual; 3],
    at: (usize, usize),
) -> [Dual2Sym<N, H>; 3] {
    v.map(|x| x.embed::<N, H>(at.0, at.1))
}

/// Adds to `x` (N lanes) k·Σ_j y_j S_j·δ for numbers y_j of one arm's lanes (offset on):
/// k·Σ_j y_j S_j to the gradient and k·Σ_j (y_j,g S_jᵀ + S_j y_j,gᵀ) to the Hessian, from each
/// y_j's gradient (arm lanes) and value in `pairs`.
fn add_first_order<const N: usize, const H: usize>(
    x: &mut Dual2Sym<N, H>,
    offset: usize,
    pairs: &[([f64; ARM_LANES], f64)],
    s: &[[f64; N]],
    k: f64,
) {
    for ((yg, yre), sj) in pairs.iter().zip(s) {
        x.g.iter_mut().zip(sj).for_each(|(g, &v)| *g += k * yre * v);
        for (p, &ygp) in yg.iter().enumerate().filter(|(_, v)| **v != 0.0) {
            let i = offset + p;
            let t = k * ygp;
            // row i of the full matrix gets t·S_j, column i too: (i, q) and (q, i)
            for (q, &sq) in sj.iter().enumerate() {
                let (lo, hi) = (i.min(q), i.max(q));
                let add = if q == i { 2.0 * t * sq } else { t * sq };
                x.h[packed_index(N, lo, hi)] += add;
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
    /// derivatives span both arms (from the bodies' velocities and by [`joint_ke`]), all to 1e-12 of each quantity's largest entry, on the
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
        // rates with a second-order part take the bodies' velocities
        let mut curved = rates.clone();
        curved[3] = curved[3] * curved[5];
        let curved_ke = |d: &SpatialData<D14>| vec![robot.joint_ke_from_rates(d, &curved)];
        let flat = |v: &[[D14; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
        for (name, a, b) in [
            ("C", c_g, c_a),
            ("J_w", hands_g, hands_a),
            ("grasp points", flat(&generic.kin.ee), flat(&by_arms.kin.ee)),
            ("rho_c", generic.kin.rho_c.to_vec(), by_arms.kin.rho_c.to_vec()),
            ("kinetic energy by arms", ke(&generic), vec![joint_ke(robot, &arms, &rates)]),
            ("by the bodies", curved_ke(&generic), vec![joint_ke(robot, &arms, &curved)]),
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
