//! 3-vectors and 3 × 3 matrices (row-major `[[D; 3]; 3]`) over the model's scalar, for the
//! spatial kernels: fixed-size, inlined, no allocation.

use crate::model::scalar::Scalar;

/// A 3 × 3 matrix of f64, row-major.
pub type Mat3 = [[f64; 3]; 3];

/// The 3 × 3 identity.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[inline]
pub fn zero3<D: Scalar>() -> [D; 3] {
    [D::c(0.0); 3]
}

#[inline]
pub fn zero33<D: Scalar>() -> [[D; 3]; 3] {
    [[D::c(0.0); 3]; 3]
}

#[inline]
pub fn lift3<D: Scalar>(v: &[f64; 3]) -> [D; 3] {
    [D::c(v[0]), D::c(v[1]), D::c(v[2])]
}

#[inline]
pub fn lift33<D: Scalar>(m: &Mat3) -> [[D; 3]; 3] {
    [lift3(&m[0]), lift3(&m[1]), lift3(&m[2])]
}

#[inline]
pub fn add<D: Scalar>(a: [D; 3], b: [D; 3]) -> [D; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn sub<D: Scalar>(a: [D; 3], b: [D; 3]) -> [D; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn scale<D: Scalar>(a: [D; 3], s: D) -> [D; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// a s for a constant s (the product with `D::c(s)` without its zero derivative terms).
#[inline]
pub fn scale_f<D: Scalar>(a: [D; 3], s: f64) -> [D; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
pub fn dot<D: Scalar>(a: [D; 3], b: [D; 3]) -> D {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b
#[inline]
pub fn cross<D: Scalar>(a: [D; 3], b: [D; 3]) -> [D; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// A v
#[inline]
pub fn mat_vec<D: Scalar>(a: &[[D; 3]; 3], v: [D; 3]) -> [D; 3] {
    [dot(a[0], v), dot(a[1], v), dot(a[2], v)]
}

/// A v, with a constant v.
#[inline]
pub fn mat_vec_f<D: Scalar>(a: &[[D; 3]; 3], v: &[f64; 3]) -> [D; 3] {
    let row = |r: &[D; 3]| r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
    [row(&a[0]), row(&a[1]), row(&a[2])]
}

/// A B
#[inline]
pub fn mat_mul<D: Scalar>(a: &[[D; 3]; 3], b: &[[D; 3]; 3]) -> [[D; 3]; 3] {
    let mut c = zero33();
    for (ci, ai) in c.iter_mut().zip(a) {
        for (j, cij) in ci.iter_mut().enumerate() {
            *cij = ai[0] * b[0][j] + ai[1] * b[1][j] + ai[2] * b[2][j];
        }
    }
    c
}

/// A B, with a constant B.
#[inline]
pub fn mat_mul_f<D: Scalar>(a: &[[D; 3]; 3], b: &Mat3) -> [[D; 3]; 3] {
    let mut c = zero33();
    for (ci, ai) in c.iter_mut().zip(a) {
        for (j, cij) in ci.iter_mut().enumerate() {
            *cij = ai[0] * b[0][j] + ai[1] * b[1][j] + ai[2] * b[2][j];
        }
    }
    c
}

/// R I Rᵀ for a constant symmetric I; the result is symmetric by construction.
#[inline]
pub fn rotate_tensor<D: Scalar>(r: &[[D; 3]; 3], i: &Mat3) -> [[D; 3]; 3] {
    let ri = mat_mul_f(r, i);
    let mut out = zero33();
    for a in 0..3 {
        for b in a..3 {
            let v = dot(ri[a], r[b]);
            out[a][b] = v;
            out[b][a] = v;
        }
    }
    out
}

/// |s|² 𝟙 − s sᵀ = [s]×ᵀ[s]×, times m, added to `k`.
#[inline]
pub fn add_point_inertia<D: Scalar>(k: &mut [[D; 3]; 3], s: [D; 3], m: f64) {
    let ms = scale_f(s, m);
    let d2 = dot(ms, s);
    for a in 0..3 {
        for b in 0..3 {
            k[a][b] -= ms[a] * s[b];
        }
        k[a][a] += d2;
    }
}

/// A + B
#[inline]
pub fn mat_add<D: Scalar>(a: &mut [[D; 3]; 3], b: &[[D; 3]; 3]) {
    for (ra, rb) in a.iter_mut().zip(b) {
        for (x, &y) in ra.iter_mut().zip(rb) {
            *x += y;
        }
    }
}

/// The inverse of a symmetric 3 × 3 matrix by its adjugate (the caller guarantees it is
/// invertible: Ĩ_b is positive definite for any body with mass or inertia).
#[inline]
pub fn inverse_sym<D: Scalar>(a: &[[D; 3]; 3]) -> [[D; 3]; 3] {
    let c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    let c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
    let c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
    let c11 = a[0][0] * a[2][2] - a[0][2] * a[2][0];
    let c12 = a[0][1] * a[2][0] - a[0][0] * a[2][1];
    let c22 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
    let inv = D::c(1.0) / det;
    let (c00, c01, c02, c11, c12, c22) =
        (c00 * inv, c01 * inv, c02 * inv, c11 * inv, c12 * inv, c22 * inv);
    [[c00, c01, c02], [c01, c11, c12], [c02, c12, c22]]
}

/// |a|
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The unit quaternion [w, x, y, z] (scalar first, Hamilton) of a rotation matrix, with w ≥ 0
/// (Shepperd's method: the largest of the four squared components is taken by its root, the
/// others from the off-diagonal sums, so no cancellation near any angle).
pub fn quaternion_of(r: &Mat3) -> [f64; 4] {
    let trace = r[0][0] + r[1][1] + r[2][2];
    let q = if trace >= r[0][0].max(r[1][1]).max(r[2][2]) {
        let w = 0.5 * (1.0 + trace).max(0.0).sqrt();
        let f = 0.25 / w;
        [w, (r[2][1] - r[1][2]) * f, (r[0][2] - r[2][0]) * f, (r[1][0] - r[0][1]) * f]
    } else if r[0][0] >= r[1][1] && r[0][0] >= r[2][2] {
        let x = 0.5 * (1.0 + r[0][0] - r[1][1] - r[2][2]).max(0.0).sqrt();
        let f = 0.25 / x;
        [(r[2][1] - r[1][2]) * f, x, (r[0][1] + r[1][0]) * f, (r[0][2] + r[2][0]) * f]
    } else if r[1][1] >= r[2][2] {
        let y = 0.5 * (1.0 - r[0][0] + r[1][1] - r[2][2]).max(0.0).sqrt();
        let f = 0.25 / y;
        [(r[0][2] - r[2][0]) * f, (r[0][1] + r[1][0]) * f, y, (r[1][2] + r[2][1]) * f]
    } else {
        let z = 0.5 * (1.0 - r[0][0] - r[1][1] + r[2][2]).max(0.0).sqrt();
        let f = 0.25 / z;
        [(r[1][0] - r[0][1]) * f, (r[0][2] + r[2][0]) * f, (r[1][2] + r[2][1]) * f, z]
    };
    if q[0] < 0.0 { q.map(|x| -x) } else { q }
}

/// The rotation matrix of a unit quaternion [w, x, y, z] (scalar first, Hamilton).
pub fn rotation_of(q: [f64; 4]) -> Mat3 {
    let [w, x, y, z] = q;
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}
