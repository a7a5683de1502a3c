//! Task Jacobians and the generalized Jacobian of the spatial robot (docs/model.md §3, read in
//! 3-D).
//!
//! Grasp point k at s_e = e_k − ρ_c moves with ė = ω0 × s_e + (J_e − J_c) θ̇ and its tip with
//! ω_e = ω0 + J_ω θ̇, where J_e has columns z_j × (e_k − p_j) and J_ω columns z_j for the joints
//! of arm k (zero elsewhere). Substituting ω0 = −Ĩ_b⁻¹Ĩ_bm θ̇ (L = 0) gives the rows
//! `[J_v + [s_e]× Ĩ_b⁻¹Ĩ_bm ; J_ω − Ĩ_b⁻¹Ĩ_bm]` with J_v = J_e − J_c.

use super::SpatialModel;
use super::algebra::{cross, sub};
use super::kinematics::SpatialKinematics;
use super::momentum::SpatialInertia;
use crate::model::scalar::Scalar;

/// The attitude-fixed task Jacobians: `jv` = J_v = J_e − J_c and `jw` = J_ω, each 3A × n
/// row-major, arm 1's x, y, z rows first. Reads only J_c of `inertia`
/// ([`SpatialInertia::update_coupling`] suffices).
pub fn task_jacobians_into<D: Scalar>(
    model: &SpatialModel,
    kin: &SpatialKinematics<D>,
    inertia: &SpatialInertia<D>,
    jv: &mut Vec<D>,
    jw: &mut Vec<D>,
) {
    linear_jacobian_into(model, kin, inertia, jv);
    axis_rows_into(model, kin, jw);
}

/// J_ω at a fixed base attitude alone, 3A × n row-major: in arm k's rows, column j is the axis
/// z_j for the joints j of arm k and zero elsewhere.
pub fn axis_rows_into<D: Scalar>(
    model: &SpatialModel,
    kin: &SpatialKinematics<D>,
    jw: &mut Vec<D>,
) {
    let n = model.n_joints();
    jw.clear();
    jw.resize(3 * model.n_arms() * n, D::c(0.0));
    for (arm, rows) in model.arms.iter().zip(jw.chunks_exact_mut(3 * n)) {
        for j in arm.offset..arm.offset + arm.len {
            for (r, &z) in kin.axis[j].iter().enumerate() {
                rows[r * n + j] = z;
            }
        }
    }
}

/// J_v = J_e − J_c alone (the rows of C the reactionless law reads; J_ω is the angular rows
/// of J_g with the base's counter-rotation added back, which the law reads from J_g), 3A × n
/// row-major.
pub fn linear_jacobian_into<D: Scalar>(
    model: &SpatialModel,
    kin: &SpatialKinematics<D>,
    inertia: &SpatialInertia<D>,
    jv: &mut Vec<D>,
) {
    let n = model.n_joints();
    // every entry is written before it is read
    jv.resize(3 * model.n_arms() * n, D::c(0.0));
    for ((k, arm), v_rows) in model.arms.iter().enumerate().zip(jv.chunks_exact_mut(3 * n)) {
        let e = kin.ee[k];
        for j in 0..n {
            let jc = inertia.jc[j];
            let v = if (arm.offset..arm.offset + arm.len).contains(&j) {
                sub(cross(kin.axis[j], sub(e, kin.joint[j])), jc)
            } else {
                [-jc[0], -jc[1], -jc[2]]
            };
            for r in 0..3 {
                v_rows[r * n + j] = v[r];
            }
        }
    }
}

/// J_g with L = 0 substituted, 6A × n row-major; rows per arm: v_x, v_y, v_z, ω_x, ω_y, ω_z.
/// Reads Ĩ_b⁻¹Ĩ_bm and J_c of `inertia` ([`SpatialInertia::update_coupling`] suffices).
pub fn generalized_jacobian_into<D: Scalar>(
    model: &SpatialModel,
    kin: &SpatialKinematics<D>,
    inertia: &SpatialInertia<D>,
    jg: &mut Vec<D>,
) {
    let n = model.n_joints();
    let zero = D::c(0.0);
    // every entry is written before it is read
    jg.resize(6 * model.n_arms() * n, zero);
    let spin = &inertia.spin;
    for ((k, arm), rows) in model.arms.iter().enumerate().zip(jg.chunks_exact_mut(6 * n)) {
        let e = kin.ee[k];
        let se = sub(e, kin.rho_c);
        for j in 0..n {
            let jc = inertia.jc[j];
            let w = [spin[j], spin[n + j], spin[2 * n + j]];
            // [s_e]× w
            let sw = cross(se, w);
            let (mut v, mut om) =
                ([sw[0] - jc[0], sw[1] - jc[1], sw[2] - jc[2]], [-w[0], -w[1], -w[2]]);
            if (arm.offset..arm.offset + arm.len).contains(&j) {
                let z = kin.axis[j];
                let col = cross(z, sub(e, kin.joint[j]));
                for r in 0..3 {
                    v[r] += col[r];
                    om[r] += z[r];
                }
            }
            for r in 0..3 {
                rows[r * n + j] = v[r];
                rows[(r + 3) * n + j] = om[r];
            }
        }
    }
}
