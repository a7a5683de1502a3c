//! The number type the model algorithms are generic over: `f64`, or a forward-mode dual number
//! (`num_dual::Dual64`) when an exact derivative is wanted (θ̈ along the motion, the Coriolis
//! terms of the inverse dynamics, the SQP's Jacobians).

use num_dual::DualNum;

/// `f64` or a dual number over `f64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {
    /// The constant `x`.
    #[inline]
    fn c(x: f64) -> Self {
        Self::from(x)
    }
    /// The real part.
    #[inline]
    fn val(&self) -> f64 {
        self.re()
    }
}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// 2-D cross product a × b (z component).
#[inline]
pub fn cross<D: Scalar>(a: [D; 2], b: [D; 2]) -> D {
    a[0] * b[1] - a[1] * b[0]
}

/// ẑ × a, the in-plane rotation of `a` by +90°.
#[inline]
pub fn perp<D: Scalar>(a: [D; 2]) -> [D; 2] {
    [-a[1], a[0]]
}

/// Lifts f64 values into `D` (zero derivative).
pub fn lift<D: Scalar>(x: &[f64]) -> Vec<D> {
    x.iter().map(|&v| D::c(v)).collect()
}

/// Real parts.
pub fn values<D: Scalar>(x: &[D]) -> Vec<f64> {
    x.iter().map(|v| v.val()).collect()
}
