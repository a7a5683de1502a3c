//! The generalized Jacobian J_g of eq. (5): ṫ_e = J_g θ̇ with the base motion that momentum
//! conservation imposes (r_c fixed, L = 0) already substituted (docs/model.md §3).
//!
//! End-effector k at s_e = e_k − r_c moves with ė = ẑ×s_e·ω0 + (J_e − J_c)θ̇ and
//! ω_e = ω0 + a_e θ̇; substituting ω0 = −Ĩ_bm θ̇ / Ĩ_b gives the rows
//! `[(J_e − J_c) − ẑ×s_e Ĩ_bm/Ĩ_b ; a_e − Ĩ_bm/Ĩ_b]`.

use super::kinematics::Kinematics;
use super::momentum::Inertia;
use super::scalar::{Scalar, perp};
use super::{Dims, Model};
use crate::linalg::{Size, with_sizes};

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
    let m = Dims::PLANAR.constraint_rows(model.n_arms());
    with_sizes!(n, m, {
        let _ = m;
        jacobian_sized(model, kin, inertia, jg, n)
    })
}

/// [`generalized_jacobian_into`] with the joint count as a [`Size`].
#[inline(always)]
fn jacobian_sized<D: Scalar>(
    model: &Model,
    kin: &Kinematics<D>,
    inertia: &Inertia<D>,
    jg: &mut Vec<D>,
    n: impl Size,
) {
    let n = n.get();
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

/// C = [J_v; Ĩ_bm] of the planar robot into `out` (2A + 1 rows of n, row-major): each arm's
/// attitude-fixed linear rows, J_g's linear rows (`jg`) with the base-rate term −ẑ×s_e Ĩ_bm/Ĩ_b
/// taken back out, then Ĩ_bm.
pub fn constraint_rows_into<D: Scalar>(
    model: &Model,
    kin: &Kinematics<D>,
    inertia: &Inertia<D>,
    jg: &[D],
    out: &mut [D],
) {
    let n = model.n_joints();
    let m = Dims::PLANAR.constraint_rows(model.n_arms());
    with_sizes!(n, m, constraint_sized(kin, inertia, jg, out, n, m))
}

/// [`constraint_rows_into`] with n and C's rows as [`Size`]s.
#[inline(always)]
fn constraint_sized<D: Scalar>(
    kin: &Kinematics<D>,
    inertia: &Inertia<D>,
    jg: &[D],
    out: &mut [D],
    n: impl Size,
    m: impl Size,
) {
    let (n, m) = (n.get(), m.get());
    for (k, (rows, out)) in jg.chunks_exact(3 * n).zip(out.chunks_exact_mut(2 * n)).enumerate() {
        let e = kin.ee[k];
        // ẑ × s_e = (−s_y, s_x)
        let se = [kin.rho_c[1] - e[1], e[0] - kin.rho_c[0]];
        let (x, y) = out.split_at_mut(n);
        // every slice n long: one loop without bounds checks
        let (jx, jy, spin) = (&rows[..n], &rows[n..2 * n], &inertia.spin[..n]);
        for j in 0..n {
            x[j] = jx[j] + se[0] * spin[j];
            y[j] = jy[j] + se[1] * spin[j];
        }
    }
    // Ĩ_bm, the last row
    out[(m - 1) * n..m * n].copy_from_slice(&inertia.ibm[..n]);
}
