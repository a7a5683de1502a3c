//! The transcription's sparsity: which variables each residual block, defect and bounded row
//! touches, and the fixed order in which every derivative is listed ([`QpStructure`]).

use super::Transcription;
use super::layout::Row;
use crate::qp::QpStructure;

/// A structure with nothing in it (the transcription's before it is built).
pub(super) fn empty() -> QpStructure {
    QpStructure {
        n: 0,
        p_rows: vec![],
        p_cols: vec![],
        m_eq: 0,
        eq_rows: vec![],
        eq_cols: vec![],
        m_in: 0,
        in_rows: vec![],
        in_cols: vec![],
    }
}

/// Lists the upper triangle (row ≤ col) of a dense block on `vars`, pairs of present
/// variables only, in the order the block's values are listed.
fn push_block(vars: &[Option<usize>], s: &mut QpStructure) {
    for (x, vx) in vars.iter().enumerate() {
        for vy in &vars[x..] {
            if let (Some(i), Some(j)) = (vx, vy) {
                s.p_rows.push(*i.min(j));
                s.p_cols.push(*i.max(j));
            }
        }
    }
}

impl Transcription<'_, '_> {
    /// Variables a KE block at point p touches: θ_p (n) then the 4A control variables (None
    /// where fixed), as listed once by `new`.
    pub(super) fn ke_block_vars(&self, p: usize) -> &[Option<usize>] {
        &self.ke_vars[p]
    }

    /// [`Transcription::ke_block_vars`] listed from the variable layout.
    pub(super) fn list_ke_block_vars(&self, p: usize) -> Vec<Option<usize>> {
        let (k, _) = self.locate(p);
        let mut v: Vec<Option<usize>> = match self.theta_var(p) {
            Some(t) => (0..self.n).map(|i| Some(t + i)).collect(),
            None => vec![None; self.n],
        };
        for c in 0..self.a {
            v.extend(self.ctrl_vars(k, c));
        }
        v
    }

    /// Variables of a bounded quantity (fixed order).
    pub(super) fn row_vars(&self, row: Row) -> Vec<usize> {
        match row {
            Row::Zeta { k, c, .. } => self.ctrl_vars(k, c).into_iter().flatten().collect(),
            Row::Angle { p, i } => self.theta_var(p).map(|v| vec![v + i]).unwrap_or_default(),
            Row::Rate { p, .. } => {
                let (k, _) = self.locate(p);
                let mut v: Vec<usize> = self
                    .theta_var(p)
                    .map(|t| (0..self.n).map(|m| t + m).collect())
                    .unwrap_or_default();
                for c in 0..self.a {
                    v.extend(self.ctrl_vars(k, c).into_iter().flatten());
                }
                v
            }
        }
    }

    /// The fixed order of every listed value (see [`super::Linearization`]): P's upper
    /// triangle (KE blocks, then smoothing blocks), the defects' Jacobian, the inequalities'.
    pub(super) fn build_structure(&self) -> QpStructure {
        let (n, a, d) = (self.n, self.a, self.d);
        let mut s = QpStructure {
            n: self.n_vars(),
            m_eq: self.intervals * d * n,
            m_in: 2 * self.rows.len(),
            ..empty()
        };
        // KE blocks at the collocation points
        for p in 0..self.intervals * d {
            push_block(self.ke_block_vars(p), &mut s);
        }
        // smoothing blocks: per interval, component (3 residuals share the 4 variables)
        for k in 0..self.intervals {
            for c in 0..a {
                push_block(&self.ctrl_vars(k, c), &mut s);
            }
        }
        self.list_defects(&mut s);
        // inequalities: each bounded quantity q gives rows +q ≤ ub (2r) and −q ≤ −lb (2r + 1)
        for (r, (row, _)) in self.rows.iter().enumerate() {
            let vars = self.row_vars(*row);
            for side in 0..2 {
                for v in &vars {
                    s.in_rows.push(2 * r + side);
                    s.in_cols.push(*v);
                }
            }
        }
        s
    }

    /// The defects' Jacobian entries, per collocation point: the differentiation matrix on the
    /// interval's θ, −(h/2)∂F/∂θ_p, then −(h/2)G times the spline weights of the controls.
    fn list_defects(&self, s: &mut QpStructure) {
        let (n, a, d) = (self.n, self.a, self.d);
        for k in 0..self.intervals {
            for j in 0..d {
                let p = k * d + j;
                let row = p * n;
                for l in 0..=d {
                    if let Some(v) = self.theta_var(k * d + l) {
                        for i in 0..n {
                            s.eq_rows.push(row + i);
                            s.eq_cols.push(v + i);
                        }
                    }
                }
                if let Some(v) = self.theta_var(p) {
                    for i in 0..n {
                        for m in 0..n {
                            s.eq_rows.push(row + i);
                            s.eq_cols.push(v + m);
                        }
                    }
                }
                for c in 0..a {
                    for v in self.ctrl_vars(k, c).into_iter().flatten() {
                        for i in 0..n {
                            s.eq_rows.push(row + i);
                            s.eq_cols.push(v);
                        }
                    }
                }
            }
        }
    }
}
