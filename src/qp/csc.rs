//! Compressed-column patterns of matrices listed as (row, col) positions: the structure is built
//! once, and values listed in the same order are mapped onto the nonzeros at every refill.

/// A fixed sparsity pattern given as a list of (row, col) positions, in a fixed order, possibly
/// with repeats. `values` maps values listed in the same order onto the compressed-column
/// nonzeros (repeats add up), so a matrix can be refilled without rebuilding its structure.
#[derive(Debug, Clone)]
pub struct Pattern {
    pub rows: usize,
    pub cols: usize,
    pub(super) colptr: Vec<usize>,
    pub(super) rowval: Vec<usize>,
    /// position of each listed entry among the nonzeros
    pub(super) map: Vec<usize>,
}

impl Pattern {
    pub fn new(rows: usize, cols: usize, r: &[usize], c: &[usize]) -> Pattern {
        // entries by column, then by row within each column, repeats in listed order: two
        // stable counting sorts (by row, then by column), linear in the entries
        let by_row = counting_sort(rows, (0..r.len()).map(|i| (r[i], i)));
        let order = counting_sort(cols, by_row.iter().map(|&i| (c[i], i)));
        let mut colptr = vec![0usize; cols + 1];
        let mut rowval = Vec::with_capacity(r.len());
        let mut map = vec![0usize; r.len()];
        let mut last: Option<(usize, usize)> = None;
        for &i in &order {
            let key = (c[i], r[i]);
            if last != Some(key) {
                rowval.push(r[i]);
                colptr[c[i] + 1] += 1;
                last = Some(key);
            }
            map[i] = rowval.len() - 1;
        }
        for j in 0..cols {
            colptr[j + 1] += colptr[j];
        }
        Pattern { rows, cols, colptr, rowval, map }
    }

    /// Number of listed entries.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// Number of distinct nonzeros.
    pub fn nnz(&self) -> usize {
        self.rowval.len()
    }

    /// The compressed nonzeros for values listed in pattern order.
    pub fn values(&self, vals: &[f64]) -> Vec<f64> {
        let mut nz = Vec::new();
        self.values_into(&[vals], &mut nz);
        nz
    }

    /// [`Pattern::values`] into `nz` (its storage reused), the listed values given in
    /// consecutive parts.
    pub(super) fn values_into(&self, parts: &[&[f64]], nz: &mut Vec<f64>) {
        nz.clear();
        nz.resize(self.rowval.len(), 0.0);
        let mut map = &self.map[..];
        for part in parts {
            let (head, rest) = map.split_at(part.len().min(map.len()));
            for (&m, &v) in head.iter().zip(*part) {
                nz[m] += v;
            }
            map = rest;
        }
    }

    /// y = K x for the symmetric matrix whose upper triangle has the compressed values `nz`,
    /// into `y` (its storage reused).
    pub(super) fn sym_mul_into(&self, nz: &[f64], x: &[f64], y: &mut Vec<f64>) {
        y.clear();
        y.resize(self.rows, 0.0);
        for j in 0..self.cols {
            let column = self.colptr[j]..self.colptr[j + 1];
            let (rows, vals) = (&self.rowval[column.clone()], &nz[column]);
            // rows increase within a column: its diagonal, when there, is its last entry
            let strict = rows.len() - usize::from(rows.last() == Some(&j));
            let (xj, mut yj) = (x[j], 0.0);
            for (&i, &v) in rows[..strict].iter().zip(&vals[..strict]) {
                y[i] += v * xj;
                yj += v * x[i];
            }
            if let Some(&v) = vals.get(strict) {
                y[j] += v * xj;
            }
            y[j] += yj;
        }
    }
}

/// The items of `keyed` ((key, item) pairs, keys below `keys`) ordered by key, stably.
fn counting_sort(keys: usize, keyed: impl Iterator<Item = (usize, usize)> + Clone) -> Vec<usize> {
    let mut start = vec![0usize; keys + 1];
    for (k, _) in keyed.clone() {
        start[k + 1] += 1;
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut out = vec![0usize; start[keys]];
    for (k, item) in keyed {
        out[start[k]] = item;
        start[k] += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Repeated positions share a nonzero and add up; columns are compressed in row order.
    #[test]
    fn repeated_entries_add_up_in_column_order() {
        // (1,0), (0,0), (1,0) again, (0,1)
        let pat = Pattern::new(2, 2, &[1, 0, 1, 0], &[0, 0, 0, 1]);
        assert_eq!((pat.len(), pat.nnz()), (4, 3));
        assert_eq!(pat.colptr, vec![0, 2, 3]);
        assert_eq!(pat.rowval, vec![0, 1, 0]);
        assert_eq!(pat.values(&[1.0, 2.0, 4.0, 8.0]), vec![2.0, 5.0, 8.0]);
    }
}
