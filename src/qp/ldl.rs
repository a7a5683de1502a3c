//! LDLᵀ factorization of a quasi-definite matrix with a fixed sparsity pattern, for the direct
//! KKT path of [`super::kkt`].
//!
//! It is QDLDL's up-looking algorithm (row k of L solves L₀:ₖ y = K₀:ₖ,ₖ), with QDLDL's fill-
//! reducing ordering ([`super::clarabel::amd_ordering`]) and QDLDL's arithmetic in QDLDL's order,
//! so its factors and solutions are QDLDL's to the last bit. What changes is when the work that
//! depends only on the pattern is done: QDLDL walks the elimination tree for every row at every
//! factorization to find the row's nonzeros and the order in which it eliminates them; here that
//! walk is done once, at construction, and recorded as a schedule. A factorization is then the
//! schedule's floating-point operations alone.

use super::csc::Pattern;

/// A pivot below this (times its expected sign) is refused (QDLDL's `regularize_eps`).
const PIVOT_EPS: f64 = 1e-12;

/// Marks a row of the elimination tree that has no parent.
const NONE: usize = usize::MAX;

/// The symbolic factorization (ordering, pattern of L, elimination schedule) and the numeric
/// factor of one (n + m)² quasi-definite matrix given by its compressed upper triangle.
pub(super) struct Ldl {
    /// perm[k]: the original index of permuted row k
    perm: Vec<usize>,
    /// expected sign of each permuted pivot (+1 for the first n original rows, −1 after)
    signs: Vec<f64>,
    /// per permuted column k: the compressed value of its diagonal (None when structurally 0)
    diagonal: Vec<Option<usize>>,
    /// per permuted column k, `a_start[k]..a_start[k + 1]` of `a_rows`/`a_src`: its entries
    /// above the diagonal (permuted row, index of the compressed value)
    a_start: Vec<usize>,
    a_rows: Vec<usize>,
    a_src: Vec<usize>,
    /// per row k, `step_start[k]..step_start[k + 1]` of `step_col`/`step_slot`: the columns j
    /// of its nonzeros L[k, j] in elimination order, and the slot of L[k, j] in `lx`
    step_start: Vec<usize>,
    step_col: Vec<usize>,
    step_slot: Vec<usize>,
    /// L (unit lower triangle, strictly below the diagonal) by columns, rows in increasing order
    lp: Vec<usize>,
    li: Vec<usize>,
    lx: Vec<f64>,
    d_inv: Vec<f64>,
    /// dense work vectors of the factorization and the solves
    y: Vec<f64>,
    work: Vec<f64>,
}

impl Ldl {
    /// The symbolic factorization for the pattern (upper triangle, every column with its
    /// diagonal or some entry) in the ordering `perm`; n positive pivots are expected for the
    /// first n original rows and negative ones for the m after them.
    pub(super) fn new(pattern: &Pattern, perm: Vec<usize>, n: usize) -> Option<Ldl> {
        let size = pattern.cols;
        if pattern.rows != size || perm.len() != size {
            return None;
        }
        let mut iperm = vec![NONE; size];
        for (k, &p) in perm.iter().enumerate() {
            if p >= size || iperm[p] != NONE {
                return None;
            }
            iperm[p] = k;
        }
        // the permuted upper triangle, column by column; within a column the entries come in
        // the order QDLDL's symmetric permutation gives them (original columns in turn)
        let mut count = vec![0usize; size + 1];
        for col in 0..size {
            for &row in &pattern.rowval[pattern.colptr[col]..pattern.colptr[col + 1]] {
                if row <= col {
                    count[iperm[row].max(iperm[col]) + 1] += 1;
                }
            }
        }
        for k in 0..size {
            count[k + 1] += count[k];
        }
        let mut next = count.clone();
        let mut p_rows = vec![0usize; count[size]];
        let mut p_src = vec![0usize; count[size]];
        for col in 0..size {
            for e in pattern.colptr[col]..pattern.colptr[col + 1] {
                let row = pattern.rowval[e];
                if row <= col {
                    let (r, c) = (iperm[row], iperm[col]);
                    let k = r.max(c);
                    p_rows[next[k]] = r.min(c);
                    p_src[next[k]] = e;
                    next[k] += 1;
                }
            }
        }
        if (0..size).any(|k| count[k] == count[k + 1]) {
            return None;
        }
        // the elimination tree and the column counts of L
        let mut parent = vec![NONE; size];
        let mut lnz = vec![0usize; size];
        let mut mark = vec![NONE; size];
        for k in 0..size {
            mark[k] = k;
            for &start in &p_rows[count[k]..count[k + 1]] {
                let mut i = start;
                while mark[i] != k {
                    if parent[i] == NONE {
                        parent[i] = k;
                    }
                    lnz[i] += 1;
                    mark[i] = k;
                    i = parent[i];
                }
            }
        }
        let mut lp = vec![0usize; size + 1];
        for k in 0..size {
            lp[k + 1] = lp[k] + lnz[k];
        }
        // the schedule: QDLDL's reach of each row through the tree, in its order
        let mut diagonal = vec![None; size];
        let (mut a_start, mut a_rows, mut a_src) = (vec![0usize], Vec::new(), Vec::new());
        let (mut step_start, mut step_col, mut step_slot) = (vec![0usize], Vec::new(), Vec::new());
        let mut li = vec![0usize; lp[size]];
        let mut next_slot = lp[..size].to_vec();
        let mut used = vec![false; size];
        let (mut reach, mut path) = (Vec::with_capacity(size), Vec::with_capacity(size));
        for k in 0..size {
            reach.clear();
            for e in count[k]..count[k + 1] {
                let b = p_rows[e];
                if b == k {
                    diagonal[k] = Some(p_src[e]);
                    continue;
                }
                a_rows.push(b);
                a_src.push(p_src[e]);
                if used[b] {
                    continue;
                }
                used[b] = true;
                path.clear();
                path.push(b);
                let mut i = parent[b];
                while i != NONE && i < k && !used[i] {
                    used[i] = true;
                    path.push(i);
                    i = parent[i];
                }
                reach.extend(path.iter().rev());
            }
            for &j in reach.iter().rev() {
                let slot = next_slot[j];
                li[slot] = k;
                next_slot[j] += 1;
                used[j] = false;
                step_col.push(j);
                step_slot.push(slot);
            }
            a_start.push(a_rows.len());
            step_start.push(step_col.len());
        }
        let signs = perm.iter().map(|&p| if p < n { 1.0 } else { -1.0 }).collect();
        Some(Ldl {
            perm,
            signs,
            diagonal,
            a_start,
            a_rows,
            a_src,
            step_start,
            step_col,
            step_slot,
            lx: vec![0.0; lp[size]],
            lp,
            li,
            d_inv: vec![0.0; size],
            y: vec![0.0; size],
            work: vec![0.0; size],
        })
    }

    /// The numeric factorization for the compressed values `nz` of the pattern. False when a
    /// pivot has the wrong sign or vanishes (|d| < 1e-12 with the expected sign): QDLDL would
    /// regularize it, which no QP solution survives.
    pub(super) fn factor(&mut self, nz: &[f64]) -> bool {
        let Ldl { lp, li, lx, d_inv, y, .. } = self;
        for k in 0..d_inv.len() {
            let mut d = self.diagonal[k].map_or(0.0, |s| nz[s]);
            let entries = self.a_start[k]..self.a_start[k + 1];
            for (&b, &s) in self.a_rows[entries.clone()].iter().zip(&self.a_src[entries]) {
                y[b] = nz[s];
            }
            let steps = self.step_start[k]..self.step_start[k + 1];
            for (&j, &slot) in self.step_col[steps.clone()].iter().zip(&self.step_slot[steps]) {
                let yj = y[j];
                let above = lp[j]..slot;
                for (&l, &i) in lx[above.clone()].iter().zip(&li[above]) {
                    y[i] -= l * yj;
                }
                let l = yj * d_inv[j];
                lx[slot] = l;
                d -= yj * l;
                y[j] = 0.0;
            }
            // NaN passes, as in QDLDL (the solve's residual then refuses the solution)
            if d * self.signs[k] < PIVOT_EPS {
                return false;
            }
            d_inv[k] = 1.0 / d;
        }
        true
    }

    /// x ← K⁻¹x with the present factor (QDLDL's solve: L, then D and Lᵀ in one pass).
    pub(super) fn solve(&mut self, x: &mut [f64]) {
        let Ldl { perm, lp, li, lx, d_inv, work, .. } = self;
        for (w, &p) in work.iter_mut().zip(perm.iter()) {
            *w = x[p];
        }
        for i in 0..work.len() {
            let wi = work[i];
            let col = lp[i]..lp[i + 1];
            for (&l, &r) in lx[col.clone()].iter().zip(&li[col]) {
                work[r] -= l * wi;
            }
        }
        for i in (0..work.len()).rev() {
            let col = lp[i]..lp[i + 1];
            let s = lx[col.clone()].iter().zip(&li[col]).fold(0.0, |s, (&l, &r)| s + l * work[r]);
            work[i] *= d_inv[i];
            work[i] -= s;
        }
        for (w, &p) in work.iter().zip(perm.iter()) {
            x[p] = *w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qp::clarabel::{amd_ordering, qdldl_solve};

    /// A quasi-definite KKT matrix [P + δI, Aᵀ; A, −δI] with the coupling of a chain of
    /// collocation intervals (P banded, each constraint row on a window of variables), as the
    /// compressed upper triangle of its pattern and its values.
    fn chain_kkt(n: usize, m: usize, wrong_sign: bool) -> (Pattern, Vec<f64>) {
        let (mut r, mut c, mut v) = (Vec::new(), Vec::new(), Vec::new());
        let mut push = |i: usize, j: usize, x: f64| {
            r.push(i.min(j));
            c.push(i.max(j));
            v.push(x);
        };
        for i in 0..n {
            // the last variable is in no constraint row: its pivot keeps P's sign
            let d = if wrong_sign && i == n - 1 { -40.0 } else { 4.0 + (i % 3) as f64 };
            push(i, i, d);
            for j in i + 1..(i + 4).min(n) {
                push(i, j, 0.3 * ((i * 7 + j * 3) % 5) as f64 - 0.6);
            }
        }
        for row in 0..m {
            for j in 0..5 {
                let col = (row * (n - 5)) / m.max(1) + j;
                push(col, n + row, 1.0 + 0.25 * ((row + 2 * j) % 4) as f64);
            }
            push(n + row, n + row, -1e-9);
        }
        let pattern = Pattern::new(n + m, n + m, &r, &c);
        let nz = pattern.values(&v);
        (pattern, nz)
    }

    /// The schedule's factorization and solve are QDLDL's, bit for bit (the same ordering, the
    /// same operations in the same order), refactored with new values too; a pivot of the wrong
    /// sign is refused as QDLDL regularizes it.
    #[test]
    fn factor_and_solve_are_qdldls_to_the_bit() {
        let (n, m) = (40, 24);
        let (pattern, nz) = chain_kkt(n, m, false);
        let perm = amd_ordering(&pattern).expect("ordering");
        let mut ldl = Ldl::new(&pattern, perm, n).expect("symbolic");
        for scale in [1.0, 2.5] {
            let nz: Vec<f64> = nz.iter().map(|v| v * scale).collect();
            assert!(ldl.factor(&nz));
            let b: Vec<f64> = (0..n + m).map(|i| (0.37 * i as f64).sin()).collect();
            let mut x = b.clone();
            ldl.solve(&mut x);
            let reference = qdldl_solve(&pattern, &nz, n, &b).expect("QDLDL");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x), bits(&reference), "scale {scale}");
            // and it is a solution: K x = b to round-off
            let mut kx = Vec::new();
            pattern.sym_mul_into(&nz, &x, &mut kx);
            let err = kx.iter().zip(&b).fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
            assert!(err < 1e-6, "residual {err:e}");
        }
        let (bad, bad_nz) = chain_kkt(n, m, true);
        let mut ldl = Ldl::new(&bad, amd_ordering(&bad).expect("ordering"), n).expect("symbolic");
        assert!(!ldl.factor(&bad_nz));
        assert!(qdldl_solve(&bad, &bad_nz, n, &[0.0; 64]).is_none());
    }
}
