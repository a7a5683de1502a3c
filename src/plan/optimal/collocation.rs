//! Legendre–Gauss–Radau (LGR) collocation on the reference interval τ ∈ [−1, 1].
//!
//! With `degree` = d, the d collocation points are the LGR points τ_0 = −1 < τ_1 < … < τ_{d−1} < 1
//! (the roots of P_{d−1}(τ) + P_d(τ)); the state is the degree-d polynomial through the d + 1
//! support points τ_0, …, τ_{d−1}, τ_d = +1. The last support point is the first of the next
//! interval, which is how states stay continuous between intervals (hp collocation).
//!
//! * `diff[j][l]` = ℓ_l'(τ_j), the (d × (d + 1)) differentiation matrix: the derivative of the
//!   state polynomial at collocation point j is Σ_l `diff[j][l]`·x_l.
//! * `weights[j]`: the LGR quadrature weights, exact for polynomials of degree ≤ 2d − 2.

/// Nodes, quadrature weights and differentiation matrix of one LGR scheme.
#[derive(Debug, Clone)]
pub struct Lgr {
    /// collocation points (d), starting with −1
    pub points: Vec<f64>,
    /// support points (d + 1): the collocation points and +1
    pub support: Vec<f64>,
    /// quadrature weights on the collocation points (sum 2)
    pub weights: Vec<f64>,
    /// d × (d + 1), row-major per collocation point
    pub diff: Vec<Vec<f64>>,
}

/// P_k(x) and P_k'(x) by the three-term recurrence.
fn legendre(k: usize, x: f64) -> (f64, f64) {
    if k == 0 {
        return (1.0, 0.0);
    }
    let (mut p0, mut p1) = (1.0, x);
    for m in 1..k {
        let m = m as f64;
        let p2 = ((2.0 * m + 1.0) * x * p1 - m * p0) / (m + 1.0);
        p0 = p1;
        p1 = p2;
    }
    // derivative: (1 − x²) P_k' = k (P_{k−1} − x P_k); at |x| = 1 use the closed form
    let kf = k as f64;
    let dp = if (1.0 - x * x).abs() < 1e-14 {
        x.powi(k as i32 + 1) * kf * (kf + 1.0) / 2.0
    } else {
        kf * (p0 - x * p1) / (1.0 - x * x)
    };
    (p1, dp)
}

impl Lgr {
    /// The LGR scheme with `degree` ≥ 1 collocation points per interval.
    pub fn new(degree: usize) -> Lgr {
        let d = degree.max(1);
        let mut points = vec![-1.0];
        // interior roots of q(τ) = P_{d−1}(τ) + P_d(τ), by Newton from Chebyshev–Gauss–Radau guesses
        for j in 1..d {
            let mut x = -(2.0 * std::f64::consts::PI * j as f64 / (2.0 * d as f64 - 1.0)).cos();
            for _ in 0..100 {
                let (a, da) = legendre(d - 1, x);
                let (b, db) = legendre(d, x);
                let step = (a + b) / (da + db);
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            points.push(x);
        }
        points.sort_by(|a, b| a.total_cmp(b));
        let df = d as f64;
        let weights = points
            .iter()
            .map(|&x| {
                if x == -1.0 {
                    2.0 / (df * df)
                } else {
                    let (p, _) = legendre(d - 1, x);
                    (1.0 - x) / (df * df * p * p)
                }
            })
            .collect();
        let mut support = points.clone();
        support.push(1.0);
        let diff = points.iter().map(|&x| lagrange_derivatives(&support, x)).collect();
        Lgr { points, support, weights, diff }
    }

    /// Number of collocation points per interval.
    pub fn degree(&self) -> usize {
        self.points.len()
    }
}

/// ℓ_l'(x) for the Lagrange basis on `nodes`, at a point x that is one of the nodes or not.
fn lagrange_derivatives(nodes: &[f64], x: f64) -> Vec<f64> {
    let m = nodes.len();
    (0..m)
        .map(|l| {
            let denom: f64 = (0..m).filter(|&i| i != l).map(|i| nodes[l] - nodes[i]).product();
            // d/dx Π_{i≠l} (x − x_i) = Σ_{k≠l} Π_{i≠l,k} (x − x_i)
            let mut s = 0.0;
            for k in (0..m).filter(|&k| k != l) {
                s += (0..m).filter(|&i| i != l && i != k).map(|i| x - nodes[i]).product::<f64>();
            }
            s / denom
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differentiation_is_exact_for_polynomials_of_degree_d() {
        for d in 1..=8 {
            let s = Lgr::new(d);
            for k in 0..=d {
                for (j, &x) in s.points.iter().enumerate() {
                    let approx: f64 =
                        s.diff[j].iter().zip(&s.support).map(|(w, &y)| w * y.powi(k as i32)).sum();
                    let exact = if k == 0 { 0.0 } else { k as f64 * x.powi(k as i32 - 1) };
                    assert!(
                        (approx - exact).abs() < 1e-10,
                        "d={d} k={k} j={j}: {approx} vs {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn quadrature_is_exact_to_degree_2d_minus_2() {
        for d in 1..=8 {
            let s = Lgr::new(d);
            for k in 0..=(2 * d - 2) {
                let approx: f64 =
                    s.weights.iter().zip(&s.points).map(|(w, &x)| w * x.powi(k as i32)).sum();
                let exact = if k % 2 == 0 { 2.0 / (k as f64 + 1.0) } else { 0.0 };
                assert!((approx - exact).abs() < 1e-12, "d={d} k={k}: {approx} vs {exact}");
            }
        }
    }

    #[test]
    fn points_are_the_known_radau_points() {
        let s = Lgr::new(3);
        let expect = [-1.0, (1.0 - 6f64.sqrt()) / 5.0, (1.0 + 6f64.sqrt()) / 5.0];
        for (a, b) in s.points.iter().zip(expect) {
            assert!((a - b).abs() < 1e-14);
        }
    }
}
