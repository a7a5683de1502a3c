//! The task-space reference of eqs. (10)–(11): one quintic per end-effector coordinate with
//! given end positions and velocities and zero end accelerations (docs/model.md §5).
//!
//! x(t) = x_I + T [a s + b s³ + c s⁴ + d s⁵],  s = t/T, v = (x_F − x_I)/T,
//! a = ẋ_I, b = 10v − (6ẋ_I + 4ẋ_F), c = −15v + (8ẋ_I + 7ẋ_F), d = 6v − (3ẋ_I + 3ẋ_F);
//! ẋ(t) = a + 3b s² + 4c s³ + 5d s⁴ (eq. 11), ẍ(t) = (6b s + 12c s² + 20d s³)/T.

use crate::model::Scalar;

/// One coordinate's reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Quintic {
    pub x_i: f64,
    pub horizon: f64,
    a: f64,
    b: f64,
    c: f64,
    d: f64,
}

impl Quintic {
    /// From x_I, x_F, ẋ_I, ẋ_F and the horizon T.
    pub fn new(x_i: f64, x_f: f64, v_i: f64, v_f: f64, horizon: f64) -> Quintic {
        let v = (x_f - x_i) / horizon;
        Quintic {
            x_i,
            horizon,
            a: v_i,
            b: 10.0 * v - (6.0 * v_i + 4.0 * v_f),
            c: -15.0 * v + (8.0 * v_i + 7.0 * v_f),
            d: 6.0 * v - (3.0 * v_i + 3.0 * v_f),
        }
    }

    /// x(t), eq. (10).
    pub fn position<D: Scalar>(&self, t: D) -> D {
        let s = t / self.horizon;
        let s3 = s * s * s;
        (s * self.a + s3 * self.b + s3 * s * self.c + s3 * s * s * self.d) * self.horizon + self.x_i
    }

    /// ẋ(t), eq. (11).
    pub fn velocity<D: Scalar>(&self, t: D) -> D {
        let s = t / self.horizon;
        let s2 = s * s;
        s2 * (s2 * (5.0 * self.d) + s * (4.0 * self.c) + 3.0 * self.b) + self.a
    }

    /// ẍ(t).
    pub fn acceleration<D: Scalar>(&self, t: D) -> D {
        let s = t / self.horizon;
        s * (s * (s * (20.0 * self.d) + 12.0 * self.c) + 6.0 * self.b) / self.horizon
    }
}
