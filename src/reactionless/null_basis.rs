//! A reference basis B(t) of the null space of C along a path (docs/planners.md "The optimal
//! planner's control"): the orthonormal bases N of the path's configurations at a grid of times,
//! each turned onto the last one's orientation (the orthogonal Procrustes rotation), and joined
//! by cubic Hermite interpolation with central-difference slopes. B(t) is smooth in t, so the
//! control θ̇ = θ_p + N NᵀB(t) u is smooth in (θ, t) and carries exact derivatives in dual time.

use super::{Partition, PartitionFailure, Problem};
use crate::model::Scalar;

/// B at the grid times (n × d row-major each) and its slopes there.
#[derive(Debug, Clone, PartialEq)]
pub struct NullReference {
    times: Vec<f64>,
    nodes: Vec<Vec<f64>>,
    slopes: Vec<Vec<f64>>,
}

impl NullReference {
    /// The reference through the configurations `thetas` at `times` (increasing, at least two).
    pub fn through(
        problem: &Problem,
        times: &[f64],
        thetas: &[Vec<f64>],
    ) -> Result<NullReference, PartitionFailure> {
        let mut nodes: Vec<Vec<f64>> = Vec::with_capacity(times.len());
        let mut part = Partition::<f64>::empty();
        for (theta, &t) in thetas.iter().zip(times) {
            problem.partition_into_for(&mut part, theta, t, super::Extent::Rates, None)?;
            let d = part.nullity();
            let mut null = part.null_values();
            if let Some(prev) = nodes.last() {
                null = procrustes(prev, &null, d);
            }
            nodes.push(null);
        }
        let k = nodes.len();
        let slopes = (0..k)
            .map(|i| {
                let (lo, hi) = (i.saturating_sub(1), (i + 1).min(k - 1));
                let dt = times[hi] - times[lo];
                nodes[hi]
                    .iter()
                    .zip(&nodes[lo])
                    .map(|(a, b)| if dt > 0.0 { (a - b) / dt } else { 0.0 })
                    .collect()
            })
            .collect();
        Ok(NullReference { times: times.to_vec(), nodes, slopes })
    }

    /// B(t), n × d row-major, in the scalar of t.
    pub fn at<D: Scalar>(&self, t: D) -> Vec<D> {
        let t0 = t.val();
        let k = self.times.partition_point(|&x| x <= t0).clamp(1, self.times.len() - 1) - 1;
        let h = self.times[k + 1] - self.times[k];
        let s = (t - D::c(self.times[k])) / h;
        let (s2, s3) = (s * s, s * s * s);
        let h00 = s3 * 2.0 - s2 * 3.0 + 1.0;
        let h10 = (s3 - s2 * 2.0 + s) * h;
        let h01 = s2 * 3.0 - s3 * 2.0;
        let h11 = (s3 - s2) * h;
        let (a, b) = (&self.nodes[k], &self.nodes[k + 1]);
        let (da, db) = (&self.slopes[k], &self.slopes[k + 1]);
        (0..a.len()).map(|i| h00 * a[i] + h10 * da[i] + h01 * b[i] + h11 * db[i]).collect()
    }
}

/// `now` (n × d) turned by the orthogonal d × d matrix that brings it closest to `prev`: the
/// polar factor U Vᵀ of nowᵀ prev = U Σ Vᵀ.
fn procrustes(prev: &[f64], now: &[f64], d: usize) -> Vec<f64> {
    if d == 0 {
        return now.to_vec();
    }
    let n = now.len() / d;
    let p = nalgebra::DMatrix::from_row_slice(n, d, prev);
    let q = nalgebra::DMatrix::from_row_slice(n, d, now);
    let svd = (q.transpose() * &p).svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => {
            let turned = q * (u * v_t);
            (0..n).flat_map(|i| (0..d).map(move |c| (i, c))).map(|(i, c)| turned[(i, c)]).collect()
        }
        _ => now.to_vec(),
    }
}
