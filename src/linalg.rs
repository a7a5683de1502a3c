//! Small dense linear algebra, generic over the model's scalar (f64 or a dual number), so that
//! solves through J_g and the KKT systems carry exact derivatives. Pivoting looks at real parts.

use crate::model::scalar::Scalar;

/// LU factorization with partial pivoting of an n×n row-major matrix.
#[derive(Debug, Clone)]
pub struct Lu<D> {
    n: usize,
    a: Vec<D>,
    perm: Vec<usize>,
}

impl<D: Scalar> Lu<D> {
    /// Factors `a` (n×n, row-major). Returns None when a pivot is exactly zero.
    pub fn new(mut a: Vec<D>, n: usize) -> Option<Lu<D>> {
        debug_assert_eq!(a.len(), n * n);
        let mut perm: Vec<usize> = (0..n).collect();
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].val().abs();
            for r in k + 1..n {
                let v = a[r * n + k].val().abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            if p != k {
                for c in 0..n {
                    a.swap(k * n + c, p * n + c);
                }
                perm.swap(k, p);
            }
            let piv = a[k * n + k];
            for r in k + 1..n {
                let f = a[r * n + k] / piv;
                a[r * n + k] = f;
                for c in k + 1..n {
                    let u = a[k * n + c];
                    a[r * n + c] -= f * u;
                }
            }
        }
        Some(Lu { n, a, perm })
    }

    /// The determinant.
    pub fn det(&self) -> D {
        let n = self.n;
        let mut d = D::c(1.0);
        for k in 0..n {
            d *= self.a[k * n + k];
        }
        // parity of the row permutation
        let mut seen = vec![false; n];
        let mut odd = false;
        for start in 0..n {
            let (mut i, mut len) = (start, 0);
            while !seen[i] {
                seen[i] = true;
                i = self.perm[i];
                len += 1;
            }
            if len > 0 && len % 2 == 0 {
                odd = !odd;
            }
        }
        if odd { -d } else { d }
    }

    /// Solves A x = b.
    pub fn solve(&self, b: &[D]) -> Vec<D> {
        let n = self.n;
        let mut x: Vec<D> = self.perm.iter().map(|&p| b[p]).collect();
        for r in 0..n {
            for c in 0..r {
                let v = x[c];
                x[r] -= self.a[r * n + c] * v;
            }
        }
        for r in (0..n).rev() {
            for c in r + 1..n {
                let v = x[c];
                x[r] -= self.a[r * n + c] * v;
            }
            x[r] = x[r] / self.a[r * n + r];
        }
        x
    }

    /// Solves Aᵀ x = b.
    pub fn solve_transpose(&self, b: &[D]) -> Vec<D> {
        let n = self.n;
        // Aᵀ = Uᵀ Lᵀ P  →  Uᵀ y = b, Lᵀ z = y, x = Pᵀ z
        let mut y = b.to_vec();
        for r in 0..n {
            for c in 0..r {
                let v = y[c];
                y[r] -= self.a[c * n + r] * v;
            }
            y[r] = y[r] / self.a[r * n + r];
        }
        for r in (0..n).rev() {
            for c in r + 1..n {
                let v = y[c];
                y[r] -= self.a[c * n + r] * v;
            }
        }
        let mut x = vec![D::c(0.0); n];
        for (i, &p) in self.perm.iter().enumerate() {
            x[p] = y[i];
        }
        x
    }
}

/// A (rows×cols, row-major) times x.
pub fn mat_vec<D: Scalar>(a: &[D], rows: usize, cols: usize, x: &[D]) -> Vec<D> {
    (0..rows)
        .map(|r| (0..cols).fold(D::c(0.0), |acc, c| acc + a[r * cols + c] * x[c]))
        .collect()
}

/// Aᵀ (A is rows×cols, row-major) times y.
pub fn mat_t_vec<D: Scalar>(a: &[D], rows: usize, cols: usize, y: &[D]) -> Vec<D> {
    let mut out = vec![D::c(0.0); cols];
    for r in 0..rows {
        for c in 0..cols {
            out[c] += a[r * cols + c] * y[r];
        }
    }
    out
}

/// A Aᵀ for a rows×cols row-major A.
pub fn gram_rows<D: Scalar>(a: &[D], rows: usize, cols: usize) -> Vec<D> {
    let mut g = vec![D::c(0.0); rows * rows];
    for i in 0..rows {
        for j in i..rows {
            let mut s = D::c(0.0);
            for c in 0..cols {
                s += a[i * cols + c] * a[j * cols + c];
            }
            g[i * rows + j] = s;
            g[j * rows + i] = s;
        }
    }
    g
}
