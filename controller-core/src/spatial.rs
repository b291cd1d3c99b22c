//! Spatial (6-D) vectors and rigid-body inertias for [`crate::serial_chain`],
//! in Plücker coordinates at the world origin, angular part first
//! (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2).
//!
//! A motion (twist) is `m = (w, v)`: angular velocity `w` and the velocity
//! `v` of the body point at the world origin; a force (wrench) is
//! `f = (n, f)`: moment `n` about the origin and force `f`. Their pairing is
//! `m . f = w . n + v . f` (power). The two cross products are
//!
//! ```text
//! m x  m' = (w x w',  w x v' + v x w')       (motion)
//! m x* f  = (w x n + v x f,  w x f)          (force)
//! ```
//!
//! A rigid body of mass `m`, first moment `h = m c` (centre of mass `c`) and
//! rotational inertia `I_O` about the origin has the spatial inertia
//! `I = [[I_O, h^], [-h^, m 1]]` (`h^` the cross-product matrix of `h`), so
//! `I (w, v) = (I_O w + h x v, m v - h x w)`.

use core::ops::{Add, AddAssign, Mul, Sub};

use nalgebra::{Matrix3, Vector3};

use crate::Real;

/// A spatial motion or force vector (angular part first).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spatial<T: Real> {
    /// Angular part: `w` of a motion, the moment `n` of a force.
    pub ang: Vector3<T>,
    /// Linear part: `v` of a motion, the force `f` of a force.
    pub lin: Vector3<T>,
}

impl<T: Real> Spatial<T> {
    /// `(ang, lin)`.
    #[inline]
    pub fn new(ang: Vector3<T>, lin: Vector3<T>) -> Self {
        Self { ang, lin }
    }

    /// The zero vector.
    #[inline]
    pub fn zeros() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// The pairing `m . f` of a motion and a force.
    #[inline]
    pub fn dot(&self, other: &Self) -> T {
        self.ang.dot(&other.ang) + self.lin.dot(&other.lin)
    }

    /// `self x m` for a motion `self` and a motion `m`.
    #[inline]
    pub fn cross_motion(&self, m: &Self) -> Self {
        Self::new(
            self.ang.cross(&m.ang),
            self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        )
    }

    /// `self x* f` for a motion `self` and a force `f`.
    #[inline]
    pub fn cross_force(&self, f: &Self) -> Self {
        Self::new(
            self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            self.ang.cross(&f.lin),
        )
    }
}

impl<T: Real> Add for Spatial<T> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.ang + o.ang, self.lin + o.lin)
    }
}

impl<T: Real> AddAssign for Spatial<T> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

impl<T: Real> Sub for Spatial<T> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.ang - o.ang, self.lin - o.lin)
    }
}

impl<T: Real> Mul<T> for Spatial<T> {
    type Output = Self;
    #[inline]
    fn mul(self, k: T) -> Self {
        Self::new(self.ang * k, self.lin * k)
    }
}

/// A spatial rigid-body inertia at the world origin (10 numbers instead of
/// the 6x6 matrix); sums of them are the composite inertias of the CRBA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidInertia<T: Real> {
    /// Mass `m`.
    pub mass: T,
    /// First moment `h = m c`.
    pub h: Vector3<T>,
    /// Rotational inertia about the origin, `I_c + m (|c|^2 1 - c c^T)`.
    pub rot: Matrix3<T>,
}

impl<T: Real> RigidInertia<T> {
    /// No body.
    #[inline]
    pub fn zeros() -> Self {
        Self {
            mass: T::zero(),
            h: Vector3::zeros(),
            rot: Matrix3::zeros(),
        }
    }

    /// A body of mass `mass` with its centre of mass at `c` and rotational
    /// inertia `i_c` about the centre of mass (both in world coordinates),
    /// moved to the origin by the parallel-axis theorem.
    #[inline]
    pub fn from_body(mass: T, c: Vector3<T>, i_c: Matrix3<T>) -> Self {
        let h = c * mass;
        Self {
            mass,
            h,
            rot: i_c + Matrix3::from_diagonal_element(c.dot(&h)) - h * c.transpose(),
        }
    }

    /// `I m` for a motion `m`: the momentum of the body moving with `m`.
    #[inline]
    pub fn apply(&self, m: &Spatial<T>) -> Spatial<T> {
        Spatial::new(
            self.rot * m.ang + self.h.cross(&m.lin),
            m.lin * self.mass - self.h.cross(&m.ang),
        )
    }

    /// The rate `I' = (v x*) I - I (v x)` of the inertia of a body moving
    /// with the twist `v = (w, v_O)` (Featherstone, ch. 2). It has the
    /// structure of an inertia with zero mass:
    ///
    /// ```text
    /// h'   = m v_O + w x h
    /// I_O' = w^ I_O - I_O w^ - (v_O^ h^ + h^ v_O^)
    ///      = Y + Y^T - (h v_O^T + v_O h^T) + 2 (v_O . h) 1,    Y = w^ I_O
    /// ```
    ///
    /// (with `a^ b^ = b a^T - (a . b) 1`).
    pub fn rate(&self, v: &Spatial<T>) -> Self {
        let (w, vo, h) = (&v.ang, &v.lin, &self.h);
        let y = w.cross_matrix() * self.rot;
        let hv = h * vo.transpose();
        let two = T::c(2.0);
        Self {
            mass: T::zero(),
            h: vo * self.mass + w.cross(h),
            rot: y + y.transpose() - hv - hv.transpose()
                + Matrix3::from_diagonal_element(two * vo.dot(h)),
        }
    }
}

impl<T: Real> AddAssign for RigidInertia<T> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.mass += o.mass;
        self.h += o.h;
        self.rot += o.rot;
    }
}
