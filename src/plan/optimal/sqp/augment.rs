//! The augmented-Lagrangian term of the QP subproblem and its sparsity: the pattern of
//! A_eqᵀA_eq, formed once per structure, and its values for a given A_eq and ρ.

use crate::qp::QpStructure;

/// The augmented-Lagrangian term ½ρ‖A_eq p + c‖² of the QP objective: its Hessian ρA_eqᵀA_eq,
/// listed as extra upper-triangle entries of P, one per distinct pair of columns that share a row
/// (rows repeat the same pairs: each of a collocation point's n defect rows holds the same θ and
/// control columns, so listing every row's pairs would list most entries n times over).
///
/// Both the pattern and the values are formed column by column (the sparse product AᵀA with a
/// dense marker per column), so nothing is stored per (row, pair) term.
pub(super) struct Augment {
    /// per equality row: its distinct columns, stored row after row (merged A_eq in CSR)
    cols: Vec<usize>,
    /// start of each row's columns in `cols` (length m_eq + 1)
    start: Vec<usize>,
    /// per listed A_eq entry: its slot in `cols` (repeated entries of a row share a slot)
    slot: Vec<usize>,
    /// per column: the slots of `cols` that hold it, in row order (merged A_eq in CSC)
    col_start: Vec<usize>,
    col_slots: Vec<usize>,
    /// the row of each slot
    slot_row: Vec<usize>,
    /// each row's slots sorted by column (same layout as `cols`), their columns, and each
    /// slot's position in its sorted row: the columns lo ≤ hi of a row are a prefix
    sorted: Vec<usize>,
    sorted_cols: Vec<usize>,
    rank: Vec<usize>,
    /// the distinct pairs (row ≤ col of P), column after column; `pair_start[c]` is the first
    /// pair of column c
    pair_rows: Vec<usize>,
    pair_cols: Vec<usize>,
    pair_start: Vec<usize>,
    /// number of listed pairs (the length of `values`)
    pub(super) pairs: usize,
}

impl Augment {
    pub(super) fn new(s: &QpStructure) -> Augment {
        let (m, n) = (s.m_eq, s.n);
        // the listed entries row by row (counting sort, stable)
        let mut count = vec![0usize; m + 1];
        for &r in &s.eq_rows {
            count[r + 1] += 1;
        }
        for r in 0..m {
            count[r + 1] += count[r];
        }
        let mut by_row = vec![0usize; s.eq_rows.len()];
        let mut next = count.clone();
        for (e, &r) in s.eq_rows.iter().enumerate() {
            by_row[next[r]] = e;
            next[r] += 1;
        }
        // each row's distinct columns in order of first appearance; `mark[c]` = 1 + the slot of
        // column c in the row being read (valid while `owner[c]` is that row)
        let mut owner = vec![usize::MAX; n];
        let mut mark = vec![0usize; n];
        let mut start = Vec::with_capacity(m + 1);
        let mut cols = Vec::with_capacity(s.eq_rows.len());
        let mut slot_row = Vec::with_capacity(s.eq_rows.len());
        let mut slot = vec![0usize; s.eq_rows.len()];
        for r in 0..m {
            start.push(cols.len());
            for &e in &by_row[count[r]..count[r + 1]] {
                let c = s.eq_cols[e];
                if owner[c] != r {
                    owner[c] = r;
                    mark[c] = cols.len();
                    cols.push(c);
                    slot_row.push(r);
                }
                slot[e] = mark[c];
            }
        }
        start.push(cols.len());
        let mut sorted: Vec<usize> = (0..cols.len()).collect();
        let mut rank = vec![0usize; cols.len()];
        for r in 0..m {
            let row = &mut sorted[start[r]..start[r + 1]];
            row.sort_unstable_by_key(|&k| cols[k]);
            for (q, &k) in row.iter().enumerate() {
                rank[k] = q;
            }
        }
        let sorted_cols: Vec<usize> = sorted.iter().map(|&k| cols[k]).collect();
        // the slots column by column, in row order
        let mut col_start = vec![0usize; n + 1];
        for &c in &cols {
            col_start[c + 1] += 1;
        }
        for c in 0..n {
            col_start[c + 1] += col_start[c];
        }
        let mut col_slots = vec![0usize; cols.len()];
        let mut next = col_start.clone();
        for (k, &c) in cols.iter().enumerate() {
            col_slots[next[c]] = k;
            next[c] += 1;
        }
        // the pairs (lo ≤ hi) of each column hi: every column lo that shares a row with it
        let mut seen = vec![usize::MAX; n];
        let (mut pair_rows, mut pair_cols) = (Vec::new(), Vec::new());
        let mut pair_start = Vec::with_capacity(n + 1);
        for hi in 0..n {
            pair_start.push(pair_rows.len());
            for &k in &col_slots[col_start[hi]..col_start[hi + 1]] {
                let r = slot_row[k];
                for &lo in &sorted_cols[start[r]..start[r] + rank[k] + 1] {
                    if seen[lo] != hi {
                        seen[lo] = hi;
                        pair_rows.push(lo);
                        pair_cols.push(hi);
                    }
                }
            }
        }
        pair_start.push(pair_rows.len());
        let pairs = pair_rows.len();
        Augment {
            cols,
            start,
            slot,
            col_start,
            col_slots,
            slot_row,
            sorted,
            sorted_cols,
            rank,
            pair_rows,
            pair_cols,
            pair_start,
            pairs,
        }
    }

    /// Appends the pattern of A_eqᵀA_eq to P's.
    pub(super) fn extend(&self, s: &mut QpStructure) {
        s.p_rows.extend_from_slice(&self.pair_rows);
        s.p_cols.extend_from_slice(&self.pair_cols);
    }

    /// Appends ρ A_eqᵀA_eq values, in the order of `extend`, to `out`. Each pair's sum runs over
    /// its rows in increasing order, each term ρ·a·b with a the entry that comes first in its row.
    pub(super) fn append_values(&self, a_eq: &[f64], rho: f64, out: &mut Vec<f64>) {
        let mut merged = vec![0.0; self.cols.len()];
        for (&k, &v) in self.slot.iter().zip(a_eq) {
            merged[k] += v;
        }
        let base = out.len();
        out.resize(base + self.pairs, 0.0);
        let sums = &mut out[base..];
        // place[lo]: the index in `sums` of pair (lo, hi) for the column hi being formed
        let n = self.col_start.len() - 1;
        let mut place = vec![0usize; n];
        for hi in 0..n {
            let pairs = self.pair_start[hi]..self.pair_start[hi + 1];
            for k in pairs.clone() {
                place[self.pair_rows[k]] = k;
            }
            for &kh in &self.col_slots[self.col_start[hi]..self.col_start[hi + 1]] {
                let lows = self.start[self.slot_row[kh]]
                    ..self.start[self.slot_row[kh]] + self.rank[kh] + 1;
                let vh = merged[kh];
                for (&kl, &lo) in self.sorted[lows.clone()].iter().zip(&self.sorted_cols[lows]) {
                    let vl = merged[kl];
                    let (a, b) = if kl <= kh { (vl, vh) } else { (vh, vl) };
                    sums[place[lo]] += rho * a * b;
                }
            }
        }
    }
}
