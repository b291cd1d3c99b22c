//! Forward dynamics of a [`SerialChain`](super::SerialChain) in link
//! coordinates: the same equations as the world-frame passes of
//! `serial_chain.rs` (recursive Newton-Euler for the bias, the
//! composite-rigid-body algorithm for `H`; Featherstone, *Rigid Body
//! Dynamics Algorithms*, 2008, sections 5.3 and 6.2), each body's
//! quantities in its own frame, so that the inertias are constants and the
//! transforms between neighbours have the few non-zeros of the
//! Denavit-Hartenberg structure.
//!
//! # Body frames
//!
//! Body `i` has the frame `B_i`: the origin of DH frame `i - 1`, its axes
//! turned by `theta_i` about `z_{i-1}`. Joint `i`'s axis is then `B_i`'s
//! `z` axis through its origin, the unit twist `s = (e_z, 0)`, and DH frame
//! `i` is `B_i Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)`, fixed in `B_i`:
//! link `i`'s centre of mass `(a_i, 0, d_i) + Rot_x(alpha_i) r_i` and its
//! spatial inertia at `B_i`'s origin are computed once ([`BodyFrame::new`]).
//! From `B_{i-1}` to `B_i` the origin moves by `t = (a_{i-1}, 0, d_{i-1})`
//! (in `B_{i-1}`) and the axes turn by `E = Rot_x(alpha_{i-1}) Rot_z(theta_i)`
//! (`alpha_0 = a_0 = d_0 = 0`: `B_0` is the base frame). A motion `(w, v)`
//! and a force `(n, f)` transform as (Featherstone 2008, section 2.8)
//!
//! ```text
//! parent to child:  w_i = E^T w,       v_i = E^T (v + w x t)
//! child to parent:  f   = E f_i,       n   = E n_i + t x f
//! ```
//!
//! and an inertia `(m, h, I_O)` moves to the parent as (the parallel-axis
//! theorem written with the first moment; `y = E h`)
//!
//! ```text
//! h' = y + m t,   I_O' = E I_O E^T + m (|t|^2 1 - t t^T) + 2 (y . t) 1 - (y t^T + t y^T)
//! ```
//!
//! # Passes
//!
//! Forward, with the base accelerating at `a_0 = (0, -g)` (gravity):
//! `v_i = X_i v_{i-1} + s q'_i`, `a_i = X_i a_{i-1} + v_i x s q'_i`,
//! `f_i = I_i a_i + v_i x* I_i v_i`. Backward: `F_i = f_i + X_{i+1}^T F_{i+1}`,
//! the bias `C q' + G + Fv q'` is `F_i . s + Fv_i q'_i`, and the composite
//! `I^c_i = I_i + X_{i+1}^T I^c_{i+1}` gives `H_ii = (I^c_i s) . s +
//! armature_i` and `H_ij = (X^T ... I^c_i s) . s` for `j < i`, the force
//! `I^c_i s` carried down to body `j`. Then `H q'' = tau - bias` by
//! Cholesky. `N` `sin_cos` calls, `O(N^2)` arithmetic (the `H` entries),
//! no data-dependent branches.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::Link;
use crate::spatial::{RigidInertia, Spatial};
use crate::Real;

/// What is fixed about body `i`: the parent part of the transform from
/// `B_{i-1}` (`alpha_{i-1}`, `a_{i-1}`, `d_{i-1}`) and link `i`'s inertia in
/// `B_i` (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub(super) struct BodyFrame<T: Real> {
    /// `(sin alpha_{i-1}, cos alpha_{i-1})`.
    twist: (T, T),
    /// `a_{i-1}`, along the parent's `x`.
    a: T,
    /// `d_{i-1}`, along the parent's `z`.
    d: T,
    /// Link `i`'s mass.
    mass: T,
    /// Its first moment in `B_i`.
    h: Vector3<T>,
    /// Its rotational inertia about `B_i`'s origin, `[xx, yy, zz, xy, yz, xz]`.
    rot: [T; 6],
}

impl<T: Real> BodyFrame<T> {
    /// Body `i`'s constants from its link and the previous one (`None` for
    /// the first body, whose parent is the base).
    pub(super) fn new(link: &Link<T>, parent: Option<&Link<T>>) -> Self {
        let zero = T::zero();
        let (twist, a, d) = parent.map_or(((zero, T::one()), zero, zero), |p| {
            (p.alpha.sin_cos_r(), p.a, p.d)
        });
        let rx = axis_x(link.alpha.sin_cos_r());
        let c = Vector3::new(link.a, zero, link.d) + rx * Vector3::from(link.com);
        let i_c = rx * link.inertia_matrix() * rx.transpose();
        let body = RigidInertia::from_body(link.mass, c, i_c);
        let r = &body.rot;
        Self {
            twist,
            a,
            d,
            mass: body.mass,
            h: body.h,
            rot: [r.m11, r.m22, r.m33, r.m12, r.m23, r.m13],
        }
    }

    /// Link `i`'s spatial inertia in `B_i`.
    #[inline]
    fn inertia(&self) -> RigidInertia<T> {
        RigidInertia {
            mass: self.mass,
            h: self.h,
            rot: symmetric(self.rot),
        }
    }
}

/// `Rot_x` with `(sin, cos)` of its angle.
fn axis_x<T: Real>((s, c): (T, T)) -> Matrix3<T> {
    let (zero, one) = (T::zero(), T::one());
    #[rustfmt::skip]
    let r = Matrix3::new(
        one, zero, zero,
        zero, c, -s,
        zero, s, c,
    );
    r
}

/// The symmetric matrix of `[xx, yy, zz, xy, yz, xz]`.
#[inline]
fn symmetric<T: Real>([xx, yy, zz, xy, yz, xz]: [T; 6]) -> Matrix3<T> {
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// The transform from `B_{i-1}` to `B_i` at one `theta_i`.
#[derive(Debug, Clone, Copy)]
struct Joint<T: Real> {
    /// `(sin alpha_{i-1}, cos alpha_{i-1})`.
    twist: (T, T),
    /// `(sin theta_i, cos theta_i)`.
    angle: (T, T),
    a: T,
    d: T,
}

impl<T: Real> Joint<T> {
    /// `E^T x = Rot_z(theta)^T Rot_x(alpha)^T x`.
    #[inline]
    fn in_child(&self, x: &Vector3<T>) -> Vector3<T> {
        let ((sa, ca), (s, c)) = (self.twist, self.angle);
        let y1 = ca * x.y + sa * x.z;
        Vector3::new(c * x.x + s * y1, c * y1 - s * x.x, ca * x.z - sa * x.y)
    }

    /// `E x = Rot_x(alpha) Rot_z(theta) x`.
    #[inline]
    fn in_parent(&self, x: &Vector3<T>) -> Vector3<T> {
        let ((sa, ca), (s, c)) = (self.twist, self.angle);
        let y1 = s * x.x + c * x.y;
        Vector3::new(c * x.x - s * x.y, ca * y1 - sa * x.z, sa * y1 + ca * x.z)
    }

    /// A motion of `B_{i-1}` in `B_i`: `(E^T w, E^T (v + w x t))`.
    #[inline]
    fn motion(&self, m: &Spatial<T>) -> Spatial<T> {
        let (w, v) = (&m.ang, &m.lin);
        // w x t with t = (a, 0, d).
        let v_t = Vector3::new(
            v.x + w.y * self.d,
            v.y + w.z * self.a - w.x * self.d,
            v.z - w.y * self.a,
        );
        Spatial::new(self.in_child(w), self.in_child(&v_t))
    }

    /// A force on body `i` in `B_{i-1}`: `(E n + t x E f, E f)`.
    #[inline]
    fn force(&self, f: &Spatial<T>) -> Spatial<T> {
        let lin = self.in_parent(&f.lin);
        let n = self.in_parent(&f.ang);
        // t x f with t = (a, 0, d).
        let ang = Vector3::new(
            n.x - self.d * lin.y,
            n.y + self.d * lin.x - self.a * lin.z,
            n.z + self.a * lin.y,
        );
        Spatial::new(ang, lin)
    }

    /// The `z` component of [`Self::force`]'s moment alone,
    /// `(E n)_z + a (E f)_y`.
    #[inline]
    fn moment_z(&self, f: &Spatial<T>) -> T {
        let ((sa, ca), (s, c)) = (self.twist, self.angle);
        let (n, l) = (&f.ang, &f.lin);
        let e_n_z = sa * (s * n.x + c * n.y) + ca * n.z;
        let e_f_y = ca * (s * l.x + c * l.y) - sa * l.z;
        e_n_z + self.a * e_f_y
    }

    /// An inertia in `B_i` moved to `B_{i-1}` (module docs).
    #[inline]
    fn inertia(&self, b: &RigidInertia<T>) -> RigidInertia<T> {
        let ((sa, ca), (s, c)) = (self.twist, self.angle);
        let r = &b.rot;
        // Rot_z(theta) I Rot_z^T.
        let mean = (r.m11 + r.m22) * T::c(0.5);
        let diff = (r.m11 - r.m22) * T::c(0.5);
        let (c2, s2) = (c * c - s * s, T::c(2.0) * s * c);
        let xx = mean + c2 * diff - s2 * r.m12;
        let yy = mean + mean - xx;
        let xy = s2 * diff + c2 * r.m12;
        let xz = c * r.m13 - s * r.m23;
        let yz = s * r.m13 + c * r.m23;
        let zz = r.m33;
        // Rot_x(alpha) (.) Rot_x^T.
        let mean = (yy + zz) * T::c(0.5);
        let diff = (yy - zz) * T::c(0.5);
        let (c2, s2) = (ca * ca - sa * sa, T::c(2.0) * sa * ca);
        let yy2 = mean + c2 * diff - s2 * yz;
        let zz2 = mean + mean - yy2;
        let yz2 = s2 * diff + c2 * yz;
        let xy2 = ca * xy - sa * xz;
        let xz2 = sa * xy + ca * xz;
        // Shift to the parent's origin by t = (a, 0, d).
        let y = self.in_parent(&b.h);
        let m = b.mass;
        let (a, d) = (self.a, self.d);
        let (ma, md) = (m * a, m * d);
        // m (|t|^2 1 - t t^T) + 2 (y . t) 1 - (y t^T + t y^T).
        let yt2 = T::c(2.0) * (y.x * a + y.z * d);
        let xx_t = md * d + yt2 - T::c(2.0) * y.x * a;
        let yy_t = ma * a + md * d + yt2;
        let zz_t = ma * a + yt2 - T::c(2.0) * y.z * d;
        let xy_t = -(y.y * a);
        let yz_t = -(y.y * d);
        let xz_t = -(ma * d) - (y.x * d + y.z * a);
        RigidInertia {
            mass: m,
            h: y + Vector3::new(ma, T::zero(), md),
            rot: symmetric([
                xx + xx_t,
                yy2 + yy_t,
                zz2 + zz_t,
                xy2 + xy_t,
                yz2 + yz_t,
                xz2 + xz_t,
            ]),
        }
    }
}

/// `v x (s q')` for `s = (e_z, 0)`: `((w_y, -w_x, 0), (v_y, -v_x, 0)) q'`.
#[inline]
fn cross_axis<T: Real>(m: &Spatial<T>, dq: T) -> Spatial<T> {
    let zero = T::zero();
    Spatial::new(
        Vector3::new(m.ang.y * dq, -m.ang.x * dq, zero),
        Vector3::new(m.lin.y * dq, -m.lin.x * dq, zero),
    )
}

/// `I s` for `s = (e_z, 0)`: `(I_O e_z, -h x e_z) = (I_O e_z, (-h_y, h_x, 0))`.
#[inline]
fn inertia_axis<T: Real>(b: &RigidInertia<T>) -> Spatial<T> {
    Spatial::new(
        Vector3::new(b.rot.m13, b.rot.m23, b.rot.m33),
        Vector3::new(-b.h.y, b.h.x, T::zero()),
    )
}

/// The forward Newton-Euler pass (module docs): the joints' transforms and
/// the body forces `f_i = I_i a_i + v_i x* I_i v_i` in `B_i`, with
/// `a_i = X_i a_{i-1} + s q''_i + v_i x s q'_i` from `a_0 = (0, -g)`,
/// written into `joints` and `forces`.
#[inline(always)]
fn forward<T: Real, const N: usize>(
    links: &[Link<T>; N],
    frames: &[BodyFrame<T>; N],
    gravity: &Vector3<T>,
    (q, dq, ddq): (&SVector<T, N>, &SVector<T, N>, &SVector<T, N>),
    joints: &mut [Joint<T>; N],
    forces: &mut [Spatial<T>; N],
) {
    let mut v = Spatial::zeros();
    let mut a = Spatial::new(Vector3::zeros(), -gravity);
    for (i, ((((joint, f), frame), link), ((&qi, &dqi), &ddqi))) in joints
        .iter_mut()
        .zip(forces.iter_mut())
        .zip(frames)
        .zip(links)
        .zip(q.as_slice().iter().zip(dq.as_slice()).zip(ddq.as_slice()))
        .enumerate()
    {
        *joint = Joint {
            twist: frame.twist,
            angle: (qi + link.offset).sin_cos_r(),
            a: frame.a,
            d: frame.d,
        };
        if i == 0 {
            // The base is at rest (v_0 = 0, no velocity product) and B_1
            // shares its origin (t = 0): only gravity's linear part turns.
            a = Spatial::new(Vector3::zeros(), joint.in_child(&a.lin));
        } else {
            v = joint.motion(&v);
            a = joint.motion(&a) + cross_axis(&v, dqi);
        }
        a.ang.z += ddqi;
        v.ang.z += dqi;
        let inertia = frame.inertia();
        let momentum = inertia.apply(&v);
        *f = inertia.apply(&a) + v.cross_force(&momentum);
    }
}

/// A joint before [`forward`] sets it.
fn unset_joints<T: Real, const N: usize>() -> [Joint<T>; N] {
    let zero = T::zero();
    [Joint {
        twist: (zero, zero),
        angle: (zero, zero),
        a: zero,
        d: zero,
    }; N]
}

/// Inverse dynamics `H q'' + C q' + G + Fv q'` by the recursive
/// Newton-Euler algorithm (module docs): the forward pass, then
/// `tau_i = F_i . s + armature_i q''_i + Fv_i q'_i` with
/// `F_i = f_i + X_{i+1}^T F_{i+1}`.
pub(super) fn inverse_dynamics<T: Real, const N: usize>(
    links: &[Link<T>; N],
    frames: &[BodyFrame<T>; N],
    gravity: &Vector3<T>,
    q: &SVector<T, N>,
    dq: &SVector<T, N>,
    ddq: &SVector<T, N>,
) -> SVector<T, N> {
    let (mut joints, mut forces) = (unset_joints(), [Spatial::zeros(); N]);
    forward(
        links,
        frames,
        gravity,
        (q, dq, ddq),
        &mut joints,
        &mut forces,
    );
    let mut tau = SVector::<T, N>::zeros();
    let mut force = Spatial::zeros();
    for i in (0..N).rev() {
        force += forces[i];
        tau[i] = force.ang.z + links[i].armature * ddq[i] + links[i].viscous * dq[i];
        if i > 0 {
            force = joints[i].force(&force);
        }
    }
    tau
}

/// Forward dynamics `q''` (module docs): `None` if `H` is not positive
/// definite (a non-finite state). `frames` are [`BodyFrame::new`] of
/// `links`; `gravity` is in the base frame.
pub(super) fn acceleration<T: Real, const N: usize>(
    links: &[Link<T>; N],
    frames: &[BodyFrame<T>; N],
    gravity: &Vector3<T>,
    q: &SVector<T, N>,
    dq: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> Option<SVector<T, N>> {
    // The bias: the forward pass at q'' = 0.
    let (mut joints, mut forces) = (unset_joints(), [Spatial::zeros(); N]);
    let zero = SVector::zeros();
    forward(
        links,
        frames,
        gravity,
        (q, dq, &zero),
        &mut joints,
        &mut forces,
    );
    // Backward: the bias F_i . s + Fv_i q'_i and, from the composites,
    // the lower triangle of H (all that the Cholesky factorisation reads).
    let mut h = SMatrix::<T, N, N>::zeros();
    let mut rhs = *tau;
    let mut force = Spatial::zeros();
    let mut composite = RigidInertia::zeros();
    for i in (0..N).rev() {
        force += forces[i];
        composite += frames[i].inertia();
        rhs[i] -= force.ang.z + links[i].viscous * dq[i];
        h[(i, i)] = composite.rot.m33 + links[i].armature;
        // I^c_i s carried down to bodies i - 1, ..., 1, then the last
        // entry (body 0's) from the moment's z alone.
        let mut column = inertia_axis(&composite);
        for j in (1..i).rev() {
            column = joints[j + 1].force(&column);
            h[(i, j)] = column.ang.z;
        }
        if i > 0 {
            h[(i, 0)] = joints[1].moment_z(&column);
        }
        if i > 0 {
            force = joints[i].force(&force);
            composite = joints[i].inertia(&composite);
        }
    }
    h.cholesky().map(|ch| ch.solve(&rhs))
}
