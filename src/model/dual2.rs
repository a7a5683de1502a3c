//! A forward-mode second-order number for whole Hessians in one pass: [`Dual2Sym`] carries a
//! value, its gradient in N directions and the packed upper triangle of its N×N Hessian.
//!
//! The planner's exact Hessian needs the θθ block of a scalar ℓ(θ) at every collocation point.
//! Hyper-dual numbers (`num_dual::HyperDual64`) give one entry per pass, so the block costs
//! n(n+1)/2 passes through the model code, each recomputing the value and the two first
//! derivatives; one pass of `Dual2Sym<n, n(n+1)/2>` gives all of it.
//!
//! **Rules.** Every elementary function f goes through one chain rule with its value f0 and
//! first and second derivatives f1, f2 at the real part (as num-dual's `impl_derivatives!`):
//! re = f0, gᵢ = f1·gᵢ, hᵢⱼ = f1·hᵢⱼ + f2·gᵢ·gⱼ. Products: (ab)ᵢⱼ = a·bᵢⱼ + b·aᵢⱼ + aᵢbⱼ + aⱼbᵢ;
//! quotients q = a/b from a = qb: qᵢⱼ = (aᵢⱼ − q·bᵢⱼ − qᵢbⱼ − qⱼbᵢ)/b. Comparisons look at the real
//! part only, so dual code takes the branches the f64 code takes.
//!
//! **Layout.** `h` is the upper triangle (i ≤ j) row by row: (0,0) (0,1) … (0,N−1) (1,1) … — row i
//! starts at i·N − i(i−1)/2. H = N(N+1)/2 is checked at compile time by every constructor (the
//! fields are public, so a struct literal is the caller's to get right).

use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};

/// Value, gradient (N lanes) and packed upper-triangular Hessian (H = N(N+1)/2 entries).
#[derive(Clone, Copy, Debug)]
pub struct Dual2Sym<const N: usize, const H: usize> {
    /// the value
    pub re: f64,
    /// ∂/∂xᵢ
    pub g: [f64; N],
    /// ∂²/∂xᵢ∂xⱼ for i ≤ j, row-major upper triangle ([`Dual2Sym::hess`] reads either order)
    pub h: [f64; H],
}

/// The paper's size: six joints.
pub type Dual2Sym6 = Dual2Sym<6, 21>;

/// Index in the packed upper triangle of entry (i, j), i ≤ j < n.
#[inline]
pub const fn packed_index(n: usize, i: usize, j: usize) -> usize {
    i * (2 * n + 1 - i) / 2 + (j - i)
}

impl<const N: usize, const H: usize> Dual2Sym<N, H> {
    /// Compile-time check of the layout, referenced by every constructor.
    const LAYOUT: () = assert!(H == N * (N + 1) / 2, "Dual2Sym<N, H> needs H = N(N+1)/2");

    /// From all parts.
    #[inline]
    pub fn new(re: f64, g: [f64; N], h: [f64; H]) -> Self {
        let () = Self::LAYOUT;
        Dual2Sym { re, g, h }
    }

    /// The constant `re` (zero derivatives).
    #[inline]
    pub fn from_re(re: f64) -> Self {
        Self::new(re, [0.0; N], [0.0; H])
    }

    /// The independent variable number `index` (< N) at `value`: unit gradient in lane `index`,
    /// zero Hessian.
    #[inline]
    pub fn variable(value: f64, index: usize) -> Self {
        let mut x = Self::from_re(value);
        x.g[index] = 1.0;
        x
    }

    /// The same number over N2 lanes, lane i (< `lanes`) moved to lane `offset + i`; the lanes
    /// from `lanes` on must carry nothing. A quantity of one arm, computed with the arm's joints
    /// on lanes 0..`lanes`, is so placed on the arm's lanes of the whole robot. Panics unless
    /// `lanes` ≤ N and `offset + lanes` ≤ N2.
    #[inline]
    pub fn embed<const N2: usize, const H2: usize>(
        &self,
        offset: usize,
        lanes: usize,
    ) -> Dual2Sym<N2, H2> {
        let mut out = Dual2Sym::<N2, H2>::from_re(self.re);
        out.g[offset..offset + lanes].copy_from_slice(&self.g[..lanes]);
        for i in 0..lanes {
            let (from, to) = (packed_index(N, i, i), packed_index(N2, offset + i, offset + i));
            out.h[to..to + lanes - i].copy_from_slice(&self.h[from..from + lanes - i]);
        }
        out
    }

    /// Hessian entry (i, j), either order (i, j < N).
    #[inline]
    pub fn hess(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        self.h[packed_index(N, i, j)]
    }

    /// The whole N×N Hessian.
    #[allow(clippy::needless_range_loop)]
    pub fn hessian(&self) -> [[f64; N]; N] {
        let mut out = [[0.0; N]; N];
        let mut k = 0;
        for i in 0..N {
            for j in i..N {
                out[i][j] = self.h[k];
                out[j][i] = self.h[k];
                k += 1;
            }
        }
        out
    }

    /// The rows of the packed upper triangle: row i and the range of `h` it takes (its entries
    /// (i, j) for j = i..N). The kernels below run over a row as zipped slices, with no index
    /// checks, so that the compiler can vectorize them; each entry's arithmetic is the same.
    #[inline(always)]
    fn rows() -> impl Iterator<Item = (usize, std::ops::Range<usize>)> {
        (0..N).scan(0, |k, i| {
            let row = *k..*k + (N - i);
            *k = row.end;
            Some((i, row))
        })
    }

    /// f(self) from f's value f0 and derivatives f1, f2 at the real part.
    #[inline]
    fn chain_rule(&self, f0: f64, f1: f64, f2: f64) -> Self {
        let mut out = Self::from_re(f0);
        for i in 0..N {
            out.g[i] = f1 * self.g[i];
        }
        for (i, row) in Self::rows() {
            let gi = f2 * self.g[i];
            let entries = out.h[row.clone()].iter_mut().zip(&self.h[row]).zip(&self.g[i..]);
            for ((o, &h), &gj) in entries {
                *o = f1 * h + gi * gj;
            }
        }
        out
    }

    #[inline]
    fn mul_dual(&self, b: &Self) -> Self {
        let a = self;
        let mut out = Self::from_re(a.re * b.re);
        for i in 0..N {
            out.g[i] = a.re * b.g[i] + b.re * a.g[i];
        }
        for (i, row) in Self::rows() {
            let (ai, bi) = (a.g[i], b.g[i]);
            let (ah, bh) = (&a.h[row.clone()], &b.h[row.clone()]);
            let entries = out.h[row].iter_mut().zip(ah).zip(bh).zip(&a.g[i..]).zip(&b.g[i..]);
            for ((((o, &ah), &bh), &agj), &bgj) in entries {
                *o = a.re * bh + b.re * ah + ai * bgj + bi * agj;
            }
        }
        out
    }

    #[inline]
    fn div_dual(&self, b: &Self) -> Self {
        let a = self;
        let inv = 1.0 / b.re;
        let q = a.re * inv;
        let mut out = Self::from_re(q);
        for i in 0..N {
            out.g[i] = (a.g[i] - q * b.g[i]) * inv;
        }
        let Dual2Sym { g: og, h: oh, .. } = &mut out;
        for (i, row) in Self::rows() {
            let (qi, bi) = (og[i], b.g[i]);
            let (ah, bh) = (&a.h[row.clone()], &b.h[row.clone()]);
            let entries = oh[row].iter_mut().zip(ah).zip(bh).zip(&b.g[i..]).zip(&og[i..]);
            for ((((o, &ah), &bh), &bgj), &ogj) in entries {
                *o = (ah - q * bh - qi * bgj - bi * ogj) * inv;
            }
        }
        out
    }

    /// self·s for a constant s.
    #[inline]
    fn scaled(mut self, s: f64) -> Self {
        self.re *= s;
        for x in &mut self.g {
            *x *= s;
        }
        for x in &mut self.h {
            *x *= s;
        }
        self
    }
}

impl<const N: usize, const H: usize> Default for Dual2Sym<N, H> {
    fn default() -> Self {
        Self::from_re(0.0)
    }
}

impl<const N: usize, const H: usize> From<f64> for Dual2Sym<N, H> {
    #[inline]
    fn from(x: f64) -> Self {
        Self::from_re(x)
    }
}

// ---- arithmetic with Self ----

impl<const N: usize, const H: usize> Add for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn add(mut self, rhs: Self) -> Self {
        self += rhs;
        self
    }
}

impl<const N: usize, const H: usize> Sub for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn sub(mut self, rhs: Self) -> Self {
        self -= rhs;
        self
    }
}

impl<const N: usize, const H: usize> Mul for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.mul_dual(&rhs)
    }
}

impl<const N: usize, const H: usize> Div for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn div(self, rhs: Self) -> Self {
        self.div_dual(&rhs)
    }
}

/// a − b·q with q the integer quotient of f64's `%` (taken as a constant: its derivative is zero
/// wherever it is defined); the real part is f64's `%`. q comes from the remainder itself, not
/// from trunc(a/b), which rounds: 1.0 % 0.1 is 0.09999…, the branch of q = 9, while 1.0/0.1 = 10.
impl<const N: usize, const H: usize> Rem for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn rem(self, rhs: Self) -> Self {
        let q = ((self.re - self.re % rhs.re) / rhs.re).round();
        let mut out = self - rhs.scaled(q);
        out.re = self.re % rhs.re;
        out
    }
}

impl<const N: usize, const H: usize> Neg for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn neg(mut self) -> Self {
        self.re = -self.re;
        for x in &mut self.g {
            *x = -*x;
        }
        for x in &mut self.h {
            *x = -*x;
        }
        self
    }
}

impl<const N: usize, const H: usize> Neg for &Dual2Sym<N, H> {
    type Output = Dual2Sym<N, H>;
    #[inline]
    fn neg(self) -> Dual2Sym<N, H> {
        -*self
    }
}

impl<const N: usize, const H: usize> AddAssign for Dual2Sym<N, H> {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        self.re += rhs.re;
        for (x, y) in self.g.iter_mut().zip(&rhs.g) {
            *x += y;
        }
        for (x, y) in self.h.iter_mut().zip(&rhs.h) {
            *x += y;
        }
    }
}

impl<const N: usize, const H: usize> SubAssign for Dual2Sym<N, H> {
    #[inline]
    fn sub_assign(&mut self, rhs: Self) {
        self.re -= rhs.re;
        for (x, y) in self.g.iter_mut().zip(&rhs.g) {
            *x -= y;
        }
        for (x, y) in self.h.iter_mut().zip(&rhs.h) {
            *x -= y;
        }
    }
}

impl<const N: usize, const H: usize> MulAssign for Dual2Sym<N, H> {
    #[inline]
    fn mul_assign(&mut self, rhs: Self) {
        *self = self.mul_dual(&rhs);
    }
}

impl<const N: usize, const H: usize> DivAssign for Dual2Sym<N, H> {
    #[inline]
    fn div_assign(&mut self, rhs: Self) {
        *self = self.div_dual(&rhs);
    }
}

impl<const N: usize, const H: usize> RemAssign for Dual2Sym<N, H> {
    #[inline]
    fn rem_assign(&mut self, rhs: Self) {
        *self = *self % rhs;
    }
}

/// The by-reference forms of the binary operators, through the by-value ones (the type is Copy).
macro_rules! forward_ref_binop {
    ($($trt:ident $mth:ident),*) => {$(
        impl<const N: usize, const H: usize> $trt<&Dual2Sym<N, H>> for Dual2Sym<N, H> {
            type Output = Dual2Sym<N, H>;
            #[inline]
            fn $mth(self, rhs: &Dual2Sym<N, H>) -> Dual2Sym<N, H> {
                $trt::$mth(self, *rhs)
            }
        }
        impl<const N: usize, const H: usize> $trt<Dual2Sym<N, H>> for &Dual2Sym<N, H> {
            type Output = Dual2Sym<N, H>;
            #[inline]
            fn $mth(self, rhs: Dual2Sym<N, H>) -> Dual2Sym<N, H> {
                $trt::$mth(*self, rhs)
            }
        }
        impl<const N: usize, const H: usize> $trt<&Dual2Sym<N, H>> for &Dual2Sym<N, H> {
            type Output = Dual2Sym<N, H>;
            #[inline]
            fn $mth(self, rhs: &Dual2Sym<N, H>) -> Dual2Sym<N, H> {
                $trt::$mth(*self, *rhs)
            }
        }
    )*};
}

forward_ref_binop!(Add add, Sub sub, Mul mul, Div div, Rem rem);

// ---- arithmetic with f64 (either side) ----

impl<const N: usize, const H: usize> Add<f64> for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn add(mut self, rhs: f64) -> Self {
        self.re += rhs;
        self
    }
}

impl<const N: usize, const H: usize> Sub<f64> for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn sub(mut self, rhs: f64) -> Self {
        self.re -= rhs;
        self
    }
}

impl<const N: usize, const H: usize> Mul<f64> for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: f64) -> Self {
        self.scaled(rhs)
    }
}

/// Every part divided by the constant (as num-dual does, not multiplied by its reciprocal).
impl<const N: usize, const H: usize> Div<f64> for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn div(mut self, rhs: f64) -> Self {
        self.re /= rhs;
        for x in &mut self.g {
            *x /= rhs;
        }
        for x in &mut self.h {
            *x /= rhs;
        }
        self
    }
}

impl<const N: usize, const H: usize> Rem<f64> for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn rem(mut self, rhs: f64) -> Self {
        self.re %= rhs;
        self
    }
}

impl<const N: usize, const H: usize> AddAssign<f64> for Dual2Sym<N, H> {
    #[inline]
    fn add_assign(&mut self, rhs: f64) {
        self.re += rhs;
    }
}

impl<const N: usize, const H: usize> SubAssign<f64> for Dual2Sym<N, H> {
    #[inline]
    fn sub_assign(&mut self, rhs: f64) {
        self.re -= rhs;
    }
}

impl<const N: usize, const H: usize> MulAssign<f64> for Dual2Sym<N, H> {
    #[inline]
    fn mul_assign(&mut self, rhs: f64) {
        *self = self.scaled(rhs);
    }
}

impl<const N: usize, const H: usize> DivAssign<f64> for Dual2Sym<N, H> {
    #[inline]
    fn div_assign(&mut self, rhs: f64) {
        *self = *self / rhs;
    }
}

impl<const N: usize, const H: usize> RemAssign<f64> for Dual2Sym<N, H> {
    #[inline]
    fn rem_assign(&mut self, rhs: f64) {
        self.re %= rhs;
    }
}

impl<const N: usize, const H: usize> Add<Dual2Sym<N, H>> for f64 {
    type Output = Dual2Sym<N, H>;
    #[inline]
    fn add(self, rhs: Dual2Sym<N, H>) -> Dual2Sym<N, H> {
        rhs + self
    }
}

impl<const N: usize, const H: usize> Sub<Dual2Sym<N, H>> for f64 {
    type Output = Dual2Sym<N, H>;
    #[inline]
    fn sub(self, rhs: Dual2Sym<N, H>) -> Dual2Sym<N, H> {
        -rhs + self
    }
}

impl<const N: usize, const H: usize> Mul<Dual2Sym<N, H>> for f64 {
    type Output = Dual2Sym<N, H>;
    #[inline]
    fn mul(self, rhs: Dual2Sym<N, H>) -> Dual2Sym<N, H> {
        rhs.scaled(self)
    }
}

impl<const N: usize, const H: usize> Div<Dual2Sym<N, H>> for f64 {
    type Output = Dual2Sym<N, H>;
    #[inline]
    fn div(self, rhs: Dual2Sym<N, H>) -> Dual2Sym<N, H> {
        rhs.recip().scaled(self)
    }
}

// ---- num-traits ----

impl<const N: usize, const H: usize> Zero for Dual2Sym<N, H> {
    #[inline]
    fn zero() -> Self {
        Self::from_re(0.0)
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.re.is_zero()
    }
}

impl<const N: usize, const H: usize> One for Dual2Sym<N, H> {
    #[inline]
    fn one() -> Self {
        Self::from_re(1.0)
    }
    #[inline]
    fn is_one(&self) -> bool {
        self.re.is_one()
    }
}

/// Parses the real part (zero derivatives).
impl<const N: usize, const H: usize> Num for Dual2Sym<N, H> {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    fn from_str_radix(s: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        <f64 as Num>::from_str_radix(s, radix).map(Self::from_re)
    }
}

/// As num-dual: the sign is the real part's.
impl<const N: usize, const H: usize> Signed for Dual2Sym<N, H> {
    #[inline]
    fn abs(&self) -> Self {
        if self.is_positive() { *self } else { -*self }
    }
    #[inline]
    fn abs_sub(&self, other: &Self) -> Self {
        if self.re > other.re { *self - *other } else { Self::zero() }
    }
    #[inline]
    fn signum(&self) -> Self {
        if self.is_positive() {
            Self::one()
        } else if self.is_zero() {
            Self::zero()
        } else {
            -Self::one()
        }
    }
    #[inline]
    fn is_positive(&self) -> bool {
        Signed::is_positive(&self.re)
    }
    #[inline]
    fn is_negative(&self) -> bool {
        Signed::is_negative(&self.re)
    }
}

impl<const N: usize, const H: usize> Inv for Dual2Sym<N, H> {
    type Output = Self;
    #[inline]
    fn inv(self) -> Self {
        self.recip()
    }
}

impl<const N: usize, const H: usize> Sum for Dual2Sym<N, H> {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl<'a, const N: usize, const H: usize> Sum<&'a Dual2Sym<N, H>> for Dual2Sym<N, H> {
    fn sum<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + *x)
    }
}

impl<const N: usize, const H: usize> Product for Dual2Sym<N, H> {
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

impl<'a, const N: usize, const H: usize> Product<&'a Dual2Sym<N, H>> for Dual2Sym<N, H> {
    fn product<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * *x)
    }
}

macro_rules! from_primitive {
    ($($mth:ident $t:ty),*) => {
        impl<const N: usize, const H: usize> FromPrimitive for Dual2Sym<N, H> {
            $(
                #[inline]
                fn $mth(n: $t) -> Option<Self> {
                    f64::$mth(n).map(Self::from_re)
                }
            )*
        }
    };
}

from_primitive!(
    from_isize isize, from_i8 i8, from_i16 i16, from_i32 i32, from_i64 i64, from_i128 i128,
    from_usize usize, from_u8 u8, from_u16 u16, from_u32 u32, from_u64 u64, from_u128 u128,
    from_f32 f32, from_f64 f64
);

// ---- comparisons: the real part only ----

impl<const N: usize, const H: usize> PartialEq for Dual2Sym<N, H> {
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.re == other.re
    }
}

impl<const N: usize, const H: usize> PartialEq<f64> for Dual2Sym<N, H> {
    #[inline]
    fn eq(&self, other: &f64) -> bool {
        self.re == *other
    }
}

impl<const N: usize, const H: usize> PartialOrd for Dual2Sym<N, H> {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(&other.re)
    }
}

impl<const N: usize, const H: usize> PartialOrd<f64> for Dual2Sym<N, H> {
    #[inline]
    fn partial_cmp(&self, other: &f64) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(other)
    }
}

impl<const N: usize, const H: usize> fmt::Display for Dual2Sym<N, H> {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        fmt::Display::fmt(&self.re, f)?;
        write!(f, " + {:?}ε + {:?}ε²", self.g, self.h)
    }
}

// ---- num-dual ----

impl<const N: usize, const H: usize> DualStruct for Dual2Sym<N, H> {
    type Real = f64;
    type Inner = f64;
    #[inline]
    fn re(&self) -> f64 {
        self.re
    }
    #[inline]
    fn from_inner(inner: &f64) -> Self {
        Self::from_re(*inner)
    }
}

impl<const N: usize, const H: usize> Mappable<Self> for Dual2Sym<N, H> {
    type Output<O> = O;
    #[inline]
    fn map_dual<M: Fn(Self) -> O, O>(self, f: M) -> O {
        f(self)
    }
}

impl<const N: usize, const H: usize> DualNum for Dual2Sym<N, H> {
    type Primitive = f64;
    const NDERIV: usize = 2;
    type InnerDual = f64;

    #[inline]
    fn from_re(re: f64) -> Self {
        Dual2Sym::from_re(re)
    }

    #[inline]
    fn scale(self, factor: &f64) -> Self {
        self.scaled(*factor)
    }

    #[inline]
    fn recip(&self) -> Self {
        let f0 = self.re.recip();
        let f1 = -f0 * f0;
        let f2 = -f1 * f0 * 2.0;
        self.chain_rule(f0, f1, f2)
    }

    #[inline]
    fn powi(&self, n: i32) -> Self {
        match n {
            0 => Self::one(),
            1 => *self,
            2 => *self * *self,
            _ => {
                let x = self.re;
                let pow3 = x.powi(n - 3);
                let f0 = pow3 * x * x * x;
                let f1 = pow3 * x * x * f64::from(n);
                let f2 = pow3 * x * f64::from(n) * f64::from(n - 1);
                self.chain_rule(f0, f1, f2)
            }
        }
    }

    #[inline]
    fn powf(&self, n: f64) -> Self {
        if n == 0.0 {
            Self::one()
        } else if n == 1.0 {
            *self
        } else if (n - 2.0).abs() < f64::EPSILON {
            *self * *self
        } else {
            let x = self.re;
            let pow3 = x.powf(n - 3.0);
            let f0 = pow3 * x * x * x;
            let f1 = pow3 * x * x * n;
            let f2 = pow3 * x * n * (n - 1.0);
            self.chain_rule(f0, f1, f2)
        }
    }

    #[inline]
    fn sqrt(&self) -> Self {
        let rec = self.re.recip();
        let f0 = self.re.sqrt();
        let f1 = f0 * rec * 0.5;
        let f2 = -f1 * rec * 0.5;
        self.chain_rule(f0, f1, f2)
    }

    fn cbrt(&self) -> Self {
        let rec = self.re.recip();
        let third = 1.0 / 3.0;
        let f0 = self.re.cbrt();
        let f1 = f0 * rec * third;
        let f2 = f1 * rec * (third - 1.0);
        self.chain_rule(f0, f1, f2)
    }

    fn exp(&self) -> Self {
        let f = self.re.exp();
        self.chain_rule(f, f, f)
    }

    fn exp2(&self) -> Self {
        let ln2 = std::f64::consts::LN_2;
        let f0 = self.re.exp2();
        self.chain_rule(f0, f0 * ln2, f0 * ln2 * ln2)
    }

    fn exp_m1(&self) -> Self {
        let f1 = self.re.exp();
        self.chain_rule(self.re.exp_m1(), f1, f1)
    }

    fn ln(&self) -> Self {
        let rec = self.re.recip();
        self.chain_rule(self.re.ln(), rec, -rec * rec)
    }

    fn log(&self, base: f64) -> Self {
        let rec = self.re.recip();
        let f1 = rec / base.ln();
        self.chain_rule(self.re.log(base), f1, -f1 * rec)
    }

    fn log2(&self) -> Self {
        let rec = self.re.recip();
        let f1 = rec / std::f64::consts::LN_2;
        self.chain_rule(self.re.log2(), f1, -f1 * rec)
    }

    fn log10(&self) -> Self {
        let rec = self.re.recip();
        let f1 = rec / std::f64::consts::LN_10;
        self.chain_rule(self.re.log10(), f1, -f1 * rec)
    }

    fn ln_1p(&self) -> Self {
        let rec = (self.re + 1.0).recip();
        self.chain_rule(self.re.ln_1p(), rec, -rec * rec)
    }

    #[inline]
    fn sin(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain_rule(s, c, -s)
    }

    #[inline]
    fn cos(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain_rule(c, -s, -c)
    }

    /// Both chain rules in one sweep over the lanes (they share gᵢgⱼ).
    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        let mut sin = Self::from_re(s);
        let mut cos = Self::from_re(c);
        for i in 0..N {
            sin.g[i] = c * self.g[i];
            cos.g[i] = -s * self.g[i];
        }
        for (i, row) in Self::rows() {
            let gi = self.g[i];
            let (sh, ch) = (&mut sin.h[row.clone()], &mut cos.h[row.clone()]);
            let entries = sh.iter_mut().zip(ch.iter_mut()).zip(&self.h[row]).zip(&self.g[i..]);
            for (((sh, ch), &h), &gj) in entries {
                let gg = gi * gj;
                *sh = c * h - s * gg;
                *ch = -s * h - c * gg;
            }
        }
        (sin, cos)
    }

    fn tan(&self) -> Self {
        let (s, c) = self.sin_cos();
        s / c
    }

    fn asin(&self) -> Self {
        let rec = (1.0 - self.re * self.re).recip();
        let f1 = rec.sqrt();
        self.chain_rule(self.re.asin(), f1, self.re * f1 * rec)
    }

    fn acos(&self) -> Self {
        let rec = (1.0 - self.re * self.re).recip();
        let f1 = -rec.sqrt();
        self.chain_rule(self.re.acos(), f1, self.re * f1 * rec)
    }

    fn atan(&self) -> Self {
        let rec = (1.0 + self.re * self.re).recip();
        self.chain_rule(self.re.atan(), rec, -self.re * rec * rec * 2.0)
    }

    fn atan2(&self, other: Self) -> Self {
        let mut out = (*self / other).atan();
        out.re = self.re.atan2(other.re);
        out
    }

    fn sinh(&self) -> Self {
        let (s, c) = (self.re.sinh(), self.re.cosh());
        self.chain_rule(s, c, s)
    }

    fn cosh(&self) -> Self {
        let (s, c) = (self.re.sinh(), self.re.cosh());
        self.chain_rule(c, s, c)
    }

    fn tanh(&self) -> Self {
        self.sinh() / self.cosh()
    }

    fn asinh(&self) -> Self {
        let rec = (1.0 + self.re * self.re).recip();
        let f1 = rec.sqrt();
        self.chain_rule(self.re.asinh(), f1, -self.re * f1 * rec)
    }

    fn acosh(&self) -> Self {
        let rec = (self.re * self.re - 1.0).recip();
        let f1 = rec.sqrt();
        self.chain_rule(self.re.acosh(), f1, -self.re * f1 * rec)
    }

    fn atanh(&self) -> Self {
        let rec = (1.0 - self.re * self.re).recip();
        self.chain_rule(self.re.atanh(), rec, self.re * rec * rec * 2.0)
    }

    fn sph_j0(&self) -> Self {
        if self.re.abs() < f64::EPSILON {
            Self::one() - *self * *self / 6.0
        } else {
            self.sin() / *self
        }
    }

    fn sph_j1(&self) -> Self {
        if self.re.abs() < f64::EPSILON {
            *self / 3.0
        } else {
            let (s, c) = self.sin_cos();
            (s - *self * c) / (*self * *self)
        }
    }

    fn sph_j2(&self) -> Self {
        if self.re.abs() < f64::EPSILON {
            *self * *self / 15.0
        } else {
            let (s, c) = self.sin_cos();
            let s2 = *self * *self;
            ((s - *self * c) * 3.0 - s2 * s) / (s2 * *self)
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::model::Scalar;
    use num_dual::HyperDual64;

    /// |a − b| ≤ tol·max(|a|, |b|, floor): relative, with `floor` the scale below which a
    /// difference is round-off of the larger entries of the same quantity.
    fn close(a: f64, b: f64, tol: f64, floor: f64) -> bool {
        (a - b).abs() <= tol * a.abs().max(b.abs()).max(floor)
    }

    /// Value, gradient and Hessian of `f` at `x` from n(n+1)/2 hyper-dual passes.
    fn hyper_reference(
        x: &[f64],
        f: impl Fn(&[HyperDual64]) -> HyperDual64,
    ) -> (f64, Vec<f64>, Vec<Vec<f64>>) {
        let n = x.len();
        let mut g = vec![0.0; n];
        let mut h = vec![vec![0.0; n]; n];
        let mut re = 0.0;
        for i in 0..n {
            for j in i..n {
                let hd: Vec<HyperDual64> = (0..n)
                    .map(|q| {
                        HyperDual64::new(
                            x[q],
                            if q == i { 1.0 } else { 0.0 },
                            if q == j { 1.0 } else { 0.0 },
                            0.0,
                        )
                    })
                    .collect();
                let v = f(&hd);
                re = v.re;
                g[i] = v.eps1;
                g[j] = v.eps2;
                h[i][j] = v.eps1eps2;
                h[j][i] = v.eps1eps2;
            }
        }
        (re, g, h)
    }

    fn check<const N: usize, const H: usize>(
        name: &str,
        x: &[f64],
        tol: f64,
        d2: impl Fn(&[Dual2Sym<N, H>]) -> Dual2Sym<N, H>,
        hd: impl Fn(&[HyperDual64]) -> HyperDual64,
    ) {
        assert_eq!(x.len(), N);
        let vars: Vec<Dual2Sym<N, H>> =
            x.iter().enumerate().map(|(i, &v)| Dual2Sym::variable(v, i)).collect();
        let v = d2(&vars);
        let (re, g, h) = hyper_reference(x, hd);
        assert!(close(v.re, re, tol, 0.0), "{name}: value {} vs {re}", v.re);
        let gmax = g.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..N {
            assert!(close(v.g[i], g[i], tol, 1e-3 * gmax), "{name}: g[{i}] {} vs {}", v.g[i], g[i]);
        }
        let hmax = h.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..N {
            for j in 0..N {
                assert!(
                    close(v.hess(i, j), h[i][j], tol, 1e-3 * hmax),
                    "{name}: h[{i}][{j}] {} vs {}",
                    v.hess(i, j),
                    h[i][j]
                );
            }
        }
        // not vacuous: something of second order is there
        assert!(hmax > 0.0, "{name}: zero Hessian");
    }

    /// Test functions of three variables, generic over the number type, one per case; together
    /// they exercise every operator and elementary function of `DualNum`.
    fn case<D: Scalar>(k: usize, x: &[D]) -> D {
        let (a, b, c) = (x[0], x[1], x[2]);
        match k {
            0 => a * b * c,
            1 => a / b + b / c * a,
            2 => (a + 2.0) * (b - 3.0) - (c * 1.5) / 0.7 + a * c,
            3 => -(a * b) + (-c) * a,
            4 => (a * b + c).recip() + (a + c).inv(),
            5 => {
                a.powi(3) * b + (a + b).powi(-2) + c.powi(2) * a + c.powi(1) * b + b.powi(0) * a * c
            }
            6 => (a * b).powf(2.5) + c.powf(-0.5) * a + (a + c).powf(2.0) * b + c.powf(1.0) * a,
            7 => (a * a + b * b + c).sqrt() * c,
            8 => (a * b).sin() + (b - c).cos() * a,
            9 => {
                let (s, co) = (a * c + b).sin_cos();
                s * b + co * co * a
            }
            10 => (a * b * 0.3).tan() + c.tan() * a,
            11 => (a * b).atan2(c + a) + c.atan2(-b) * a,
            12 => (a * b - c).exp() + (a * 0.1).exp2() * c + (b * c * 0.2).exp_m1(),
            13 => {
                (a * b + c).ln()
                    + c.log(3.0) * a
                    + b.log2() * c
                    + (a * c).log10()
                    + (b * 0.5).ln_1p() * a
            }
            14 => (a - b).abs() * c + (b - a).abs() * a * b + (c * a).abs(),
            15 => a.mul_add(b, c) * c + b.mul_add(a * c, a),
            16 => {
                (a * b).cbrt()
                    + (a * 0.3 * c).asin() * b
                    + (b * 0.2 * c).acos() * a
                    + (a * c).atan()
            }
            17 => (a * b * 0.5).sinh() + (b * c * 0.5).cosh() * a + (a * c * 0.5).tanh() * b,
            18 => (a * b).asinh() + (b * c + 1.5).acosh() * a + (a * c * 0.4).atanh() * b,
            // j2's formula cancels ~x⁵/15 out of O(1) terms for small x, and the two types divide
            // in different orders: its argument is kept away from 0 so that 1e-13 tests the rules
            19 => (a * b).sph_j0() + (b * c).sph_j1() * a + (a * c + 1.0).sph_j2() * b,
            20 => a.powd(b * c) + (a * b).powd(c - 0.5) * c,
            21 => {
                let mut v = a;
                v += b * c;
                v -= a * 0.5;
                v *= b + c;
                v /= a + 2.0;
                v += 1.5;
                v -= 0.25;
                v *= 3.0;
                v /= 7.0;
                v
            }
            22 => {
                [a, b, c, a * b].iter().copied().sum::<D>()
                    * [a, b + 1.0, c].iter().copied().product::<D>()
            }
            23 => a.signum() * b * c + c.abs_sub(&a) * b + (-c).signum() * a * a,
            24 => {
                // branches on comparisons of the real part, as the model code does
                let m = if a * b > c { a * b } else { c };
                let n = if b < 0.5 { b } else { a };
                m * n + if c == 0.6 { a } else { b * c }
            }
            _ => unreachable!(),
        }
    }

    const CASES: usize = 25;

    #[test]
    fn every_case_matches_hyper_dual() {
        for x in [[0.7, 1.3, 0.6], [1.1, 0.45, 0.8], [0.35, 0.9, 1.7]] {
            for k in 0..CASES {
                check::<3, 6>(
                    &format!("case {k} at {x:?}"),
                    &x,
                    1e-13,
                    |v| case(k, v),
                    |v| case(k, v),
                );
            }
        }
    }

    #[test]
    fn six_lanes_match_hyper_dual() {
        fn six<D: Scalar>(v: &[D]) -> D {
            let mut s = D::c(0.0);
            for i in 0..6 {
                let (si, ci) = (v[i] * v[(i + 1) % 6]).sin_cos();
                s += si * v[(i + 2) % 6] + ci / (v[(i + 3) % 6] * v[(i + 3) % 6] + 1.0);
            }
            s.sqrt() * v[0] + (v[1] * v[4]).exp()
        }
        check::<6, 21>("six lanes", &[0.3, -0.7, 1.1, 0.5, -0.2, 0.9], 1e-13, six, six);
    }

    #[test]
    #[allow(clippy::op_ref)]
    fn f64_on_either_side() {
        type D = Dual2Sym<3, 6>;
        let x: Vec<D> =
            [0.7, 1.3, 0.6].iter().enumerate().map(|(i, &v)| D::variable(v, i)).collect();
        let y = x[0] * x[1] + x[2].sin();
        let same = |p: D, q: D| p.re == q.re && p.g == q.g && p.h == q.h;
        assert!(same(2.5 + y, y + 2.5));
        assert!(same(2.5 - y, -y + 2.5));
        assert!(same(2.5 * y, y * 2.5));
        assert!(same(y.scale(&2.5), y * 2.5));
        let q = 2.5 / y;
        let r = D::from_re(2.5) / y;
        assert!((q.re - r.re).abs() <= 1e-15 * r.re.abs());
        for k in 0..6 {
            assert!((q.h[k] - r.h[k]).abs() <= 1e-13 * r.h[k].abs().max(1e-3));
        }
        // the reference forms agree with the value forms
        assert!(
            same(&y + &x[0], y + x[0]) && same(&y * x[1], y * x[1]) && same(y / &x[2], y / x[2])
        );
    }

    /// HyperDual64's `%` panics (num-dual leaves it unimplemented), so the remainder is checked
    /// against its definition a − b·trunc(a/b), the integer part a constant.
    #[test]
    fn remainder() {
        type D = Dual2Sym<3, 6>;
        let x: Vec<D> =
            [0.7, 1.3, 0.6].iter().enumerate().map(|(i, &v)| D::variable(v, i)).collect();
        let (a, b) = (x[0] * x[1] * 3.0, x[2] + 0.1);
        let r = a % b;
        let q = (a.re / b.re).trunc();
        assert!(q >= 1.0);
        let want = a - b * q;
        assert_eq!(r.re, a.re % b.re);
        assert!((r.re - want.re).abs() < 1e-15);
        assert_eq!((r.g, r.h), (want.g, want.h));
        let r = a % 0.3;
        assert_eq!((r.re, r.g, r.h), (a.re % 0.3, a.g, a.h));
        let mut m = a;
        m %= b;
        assert_eq!((m.re, m.g, m.h), ((a % b).re, (a % b).g, (a % b).h));
        // a quotient that rounds up to an integer: 1.0 % 0.1 = 0.0999… is the branch of q = 9
        let (a, b) = (D::variable(1.0, 0), D::variable(0.1, 1));
        let r = a % b;
        assert_eq!(r.re, 1.0 % 0.1);
        assert_eq!(r.g, [1.0, -9.0, 0.0]);
    }

    /// A number of two lanes placed on lanes 3 and 4 of six: its derivatives move with it, the
    /// other lanes stay zero, and it then combines with a number of the other lanes as if
    /// computed over all six from the start.
    #[test]
    fn embedding_moves_the_lanes() {
        let f = |a: Dual2Sym<6, 21>, b: Dual2Sym<6, 21>| (a * b).sin() + a * a * 0.5;
        let (x, y, z) = (0.7, -0.4, 1.3);
        let local = {
            let (a, b) = (Dual2Sym::<2, 3>::variable(x, 0), Dual2Sym::<2, 3>::variable(y, 1));
            (a * b).sin() + a * a * 0.5
        };
        let placed: Dual2Sym<6, 21> = local.embed(3, 2);
        let direct = f(Dual2Sym::variable(x, 3), Dual2Sym::variable(y, 4));
        assert_eq!((placed.re, placed.g, placed.h), (direct.re, direct.g, direct.h));
        assert_eq!(placed.g[..3], [0.0; 3]);
        let other = Dual2Sym::<6, 21>::variable(z, 0).cos();
        let (p, d) = (placed * other, direct * other);
        assert_eq!((p.re, p.g, p.h), (d.re, d.g, d.h));
        assert_ne!(p.hess(0, 3), 0.0);
    }

    #[test]
    fn layout_and_accessors() {
        type D = Dual2Sym<4, 10>;
        let mut k = 0;
        for i in 0..4 {
            for j in i..4 {
                assert_eq!(packed_index(4, i, j), k);
                k += 1;
            }
        }
        let x = D::variable(2.0, 1);
        let y = D::variable(3.0, 3);
        let p = x * y * x;
        assert_eq!(p.re, 12.0);
        assert_eq!(p.g, [0.0, 12.0, 0.0, 4.0]);
        assert_eq!(p.hess(1, 1), 6.0);
        assert_eq!(p.hess(1, 3), 4.0);
        assert_eq!(p.hess(3, 1), 4.0);
        assert_eq!(p.hessian()[3][1], 4.0);
        assert_eq!(p.hess(0, 0), 0.0);
        assert_eq!(<D as Num>::from_str_radix("1.5", 10).ok().map(|v| v.re), Some(1.5));
        assert!(<D as Num>::from_str_radix("x", 10).is_err());
        assert_eq!(D::from_f64(0.25).map(|v| v.re), Some(0.25));
        assert_eq!(D::from_i32(-3).map(|v| v.re), Some(-3.0));
        assert!(format!("{p}").starts_with("12 + "));
    }
}
