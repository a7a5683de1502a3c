//! The generalized Jacobian J_g of eq. (5): ṫ_e = J_g θ̇ with the base motion that momentum
//! conservation imposes (r_c fixed, L = 0) already substituted (docs/model.md §3).
//!
//! End-effector k at s_e = e_k − r_c moves with ė = ẑ×s_e·ω0 + (J_e − J_c)θ̇ and
//! ω_e = ω0 + a_e θ̇; substituting ω0 = −Ĩ_bm θ̇ / Ĩ_b gives the rows
//! `[(J_e − J_c) − ẑ×s_e Ĩ_bm/Ĩ_b ; a_e − Ĩ_bm/Ĩ_b]`.

use super::Model;
use super::kinematics::Kinematics;
use super::momentum::Inertia;
use super::scalar::{Scalar, perp};

/// J_g, 3A × n row-major; rows per arm: v_x, v_y, ω.
pub fn generalized_jacobian<D: Scalar>(
    model: &Model,
    kin: &Kinematics<D>,
    inertia: &Inertia<D>,
) -> Vec<D> {
    let mut jg = Vec::new();
    generalized_jacobian_into(model, kin, inertia, &mut jg);
    jg
}

/// [`generalized_jacobian`] into `jg`, reusing its storage.
pub fn generalized_jacobian_into<D: Scalar>(
    model: &Model,
    kin: &Kinematics<D>,
    inertia: &Inertia<D>,
    jg: &mut Vec<D>,
) {
    let n = model.n_joints();
    // every entry is written before it is read
    jg.resize(3 * model.n_arms() * n, D::c(0.0));
    for ((k, arm), rows) in model.arms.iter().enumerate().zip(jg.chunks_exact_mut(3 * n)) {
        let e = kin.ee[k];
        let se = perp([e[0] - kin.rho_c[0], e[1] - kin.rho_c[1]]);
        let (r0, rest) = rows.split_at_mut(n);
        let (r1, r2) = rest.split_at_mut(n);
        // every slice n long: one loop without bounds checks
        let (spin, jc) = (&inertia.spin[..n], &inertia.jc[..n]);
        for j in 0..n {
            let w = spin[j];
            r0[j] = -jc[j][0] - se[0] * w;
            r1[j] = -jc[j][1] - se[1] * w;
            r2[j] = -w;
        }
        let first = model.offset(k);
        for m in first..first + arm.links.len() {
            let col = kin.column(e, m);
            r0[m] += col[0];
            r1[m] += col[1];
            r2[m] += D::c(1.0);
        }
    }
}
