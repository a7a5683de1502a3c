//! The transcription's layout: the mesh and its points, where each variable sits in x, and the
//! bounded quantities (inequality rows).

use super::Transcription;
use crate::plan::optimal::spline::{Spline, value_weights};

/// What an inequality row bounds.
#[derive(Debug, Clone, Copy)]
pub(super) enum Row {
    /// ±(Bernstein coefficient q ∈ {1, 2, 3} of ζ̇_c on interval k) ≤ bound (coefficient 0 is
    /// coefficient 3 of the interval before, or z_0 = 0)
    Zeta { k: usize, c: usize, q: usize },
    /// ±θ_i at point p within its limits
    Angle { p: usize, i: usize },
    /// ±θ̇_i at point p ≤ limit
    Rate { p: usize, i: usize },
}

impl Transcription<'_, '_> {
    /// Number of points (N d + 1).
    pub fn points(&self) -> usize {
        self.intervals * self.d + 1
    }

    pub fn n_vars(&self) -> usize {
        self.intervals * self.d * self.n + self.intervals * self.a + (self.intervals + 1) * self.a
    }

    /// Time of point p.
    pub fn time(&self, p: usize) -> f64 {
        let (k, s) = self.locate(p);
        self.mesh[k] + s * (self.mesh[k + 1] - self.mesh[k])
    }

    /// All point times.
    pub fn times(&self) -> Vec<f64> {
        (0..self.points()).map(|p| self.time(p)).collect()
    }

    /// Interval and local coordinate s ∈ [0, 1] of point p (the final point: last interval, s = 1).
    pub(super) fn locate(&self, p: usize) -> (usize, f64) {
        if p >= self.intervals * self.d {
            (self.intervals - 1, 1.0)
        } else {
            (p / self.d, 0.5 * (self.lgr.points[p % self.d] + 1.0))
        }
    }

    pub(super) fn h(&self, k: usize) -> f64 {
        self.mesh[k + 1] - self.mesh[k]
    }

    /// Index of θ at point p (None for p = 0).
    pub(super) fn theta_var(&self, p: usize) -> Option<usize> {
        if p == 0 { None } else { Some((p - 1) * self.n) }
    }

    fn z_var(&self, k: usize, c: usize) -> Option<usize> {
        if k == 0 { None } else { Some(self.intervals * self.d * self.n + (k - 1) * self.a + c) }
    }

    fn u_var(&self, k: usize, c: usize) -> usize {
        self.intervals * self.d * self.n + self.intervals * self.a + k * self.a + c
    }

    /// The control variables (z_k, u_k, z_{k+1}, u_{k+1}) of component c on interval k.
    pub(super) fn ctrl_vars(&self, k: usize, c: usize) -> [Option<usize>; 4] {
        [self.z_var(k, c), Some(self.u_var(k, c)), self.z_var(k + 1, c), Some(self.u_var(k + 1, c))]
    }

    /// θ at point p.
    pub(super) fn theta<'s>(&'s self, x: &'s [f64], p: usize) -> &'s [f64] {
        match self.theta_var(p) {
            None => &self.theta0,
            Some(v) => &x[v..v + self.n],
        }
    }

    /// Σ_q w_q (control variable q of component c on interval k).
    pub(super) fn ctrl_value(&self, x: &[f64], k: usize, c: usize, w: [f64; 4]) -> f64 {
        self.ctrl_vars(k, c).iter().zip(w).map(|(v, w)| v.map_or(0.0, |i| w * x[i])).sum()
    }

    /// ζ̇ at point p.
    pub(super) fn zeta_at(&self, x: &[f64], p: usize) -> Vec<f64> {
        let (k, s) = self.locate(p);
        let w = value_weights(s, self.h(k));
        (0..self.a).map(|c| self.ctrl_value(x, k, c, w)).collect()
    }

    /// The control of x as a spline.
    pub fn spline(&self, x: &[f64]) -> Spline {
        let z = (0..=self.intervals)
            .map(|k| (0..self.a).map(|c| self.z_var(k, c).map_or(0.0, |i| x[i])).collect())
            .collect();
        let u = (0..=self.intervals)
            .map(|k| (0..self.a).map(|c| x[self.u_var(k, c)]).collect())
            .collect();
        Spline { mesh: self.mesh.clone(), z, u }
    }

    /// The initial guess x for a control spline and θ at every point.
    pub fn pack(&self, spline: &Spline, thetas: &[Vec<f64>]) -> Vec<f64> {
        let mut x = vec![0.0; self.n_vars()];
        for (p, th) in thetas.iter().enumerate() {
            if let Some(v) = self.theta_var(p) {
                x[v..v + self.n].copy_from_slice(th);
            }
        }
        for k in 0..=self.intervals {
            for c in 0..self.a {
                if let Some(i) = self.z_var(k, c) {
                    x[i] = spline.z[k][c];
                }
                x[self.u_var(k, c)] = spline.u[k][c];
            }
        }
        x
    }

    /// The bounded quantities with their bounds, in row order: the ζ̇ coefficients of every
    /// interval, then per point p ≥ 1 its joint angles (where limited) and its joint rates.
    pub(super) fn list_rows(&self) -> Vec<(Row, f64)> {
        let mut rows = Vec::new();
        if let Some(b) = self.zeta_bound {
            for k in 0..self.intervals {
                for c in 0..self.a {
                    for q in 1..4 {
                        rows.push((Row::Zeta { k, c, q }, b));
                    }
                }
            }
        }
        for p in 1..self.points() {
            for i in 0..self.n {
                if self.limits[i].is_some() {
                    rows.push((Row::Angle { p, i }, 0.0));
                }
            }
            if let Some(l) = self.rate_limit {
                for i in 0..self.n {
                    rows.push((Row::Rate { p, i }, l));
                }
            }
        }
        rows
    }

    /// Bernstein weights of interval k's coefficients 0..4 on (z_k, u_k, z_{k+1}, u_{k+1}).
    pub(super) fn bernstein(&self, k: usize) -> [[f64; 4]; 4] {
        let h = self.h(k);
        [
            [1.0, 0.0, 0.0, 0.0],
            [1.0, h / 3.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, -h / 3.0],
            [0.0, 0.0, 1.0, 0.0],
        ]
    }

    /// The (lower, upper) limits of joint i (±∞ where unlimited).
    pub(super) fn limits_of(&self, i: usize) -> (f64, f64) {
        self.limits[i].unwrap_or((f64::NEG_INFINITY, f64::INFINITY))
    }
}
