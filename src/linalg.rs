//! Small dense linear algebra, generic over the model's scalar (f64 or a dual number), so that
//! solves through J_g and the KKT systems carry exact derivatives. Pivoting looks at real parts.

use crate::model::scalar::Scalar;

/// LU factorization with partial pivoting of an n×n row-major matrix.
#[derive(Debug, Clone)]
pub struct Lu<D> {
    n: usize,
    a: Vec<D>,
    perm: Vec<usize>,
    /// the row permutation is odd (an odd number of row swaps)
    odd: bool,
}

impl<D: Scalar> Lu<D> {
    /// Factors `a` (n×n, row-major). Returns None when a pivot is exactly zero.
    pub fn new(a: Vec<D>, n: usize) -> Option<Lu<D>> {
        debug_assert_eq!(a.len(), n * n);
        let mut lu = Lu { n, a, perm: Vec::new(), odd: false };
        lu.factor().then_some(lu)
    }

    /// No matrix yet: storage for [`Lu::refactor`].
    pub fn empty() -> Lu<D> {
        Lu { n: 0, a: Vec::new(), perm: Vec::new(), odd: false }
    }

    /// Factors `a` (n×n, row-major) in place of the present factors, reusing the storage; false
    /// (and the factors unusable) when a pivot is exactly zero.
    pub fn refactor(&mut self, a: &[D], n: usize) -> bool {
        debug_assert_eq!(a.len(), n * n);
        self.n = n;
        self.a.clear();
        self.a.extend_from_slice(a);
        self.factor()
    }

    /// Partial-pivoting elimination of `self.a` in place.
    fn factor(&mut self) -> bool {
        let n = self.n;
        let Lu { a, perm, odd, .. } = self;
        perm.clear();
        perm.extend(0..n);
        *odd = false;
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
                return false;
            }
            let (upper, lower) = a.split_at_mut((k + 1) * n);
            let pivot_row = &mut upper[k * n..];
            if p != k {
                pivot_row.swap_with_slice(&mut lower[(p - k - 1) * n..(p - k) * n]);
                perm.swap(k, p);
                *odd = !*odd;
            }
            // rows below k: row_r[k] = f = row_r[k] / pivot, row_r[c] -= f · row_k[c] (c > k)
            let piv = pivot_row[k];
            let pivot_tail = &pivot_row[k + 1..];
            for row in lower.chunks_exact_mut(n) {
                let f = row[k] / piv;
                row[k] = f;
                for (x, &u) in row[k + 1..].iter_mut().zip(pivot_tail) {
                    *x -= f * u;
                }
            }
        }
        true
    }

    /// The determinant.
    pub fn det(&self) -> D {
        let n = self.n;
        let mut d = D::c(1.0);
        for k in 0..n {
            d *= self.a[k * n + k];
        }
        if self.odd { -d } else { d }
    }

    /// Solves A x = b.
    pub fn solve(&self, b: &[D]) -> Vec<D> {
        let mut x = Vec::with_capacity(self.n);
        self.solve_into(b, &mut x);
        x
    }

    /// Solves A x = b into `x`, reusing its storage.
    pub fn solve_into(&self, b: &[D], x: &mut Vec<D>) {
        x.clear();
        x.extend(self.perm.iter().map(|&p| b[p]));
        self.substitute(x);
    }

    /// L y = x, then U x = y, in place (x already permuted).
    fn substitute(&self, x: &mut [D]) {
        let n = self.n;
        // L y = P b (unit diagonal), then U x = y, each row's sum in ascending column order
        for (r, row) in self.a.chunks_exact(n).enumerate().skip(1) {
            let (done, rest) = x.split_at_mut(r);
            rest[0] = row[..r].iter().zip(done.iter()).fold(rest[0], |acc, (&l, &v)| acc - l * v);
        }
        for (r, row) in self.a.chunks_exact(n).enumerate().rev() {
            let (head, tail) = x.split_at_mut(r + 1);
            let v = row[r + 1..].iter().zip(tail.iter()).fold(head[r], |acc, (&u, &v)| acc - u * v);
            head[r] = v / row[r];
        }
    }

    /// Solves A x = b in place of b.
    pub fn solve_in_place(&self, x: &mut [D]) {
        permute_forward(x, &self.perm);
        self.substitute(x);
    }

    /// Solves Aᵀ x = b.
    pub fn solve_transpose(&self, b: &[D]) -> Vec<D> {
        let mut x = Vec::with_capacity(self.n);
        self.solve_transpose_into(b, &mut x);
        x
    }

    /// Solves Aᵀ x = b into `x`, reusing its storage.
    pub fn solve_transpose_into(&self, b: &[D], x: &mut Vec<D>) {
        let n = self.n;
        // Aᵀ = Uᵀ Lᵀ P  →  Uᵀ y = b, Lᵀ z = y, x = Pᵀ z; column r of A is a[r], a[n + r], …
        // y is built in x, then permuted in place (x[perm[i]] = y[i], following the cycles)
        x.clear();
        x.extend_from_slice(b);
        let y = &mut x[..];
        for r in 0..n {
            let (done, rest) = y.split_at_mut(r);
            let col = self.a[r..].iter().step_by(n);
            let v = col.clone().zip(done.iter()).fold(rest[0], |acc, (&u, &v)| acc - u * v);
            rest[0] = v / self.a[r * n + r];
        }
        for r in (0..n).rev() {
            let (head, tail) = y.split_at_mut(r + 1);
            let col = self.a.get((r + 1) * n + r..).unwrap_or(&[]).iter().step_by(n);
            head[r] = col.zip(tail.iter()).fold(head[r], |acc, (&l, &v)| acc - l * v);
        }
        permute_inverse(y, &self.perm);
    }
}

/// v[i] ← v[perm[i]] for every i, in place: each cycle of the permutation is followed once.
fn permute_forward<D: Copy>(v: &mut [D], perm: &[usize]) {
    for start in 0..v.len() {
        if !cycle_starts_at(perm, start) {
            continue;
        }
        let carry = v[start];
        let mut i = start;
        while perm[i] != start {
            v[i] = v[perm[i]];
            i = perm[i];
        }
        v[i] = carry;
    }
}

/// Whether `start` is the smallest index of its cycle of `perm`.
fn cycle_starts_at(perm: &[usize], start: usize) -> bool {
    let mut i = perm[start];
    while i > start {
        i = perm[i];
    }
    i == start
}

/// x[perm[i]] = y[i] for the y in `v`, in place: each cycle of the permutation is followed once.
fn permute_inverse<D: Copy>(v: &mut [D], perm: &[usize]) {
    // a cycle is started only from its smallest index, so it is rotated exactly once
    for start in 0..v.len() {
        if !cycle_starts_at(perm, start) {
            continue;
        }
        // rotate: v[perm[start]] ← v[start], v[perm[perm[start]]] ← old v[perm[start]], …
        let mut carry = v[start];
        let mut j = perm[start];
        while j != start {
            std::mem::swap(&mut carry, &mut v[j]);
            j = perm[j];
        }
        v[start] = carry;
    }
}

/// a · b, summed in order from 0.
#[inline]
pub fn dot<D: Scalar>(a: &[D], b: &[D]) -> D {
    a.iter().zip(b).fold(D::c(0.0), |acc, (&x, &y)| acc + x * y)
}

/// max that keeps a NaN (f64::max drops it), so a broken figure cannot hide behind a peak.
pub fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

/// In-place Cholesky factorization A = L·Lᵀ of a symmetric positive definite n×n row-major
/// matrix: the lower triangle (diagonal included) is overwritten with L, the strict upper
/// triangle is left as it was. Entry (i, j) of L is (a_ij − Σ_{k<j} l_ik l_jk) / l_jj, summed in
/// increasing k. Err((j, d)) names the first pivot j whose value d (its real part) is not
/// positive and finite; the factor is then unusable.
pub fn cholesky<D: Scalar>(a: &mut [D], n: usize) -> Result<(), (usize, f64)> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d.val() > 0.0 && d.val().is_finite()) {
            return Err((j, d.val()));
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Ok(())
}

/// Solves L·Lᵀ·x = b in place (`b` becomes x) with the factor of [`cholesky`].
pub fn cholesky_solve<D: Scalar>(l: &[D], n: usize, b: &mut [D]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// A (rows×cols, row-major) times x.
pub fn mat_vec<D: Scalar>(a: &[D], rows: usize, cols: usize, x: &[D]) -> Vec<D> {
    (0..rows).map(|r| (0..cols).fold(D::c(0.0), |acc, c| acc + a[r * cols + c] * x[c])).collect()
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

/// A lower bound on the least eigenvalue of a symmetric positive definite k × k matrix `g`
/// (row-major): λ_min ≥ 1/trace(G⁻¹), since trace(G⁻¹) = Σ 1/λ_i, and trace(G⁻¹) = ‖L⁻¹‖_F² of
/// the Cholesky factor G = LLᵀ. About k³/3 multiply-adds, against the iterations of an
/// eigen-decomposition. 0 when the factorization fails (G not numerically positive definite).
pub fn least_eigen_floor(g: &[f64], k: usize) -> f64 {
    let inner = |l: &mut [f64]| {
        l.copy_from_slice(&g[..k * k]);
        if cholesky(l, k).is_err() {
            return 0.0;
        }
        // ‖L⁻¹‖_F², column c of L⁻¹ by forward substitution (zero above row c)
        with_f64_scratch(k, |y| {
            let mut sum = 0.0;
            for c in 0..k {
                for i in c..k {
                    let row = &l[i * k + c..i * k + i];
                    let s = row
                        .iter()
                        .zip(&y[c..i])
                        .fold(if i == c { 1.0 } else { 0.0 }, |acc, (lij, yj)| acc - lij * yj);
                    y[i] = s / l[i * k + i];
                    sum += y[i] * y[i];
                }
            }
            if sum > 0.0 && sum.is_finite() { 1.0 / sum } else { 0.0 }
        })
    };
    with_f64_scratch(k * k, inner)
}

/// Entries the stack buffer of [`with_f64_scratch`] holds.
const STACK_F64: usize = 64;

/// [`with_scratch`] for f64 with a larger stack buffer (an 8 × 8 matrix), zero-filled (a short
/// one, the common case, fills only [`with_scratch`]'s buffer).
#[inline]
pub fn with_f64_scratch<R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    if len <= STACK_SCRATCH {
        with_scratch(len, 0.0, f)
    } else if len <= STACK_F64 {
        let mut buf = [0.0; STACK_F64];
        f(&mut buf[..len])
    } else {
        f(&mut vec![0.0; len])
    }
}

/// A dimension of a kernel, known at run time (`usize`) or at compile time ([`Fixed`]). A kernel
/// generic over its dimensions is compiled once for every size and once more for each size a
/// caller names, with its loops' trip counts known (unrolled, bounds checks dropped); both run
/// the same floating-point operations in the same order, so their results are bit for bit equal.
pub trait Size: Copy {
    fn get(self) -> usize;

    /// f(0), f(1), …, f(K − 1), stopping at the first error: a loop, written out in full when
    /// the size is known at compile time, so that the loops inside `f` have known trip counts
    /// too (`f` should then be `#[inline(always)]`).
    #[inline(always)]
    fn try_each<E>(self, mut f: impl FnMut(usize) -> Result<(), E>) -> Result<(), E> {
        for j in 0..self.get() {
            f(j)?;
        }
        Ok(())
    }

    /// f(0), f(1), …, f(K − 1) ([`Size::try_each`] without errors).
    #[inline(always)]
    fn each(self, mut f: impl FnMut(usize)) {
        let _ = self.try_each(
            #[inline(always)]
            |j| {
                f(j);
                Ok::<(), ()>(())
            },
        );
    }

    /// f(K − 1), …, f(1), f(0), written out in full when the size is known at compile time.
    #[inline(always)]
    fn each_rev(self, mut f: impl FnMut(usize)) {
        for j in (0..self.get()).rev() {
            f(j);
        }
    }
}

impl Size for usize {
    #[inline(always)]
    fn get(self) -> usize {
        self
    }
}

/// The largest [`Fixed`] size whose loops [`Size::try_each`] writes out in full.
const WRITTEN_OUT: usize = 8;

/// The dimension K, known at compile time.
#[derive(Debug, Clone, Copy)]
pub struct Fixed<const K: usize>;

impl<const K: usize> Size for Fixed<K> {
    #[inline(always)]
    fn get(self) -> usize {
        K
    }

    #[inline(always)]
    fn try_each<E>(self, mut f: impl FnMut(usize) -> Result<(), E>) -> Result<(), E> {
        if K > WRITTEN_OUT {
            for j in 0..K {
                f(j)?;
            }
            return Ok(());
        }
        // each `j < K` is decided at compile time
        macro_rules! calls {
            ($($j:literal)*) => { $( if $j < K { f($j)?; } )* };
        }
        calls!(0 1 2 3 4 5 6 7);
        Ok(())
    }

    #[inline(always)]
    fn each_rev(self, mut f: impl FnMut(usize)) {
        if K > WRITTEN_OUT {
            for j in (0..K).rev() {
                f(j);
            }
            return;
        }
        macro_rules! calls {
            ($($j:literal)*) => { $( if $j < K { f($j); } )* };
        }
        calls!(7 6 5 4 3 2 1 0);
    }
}

/// Evaluates `$body` with `$n` and `$m` (the joint count n and the rows m of the task
/// constraint C) rebound as [`Size`]s: [`Fixed`] for the sizes compiled apart (the paper robot's,
/// n = 6 and m = 5), `usize` otherwise. The one list of those sizes for every hot kernel.
macro_rules! with_sizes {
    ($n:ident, $m:ident, $body:expr) => {
        match ($n, $m) {
            (6, 5) => {
                let ($n, $m) = ($crate::linalg::Fixed::<6>, $crate::linalg::Fixed::<5>);
                $body
            }
            _ => $body,
        }
    };
}
pub(crate) use with_sizes;

/// Entries a stack buffer of [`with_scratch`] holds; longer buffers go to the heap.
const STACK_SCRATCH: usize = 8;

/// Runs `f` on a scratch slice of `len` copies of `fill`: on the stack when it is short (the
/// small robots of every hot loop), on the heap otherwise, so per-stage work does not allocate.
#[inline]
pub fn with_scratch<T: Copy, R>(len: usize, fill: T, f: impl FnOnce(&mut [T]) -> R) -> R {
    if len <= STACK_SCRATCH {
        let mut buf = [fill; STACK_SCRATCH];
        f(&mut buf[..len])
    } else {
        f(&mut vec![fill; len])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The indices [`Size::try_each`] and [`Size::each_rev`] visit, and where `try_each` stops.
    fn visits(size: impl Size) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
        let (mut up, mut down, mut until) = (Vec::new(), Vec::new(), Vec::new());
        size.each(|j| up.push(j));
        size.each_rev(|j| down.push(j));
        let stopped = size.try_each(|j| {
            until.push(j);
            if j == 2 { Err(j) } else { Ok(()) }
        });
        assert_eq!(stopped, if size.get() > 2 { Err(2) } else { Ok(()) });
        (up, down, until)
    }

    #[test]
    fn fixed_sizes_visit_the_indices_run_time_sizes_visit() {
        for (fixed, run_time) in [
            (visits(Fixed::<0>), visits(0)),
            (visits(Fixed::<1>), visits(1)),
            (visits(Fixed::<5>), visits(5)),
            (visits(Fixed::<8>), visits(8)),
            (visits(Fixed::<11>), visits(11)),
        ] {
            assert_eq!(fixed, run_time);
        }
        let (up, down, until) = visits(Fixed::<5>);
        assert_eq!((up, down, until), (vec![0, 1, 2, 3, 4], vec![4, 3, 2, 1, 0], vec![0, 1, 2]));
    }

    /// A 5×5 matrix that needs row swaps (zero leading pivot), with det computed by cofactors.
    fn matrix() -> Vec<f64> {
        (0..25)
            .map(|k| {
                let (r, c) = (k / 5, k % 5);
                if r == 0 && c == 0 {
                    0.0
                } else {
                    ((r * 7 + c * 3) % 11) as f64 - 4.0 + if r == c { 3.0 } else { 0.0 }
                }
            })
            .collect()
    }

    fn cofactor_det(a: &[f64], n: usize) -> f64 {
        if n == 1 {
            return a[0];
        }
        (0..n)
            .map(|c| {
                let minor: Vec<f64> = (1..n)
                    .flat_map(|r| (0..n).filter(move |&k| k != c).map(move |k| a[r * n + k]))
                    .collect();
                let sign = if c % 2 == 0 { 1.0 } else { -1.0 };
                sign * a[c] * cofactor_det(&minor, n - 1)
            })
            .sum()
    }

    #[test]
    fn lu_solves_both_systems_and_gives_the_determinant() {
        let a = matrix();
        let n = 5;
        let lu = Lu::new(a.clone(), n).expect("regular");
        let b = [1.0, -2.0, 0.5, 3.0, -1.5];
        let x = lu.solve(&b);
        let ax = mat_vec(&a, n, n, &x);
        let xt = lu.solve_transpose(&b);
        let atx = mat_t_vec(&a, n, n, &xt);
        for i in 0..n {
            assert!((ax[i] - b[i]).abs() < 1e-12, "A x: {ax:?}");
            assert!((atx[i] - b[i]).abs() < 1e-12, "Aᵀ x: {atx:?}");
        }
        let det = cofactor_det(&a, n);
        assert!(det.abs() > 1.0);
        assert!((lu.det() - det).abs() < 1e-10 * det.abs(), "{} vs {det}", lu.det());
        // one row swap flips the sign
        let mut swapped = a.clone();
        for c in 0..n {
            swapped.swap(c, n + c);
        }
        let d2 = Lu::new(swapped, n).expect("regular").det();
        assert!((d2 + det).abs() < 1e-10 * det.abs());
        // an exactly zero pivot column has no factorization
        assert!(Lu::new(vec![0.0, 1.0, 0.0, 2.0], 2).is_none());
    }

    /// L·Lᵀ reproduces an SPD matrix, the solve inverts it, and the first bad pivot is named.
    #[test]
    fn cholesky_factors_solves_and_names_the_failing_pivot() {
        let n = 3;
        let a = vec![4.0, 2.0, -2.0, 2.0, 5.0, 1.0, -2.0, 1.0, 6.0];
        let mut l = a.clone();
        cholesky(&mut l, n).expect("SPD");
        for i in 0..n {
            for j in 0..=i {
                let s: f64 = (0..=j).map(|k| l[i * n + k] * l[j * n + k]).sum();
                assert!((s - a[i * n + j]).abs() < 1e-14, "({i}, {j}): {s}");
            }
        }
        let b = [1.0, -2.0, 0.5];
        let mut x = b;
        cholesky_solve(&l, n, &mut x);
        let ax = mat_vec(&a, n, n, &x);
        assert!(ax.iter().zip(&b).all(|(u, v)| (u - v).abs() < 1e-14), "{ax:?}");
        // the second pivot is 1 − 4 = −3
        let mut bad = vec![1.0, 2.0, 2.0, 1.0];
        assert_eq!(cholesky(&mut bad, 2), Err((1, -3.0)));
        assert!(nan_max(1.0, f64::NAN).is_nan());
        assert_eq!((nan_max(1.0, 2.0), dot(&[1.0, 2.0], &[3.0, -4.0])), (2.0, -5.0));
    }

    /// 1/trace(G⁻¹) lies in [λ_min/k, λ_min] (each 1/λ_i ≤ 1/λ_min), against nalgebra's
    /// eigenvalues of AᵀA from 1 × 1 to 9 × 9 (the stack and the heap buffer), with condition
    /// numbers up to about 1e9 (to the eigenvalues' own rounding, 1e-14 of the largest); not
    /// positive definite gives 0.
    #[test]
    fn the_least_eigenvalue_floor_bounds_it_from_below() {
        let mut seed = 11u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 1..=9 {
            for squeeze in [1.0, 1e-2, 1e-4] {
                let mut a: Vec<f64> = (0..k * k).map(|_| rand()).collect();
                // one direction squeezed: λ_min ≈ squeeze² times the others
                a[..k].iter_mut().for_each(|x| *x *= squeeze);
                let a = nalgebra::DMatrix::from_row_slice(k, k, &a);
                let g = a.transpose() * &a;
                let ev = g.symmetric_eigenvalues();
                let (lo, slack) = (ev.min(), 1e-14 * ev.max());
                let floor = least_eigen_floor(g.as_slice(), k);
                assert!(floor <= lo + slack, "k = {k}: {floor:e} above {lo:e}");
                assert!(floor >= lo / k as f64 - slack, "k = {k}: {floor:e} under {lo:e}/k");
            }
        }
        assert_eq!(least_eigen_floor(&[1.0, 2.0, 2.0, 1.0], 2), 0.0);
    }

    #[test]
    fn inverse_permutation_in_place_follows_every_cycle() {
        // cycles (0 3 5), (1), (2 4), (6 7 8 9)
        let perm = [3, 1, 4, 5, 2, 0, 7, 8, 9, 6];
        let y: Vec<f64> = (0..10).map(|i| i as f64 * 1.5 - 2.0).collect();
        let mut expect = vec![0.0; 10];
        for (i, &p) in perm.iter().enumerate() {
            expect[p] = y[i];
        }
        let mut v = y.clone();
        permute_inverse(&mut v, &perm);
        assert_eq!(v, expect);
        // and back: v[i] ← v[perm[i]]
        permute_forward(&mut v, &perm);
        assert_eq!(v, y);
    }

    #[test]
    fn refactoring_in_place_gives_the_fresh_factors_bit_for_bit() {
        let a = matrix();
        let n = 5;
        let fresh = Lu::new(a.clone(), n).expect("regular");
        // storage first used for another matrix (and a failed one), then for a
        let mut lu = Lu::empty();
        assert!(lu.refactor(&[2.0, 1.0, 1.0, 3.0], 2));
        assert!(!lu.refactor(&[0.0, 1.0, 0.0, 2.0], 2));
        assert!(lu.refactor(&a, n));
        let b = [1.0, -2.0, 0.5, 3.0, -1.5];
        let mut x = vec![7.0; 9];
        lu.solve_into(&b, &mut x);
        assert_eq!(x, fresh.solve(&b));
        lu.solve_transpose_into(&b, &mut x);
        assert_eq!(x, fresh.solve_transpose(&b));
        let mut y = b.to_vec();
        lu.solve_in_place(&mut y);
        assert_eq!(y, fresh.solve(&b));
        assert_eq!(lu.det(), fresh.det());
    }
}
