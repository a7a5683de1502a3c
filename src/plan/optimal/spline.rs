//! The C¹ control: ζ̇(t) ∈ R^Z (Z = ang·A: one component per arm planar, three spatial) as a cubic Hermite spline on the collocation mesh
//! (docs/model.md §6, Section IV-B).
//!
//! On interval k = [t_k, t_{k+1}], h = t_{k+1} − t_k, s = (t − t_k)/h:
//! ζ̇(t) = h00(s) z_k + h·h10(s) u_k + h01(s) z_{k+1} + h·h11(s) u_{k+1},
//! with node values z_k = ζ̇(t_k) and node slopes u_k = ζ̈(t_k). Value and slope are shared by
//! neighbouring intervals, so ζ̇ is continuously differentiable on [0, T] (torques stay continuous
//! after t = 0); z_0 = 0 is the start at rest, u_0 = ζ̈(0) is free.
//!
//! * ζ̈ is piecewise quadratic, so w∫‖ζ̈‖² dt is an exact quadratic form: on each interval
//!   ∫ ζ̈² dt = h Σ_g ω_g ζ̈(s_g)² with the 3-point Gauss–Legendre rule on [0, 1] (exact to degree 5).
//!   Its square roots are the Gauss–Newton residuals of the smoothing term.
//! * The Bernstein coefficients of the cubic on interval k are z_k, z_k + h u_k/3,
//!   z_{k+1} − h u_{k+1}/3, z_{k+1}; by the convex-hull property, bounding them bounds ζ̇(t)
//!   on the whole interval, not only at sample points.

use crate::model::Scalar;
use crate::reactionless::ZetaLaw;

/// 3-point Gauss–Legendre nodes and weights on [0, 1].
pub const GAUSS3: [(f64, f64); 3] = [
    (0.112_701_665_379_258_31, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Hermite basis [h00, h10, h01, h11] at s ∈ [0, 1].
pub fn basis(s: f64) -> [f64; 4] {
    let s2 = s * s;
    let s3 = s2 * s;
    [2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2]
}

/// d/ds of the Hermite basis.
pub fn basis_d(s: f64) -> [f64; 4] {
    let s2 = s * s;
    [6.0 * s2 - 6.0 * s, 3.0 * s2 - 4.0 * s + 1.0, -6.0 * s2 + 6.0 * s, 3.0 * s2 - 2.0 * s]
}

/// d²/ds² of the Hermite basis.
pub fn basis_dd(s: f64) -> [f64; 4] {
    [12.0 * s - 6.0, 6.0 * s - 4.0, -12.0 * s + 6.0, 6.0 * s - 2.0]
}

/// Weights of (z_k, u_k, z_{k+1}, u_{k+1}) in ζ̇(t_k + s h).
pub fn value_weights(s: f64, h: f64) -> [f64; 4] {
    let b = basis(s);
    [b[0], h * b[1], b[2], h * b[3]]
}

/// Weights of (z_k, u_k, z_{k+1}, u_{k+1}) in ζ̈(t_k + s h).
pub fn slope_weights(s: f64, h: f64) -> [f64; 4] {
    let b = basis_d(s);
    [b[0] / h, b[1], b[2] / h, b[3]]
}

/// A cubic Hermite ζ̇(t).
#[derive(Debug, Clone, PartialEq)]
pub struct Spline {
    /// mesh t_0 = 0 < … < t_N = T
    pub mesh: Vec<f64>,
    /// node values z_k (N + 1, each of length A)
    pub z: Vec<Vec<f64>>,
    /// node slopes u_k = ζ̈(t_k)
    pub u: Vec<Vec<f64>>,
}

impl Spline {
    pub fn intervals(&self) -> usize {
        self.mesh.len() - 1
    }

    /// The interval holding t and the local coordinate s ∈ [0, 1] (t is clamped to [0, T]).
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.intervals();
        let k = match self.mesh.binary_search_by(|m| m.total_cmp(&t)) {
            Ok(i) => i.min(n - 1),
            Err(i) => i.saturating_sub(1).min(n - 1),
        };
        let h = self.mesh[k + 1] - self.mesh[k];
        (k, ((t - self.mesh[k]) / h).clamp(0.0, 1.0))
    }

    fn combine(&self, k: usize, w: [f64; 4]) -> Vec<f64> {
        (0..self.z[0].len()).map(|c| self.combine_one(k, w, c)).collect()
    }

    /// Component c of the combination w of interval k's node values and slopes.
    fn combine_one(&self, k: usize, w: [f64; 4], c: usize) -> f64 {
        w[0] * self.z[k][c]
            + w[1] * self.u[k][c]
            + w[2] * self.z[k + 1][c]
            + w[3] * self.u[k + 1][c]
    }

    /// ζ̇(t).
    pub fn value(&self, t: f64) -> Vec<f64> {
        let (k, s) = self.locate(t);
        self.combine(k, value_weights(s, self.mesh[k + 1] - self.mesh[k]))
    }

    /// ζ̈(t).
    pub fn slope(&self, t: f64) -> Vec<f64> {
        let (k, s) = self.locate(t);
        self.combine(k, slope_weights(s, self.mesh[k + 1] - self.mesh[k]))
    }

    /// ζ⃛(t) (piecewise linear, discontinuous at the nodes).
    pub fn curvature(&self, t: f64) -> Vec<f64> {
        let (k, s) = self.locate(t);
        let h = self.mesh[k + 1] - self.mesh[k];
        let b = basis_dd(s);
        self.combine(k, [b[0] / (h * h), b[1] / h, b[2] / (h * h), b[3] / h])
    }

    /// ∫₀ᵀ ‖ζ̈‖² dt, exact (3-point Gauss on each interval of the piecewise quadratic ζ̈).
    pub fn slope_energy(&self) -> f64 {
        let mut sum = 0.0;
        for k in 0..self.intervals() {
            let h = self.mesh[k + 1] - self.mesh[k];
            for &(s, w) in &GAUSS3 {
                let v = self.combine(k, slope_weights(s, h));
                sum += h * w * v.iter().map(|x| x * x).sum::<f64>();
            }
        }
        sum
    }

    /// max over [0, T] of ‖ζ̇‖∞ bounded from above by the Bernstein coefficients.
    pub fn bernstein_max(&self) -> f64 {
        let mut m = 0.0f64;
        for k in 0..self.intervals() {
            let h = self.mesh[k + 1] - self.mesh[k];
            for c in 0..self.z[0].len() {
                for v in [
                    self.z[k][c],
                    self.z[k][c] + h * self.u[k][c] / 3.0,
                    self.z[k + 1][c] - h * self.u[k + 1][c] / 3.0,
                    self.z[k + 1][c],
                ] {
                    m = m.max(v.abs());
                }
            }
        }
        m
    }
}

/// The spline as a ζ̇ law of the reactionless core. On dual time t = t₀ + ε, the dual part of
/// ζ̇ carries ζ̈(t₀), so `sample_plan` gets θ̈ = … + G ζ̈ exactly.
pub struct SplineLaw<'a>(pub &'a Spline);

impl ZetaLaw for SplineLaw<'_> {
    fn open_loop_into<D: Scalar>(&self, t: D, zeta: &mut Vec<D>) -> bool {
        // ζ̇ and ζ̈ at t's real part from one interval lookup: ζ̇(t0) + (t − t0) ζ̈(t0) carries
        // the exact first derivative when t is a dual number
        let t0 = t.val();
        let sp = self.0;
        let (k, s) = sp.locate(t0);
        let h = sp.mesh[k + 1] - sp.mesh[k];
        let (wv, wd) = (value_weights(s, h), slope_weights(s, h));
        zeta.clear();
        zeta.extend(
            (0..sp.z[0].len()).map(|c| {
                D::c(sp.combine_one(k, wv, c)) + (t - D::c(t0)) * sp.combine_one(k, wd, c)
            }),
        );
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Spline {
        Spline {
            mesh: vec![0.0, 0.7, 1.5, 3.0],
            z: vec![vec![0.0, 0.0], vec![0.3, -0.2], vec![-0.1, 0.4], vec![0.2, 0.1]],
            u: vec![vec![0.5, -1.0], vec![0.1, 0.2], vec![-0.3, 0.7], vec![0.0, -0.4]],
        }
    }

    #[test]
    fn spline_is_c1_and_interpolates() {
        let s = sample();
        for k in 1..3 {
            let t = s.mesh[k];
            for (e, sign) in [(1e-9, 1.0), (-1e-9, -1.0)] {
                let _ = sign;
                let v = s.value(t + e);
                let d = s.slope(t + e);
                for c in 0..2 {
                    assert!((v[c] - s.z[k][c]).abs() < 1e-8);
                    assert!((d[c] - s.u[k][c]).abs() < 1e-7);
                }
            }
        }
        // slope is the derivative of the value
        for &t in &[0.2, 1.0, 2.2] {
            let h = 1e-6;
            let (a, b) = (s.value(t + h), s.value(t - h));
            let d = s.slope(t);
            for c in 0..2 {
                assert!(((a[c] - b[c]) / (2.0 * h) - d[c]).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn slope_energy_matches_fine_quadrature() {
        let s = sample();
        let m = 200_000;
        let dt = 3.0 / m as f64;
        let mut fine = 0.0;
        for i in 0..m {
            let d = s.slope((i as f64 + 0.5) * dt);
            fine += dt * d.iter().map(|x| x * x).sum::<f64>();
        }
        assert!((fine - s.slope_energy()).abs() < 1e-8 * fine.max(1.0));
    }

    #[test]
    fn bernstein_bounds_the_curve() {
        let s = sample();
        let b = s.bernstein_max();
        for i in 0..=3000 {
            for v in s.value(3.0 * i as f64 / 3000.0) {
                assert!(v.abs() <= b + 1e-15);
            }
        }
    }
}
