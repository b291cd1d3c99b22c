//! The arm's joint state, shared by the plant ([`crate::plant`]) and the
//! effects that act on or measure it ([`crate::effects`]).

use nalgebra::SVector;

/// Joint state `(q, q')` of an arm with `N` joints (the paper's 2 by default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<const N: usize = 2> {
    /// Positions (rad).
    pub q: SVector<f64, N>,
    /// Velocities (rad/s).
    pub dq: SVector<f64, N>,
}
