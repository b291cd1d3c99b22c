//! The arm's joint state, shared by the plant ([`crate::plant`]) and the
//! effects that act on or measure it ([`crate::effects`]).

use nalgebra::Vector2;

/// Joint state `(q, q')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// Positions (rad).
    pub q: Vector2<f64>,
    /// Velocities (rad/s).
    pub dq: Vector2<f64>,
}
