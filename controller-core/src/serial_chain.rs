//! A serial chain of `N` revolute joints from a table of links: the
//! dynamics (1) of any serial arm (the PUMA 560 in [`mod@crate::puma560`]).
//!
//! # Kinematics: standard Denavit-Hartenberg
//!
//! Link `i` (`i = 1..N`) carries frame `i`; joint `i` turns about the `z`
//! axis of frame `i - 1` (frame 0 is the base, gravity given in it). The
//! transform from frame `i - 1` to frame `i` is, with `theta = q_i + offset_i`,
//!
//! ```text
//! A_i = Rot_z(theta) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)
//! ```
//!
//! (standard DH, as the Robotics Toolbox's `RevoluteDH`; Spong, Hutchinson
//! and Vidyasagar, *Robot Modeling and Control*, 2006, section 3.2). A link's
//! centre of mass `r_i` and its inertia tensor about the centre of mass are
//! given in frame `i`.
//!
//! # Dynamics
//!
//! All spatial quantities are in world coordinates at the base origin
//! (`spatial.rs`; Featherstone, *Rigid Body Dynamics Algorithms*, 2008,
//! ch. 2). With `s_i` the unit twist of joint `i` (axis
//! `z_{i-1}` through `p_{i-1}`: `s_i = (z, p x z)`), the body twists are
//! `v_i = v_{i-1} + s_i q'_i` and the axes move as `s'_i = v_{i-1} x s_i`.
//! With `I_i` the spatial inertia of link `i` and the composite inertia
//! `I^c_m = sum_{i >= m} I_i`:
//!
//! - **Inertia, composite-rigid-body algorithm** (Featherstone 2008,
//!   section 6.2): `H_jk = s_j . I^c_m s_k` with `m = max(j, k)`, plus the
//!   `armature` of joint `j` on the diagonal (a rotor's inertia reflected
//!   through its gear, `J_m G^2`).
//! - **Coriolis matrix, Christoffel-consistent** (Echeandia and Wensing,
//!   "Numerical methods to compute the Coriolis matrix and Christoffel
//!   symbols for rigid-body systems", J. Comput. Nonlinear Dyn. 16,
//!   2021): `C = sum_i J_i^T (I_i J'_i + B(I_i, v_i) J_i)` with
//!   `B(I, v) = ((v x*) I - I (v x) + (I v) xbar*) / 2`, where
//!   `(f xbar*) m = m x* f`. The first two terms are the rate of the
//!   body's inertia, `I'_i = (v_i x*) I_i - I_i (v_i x)`, itself an
//!   inertia (of zero mass); the third is linear in the momentum `I_i v_i`.
//!   So `B^c_m = sum_{i >= m} B(I_i, v_i) = (I^c'_m + P_m xbar*) / 2` with
//!   the composite rate `I^c'_m` and momentum `P_m = sum_{i >= m} I_i v_i`,
//!   and
//!
//!   ```text
//!   C_jk = s_j . (I^c_k s'_k + B^c_k s_k)                j <= k
//!   C_jk = (I^c_j s_j) . s'_k + (B^c_j^T s_j) . s_k      j >  k
//!   ```
//!
//!   This is the `C` of the Christoffel symbols of the first kind,
//!   `C_jk = sum_l (dH_jk/dq_l + dH_jl/dq_k - dH_kl/dq_j) q'_l / 2` (Spong
//!   et al., ch. 7), the one the Robotics Toolbox's `coriolis` returns and
//!   [`crate::Planar2Dof`]'s (36): `C q'` is the velocity term of (1) and
//!   `H' - 2C` is skew-symmetric (property P2), which the momentum
//!   observer ([`crate::eso`]) needs.
//! - **Gravity**: the recursive Newton-Euler algorithm (Featherstone 2008,
//!   section 5.3)
//!   at `q' = q'' = 0` with the base accelerating at `a_0 = (0, -g)`: every
//!   body has `a_i = a_0`, so `G_j = s_j . I^c_j a_0`, from the same
//!   composites.
//! - **`C q'` and `C^T q'` without `C`** ([`Manipulator::terms`], what the
//!   controllers use): the momentum is `p = H q'` with `p_j = s_j . P_j`,
//!   `P_j = sum_{i >= j} I_i v_i`. At `q'' = 0` its rate is
//!   `p' = (C + C^T) q'` (property P2: `H' = C + C^T`) and, term by term,
//!   `p'_j = s'_j . P_j + s_j . F_j` with `F_j = sum_{i >= j} f_i`,
//!   `f_i = (I_i v_i)' = I_i a_i + v_i x* I_i v_i` and
//!   `a_i = sum_{k <= i} s'_k q'_k`. The second part is the recursive
//!   Newton-Euler algorithm at `q'' = 0` without gravity, `C q'`; so
//!   `(C^T q')_j = s'_j . P_j`. Two passes and `O(N)` work (plus the
//!   entries of `H`), against the `O(N^2)` spatial products of `C`.
//! - **Forward and inverse dynamics** ([`Manipulator::acceleration`],
//!   [`Manipulator::inverse_dynamics`]): the same equations in link
//!   coordinates (`serial_chain/link_frames.rs`, what the simulator
//!   evaluates at every integration stage): the recursive Newton-Euler
//!   algorithm with gravity as the base's acceleration for
//!   `H q'' + C q' + G + Fv q'` (at `q'' = 0`: the bias), the
//!   composite-rigid-body algorithm for `H`, a Cholesky solve; each link's
//!   inertia a constant of its own frame. An evaluation independent of the
//!   world-frame composites above (`tests/serial_chain.rs` checks one
//!   against the other).
//!
//! Each evaluation is two or three passes over the links, `N` `sin_cos`
//! calls and `O(N^2)` arithmetic (`O(N)` but for `H` in
//! [`Manipulator::terms`]): loops of fixed length `N`, no data-dependent
//! branches outside `sin_cos`.

mod link;
mod link_frames;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::error::{check, ParamError};
use crate::model::{Dynamics, Manipulator, ModelTerms, Planar2Dof};

use crate::spatial::{RigidInertia, Spatial};
use crate::Real;
pub use link::Link;
use link::{LATER_LINK_NAMES, LINK_NAMES};
use link_frames::BodyFrame;

/// `R I R^T` for a symmetric `I`: `Y = R I`, then only the six distinct
/// entries of `Y R^T` (27 + 18 multiplications instead of 27 + 27).
fn rotate_symmetric<T: Real>(r: &Matrix3<T>, i: &Matrix3<T>) -> Matrix3<T> {
    let y = r * i;
    let e = |j: usize, k: usize| y.row(j).dot(&r.row(k));
    let (xx, yy, zz, xy, yz, xz) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(1, 2), e(0, 2));
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// A serial arm of `N` revolute joints from a link table (standard DH; see
/// the module docs for the equations).
///
/// ```
/// use controller_core::serial_chain::{Link, SerialChain};
/// use controller_core::Manipulator;
/// use nalgebra::Vector1;
/// // A pendulum: point mass 2 kg at 0.5 m, gravity along the base's x axis.
/// let link = Link { d: 0.0, a: 0.5, alpha: 0.0, offset: 0.0, mass: 2.0,
///     com: [0.0; 3], inertia: [0.0; 6], armature: 0.0, viscous: 0.1 };
/// let arm = SerialChain::new([link], [9.81, 0.0, 0.0], 0.5).unwrap();
/// let q = Vector1::new(0.3_f64);
/// let d = arm.dynamics(&q, &Vector1::zeros());
/// assert!((d.h[(0, 0)] - 0.5).abs() < 1e-15); // m a^2
/// assert!((d.g[0] - 2.0 * 9.81 * 0.5 * 0.3_f64.sin()).abs() < 1e-14);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SerialChain<T: Real, const N: usize> {
    links: [Link<T>; N],
    /// `(sin alpha_i, cos alpha_i)`, computed once.
    twist: [(T, T); N],
    /// The link-coordinate constants of [`Manipulator::acceleration`],
    /// computed once.
    frames: [BodyFrame<T>; N],
    gravity: Vector3<T>,
    inertia_lower_bound: T,
}

/// What the forward pass knows about one link.
#[derive(Debug, Clone, Copy)]
struct LinkState<T: Real> {
    /// The joint's unit twist `s_i`.
    s: Spatial<T>,
    /// Its rate `s'_i = v_{i-1} x s_i`.
    s_dot: Spatial<T>,
    /// The link's twist `v_i`.
    v: Spatial<T>,
    /// The link's spatial inertia.
    inertia: RigidInertia<T>,
}

impl<T: Real> LinkState<T> {
    fn zeros() -> Self {
        Self {
            s: Spatial::zeros(),
            s_dot: Spatial::zeros(),
            v: Spatial::zeros(),
            inertia: RigidInertia::zeros(),
        }
    }
}

/// What the backward pass leaves for joint `m`.
#[derive(Debug, Clone, Copy)]
struct Composite<T: Real> {
    /// `I^c_m s_m`.
    a: Spatial<T>,
    /// `I^c_m s'_m + B^c_m s_m`.
    g: Spatial<T>,
    /// `B^c_m^T s_m`.
    b: Spatial<T>,
}

impl<T: Real, const N: usize> SerialChain<T, N> {
    /// A chain from its links, the gravitational acceleration in the base
    /// frame (m/s^2; e.g. `[0, 0, -9.81]` for a base with `z` up) and a
    /// lower bound `mu > 0` on the eigenvalues of `H(q)` over all `q` (see
    /// [`Manipulator::inertia_lower_bound`]; [`Self::armature_bound`] is one
    /// when every joint has a rotor). The bound is the caller's statement:
    /// it cannot be checked here.
    pub fn new(
        links: [Link<T>; N],
        gravity: [T; 3],
        inertia_lower_bound: T,
    ) -> Result<Self, ParamError> {
        let chain = Self::new_unchecked(links, gravity, inertia_lower_bound);
        chain.validate()?;
        Ok(chain)
    }

    /// [`Self::new`] without the validation, for the crate's fixed tables
    /// (each validated by a test).
    pub(crate) fn new_unchecked(
        links: [Link<T>; N],
        gravity: [T; 3],
        inertia_lower_bound: T,
    ) -> Self {
        Self {
            links,
            twist: links.map(|l| l.alpha.sin_cos_r()),
            frames: core::array::from_fn(|i| {
                BodyFrame::new(&links[i], i.checked_sub(1).and_then(|p| links.get(p)))
            }),
            gravity: Vector3::from(gravity),
            inertia_lower_bound,
        }
    }

    /// The link table.
    pub fn links(&self) -> &[Link<T>; N] {
        &self.links
    }

    /// The gravitational acceleration in the base frame (m/s^2).
    pub fn gravity(&self) -> [T; 3] {
        self.gravity.into()
    }

    /// `min_j armature_j`: a lower bound on the eigenvalues of `H(q)` for
    /// every `q`, since `H = H_links(q) + diag(armature)` and `H_links` is
    /// positive semidefinite (a sum of `J_i^T I_i J_i`). Zero if a joint has
    /// no rotor.
    pub fn armature_bound(links: &[Link<T>; N]) -> T {
        links
            .iter()
            .map(|l| l.armature)
            .fold(T::max_value().unwrap_or(T::zero()), |m, x| m.min(x))
    }

    /// The same chain in another scalar type (rounded to nearest).
    pub fn cast<U: Real>(&self) -> SerialChain<U, N> {
        SerialChain::new_unchecked(
            self.links.map(|l| l.cast()),
            self.gravity.map(|x| U::c(x.to_f64())).into(),
            U::c(self.inertia_lower_bound.to_f64()),
        )
    }

    /// The forward pass: joint twists, link twists and inertias in world
    /// coordinates.
    fn kinematics(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> [LinkState<T>; N] {
        let mut out = [LinkState::zeros(); N];
        // Pose of frame i - 1 and twist of link i - 1.
        let mut r = Matrix3::<T>::identity();
        let mut p = Vector3::<T>::zeros();
        let mut v = Spatial::zeros();
        let zero = T::zero();
        for (((st, link), &(sa, ca)), (&qi, &dqi)) in out
            .iter_mut()
            .zip(&self.links)
            .zip(&self.twist)
            .zip(q.iter().zip(dq.iter()))
        {
            let z = Vector3::new(r.m13, r.m23, r.m33);
            let s = Spatial::new(z, p.cross(&z));
            let s_dot = v.cross_motion(&s);
            v += s * dqi;
            let (sn, cs) = (qi + link.offset).sin_cos_r();
            // A_i: origin p + R (a cos, a sin, d), axes R Rot_z Rot_x.
            p += r * Vector3::new(link.a * cs, link.a * sn, link.d);
            #[rustfmt::skip]
            let rot = Matrix3::new(
                cs, -sn * ca, sn * sa,
                sn, cs * ca, -cs * sa,
                zero, sa, ca,
            );
            r *= rot;
            let c = p + r * Vector3::from(link.com);
            let i_c = rotate_symmetric(&r, &link.inertia_matrix());
            *st = LinkState {
                s,
                s_dot,
                v,
                inertia: RigidInertia::from_body(link.mass, c, i_c),
            };
        }
        out
    }

    /// The base acceleration `a_0 = (0, -g)` that stands for gravity.
    fn base_acceleration(&self) -> Spatial<T> {
        Spatial::new(Vector3::zeros(), -self.gravity)
    }

    /// `H_jk = (I^c_j s_j) . s_k` for `k <= j`, mirrored (21 of the 36
    /// entries for `N = 6`), plus the armature on the diagonal; `axes[j]` is
    /// `I^c_j s_j`.
    fn inertia_matrix(&self, ks: &[LinkState<T>; N], axes: &[Spatial<T>; N]) -> SMatrix<T, N, N> {
        let mut h = SMatrix::<T, N, N>::zeros();
        for (j, ((aj, sj), link)) in axes.iter().zip(ks).zip(&self.links).enumerate() {
            for (k, sk) in ks.iter().take(j).enumerate() {
                let x = aj.dot(&sk.s);
                h[(j, k)] = x;
                h[(k, j)] = x;
            }
            h[(j, j)] = aj.dot(&sj.s) + link.armature;
        }
        h
    }

    /// `G_j = (I^c_j s_j) . a_0` (module docs); `axes[j]` is `I^c_j s_j`.
    fn gravity_torque(&self, axes: &[Spatial<T>; N]) -> SVector<T, N> {
        let a0 = self.base_acceleration();
        SVector::from(axes.map(|a| a.dot(&a0)))
    }

    /// The diagonal of `Fv`.
    fn viscous(&self) -> SVector<T, N> {
        SVector::from(self.links.map(|l| l.viscous))
    }
}

impl<T: Real> SerialChain<T, 2> {
    /// The paper's arm ([`Planar2Dof`], (35)-(37)) as a chain: two links in
    /// the base's x-y plane (`a_i = l_i`, `alpha_i = d_i = 0`), point masses
    /// at the link tips (the frame origins), gravity along the base's `+x`
    /// (the angles are measured from the downward vertical), and
    /// `Planar2Dof`'s inertia bound. Equal to `Planar2Dof` up to rounding
    /// (`tests/serial_chain.rs`).
    pub fn from_planar(arm: &Planar2Dof<T>) -> Result<Self, ParamError> {
        arm.validate()?;
        let link = |mass: T, a: T, viscous: T| Link {
            d: T::zero(),
            a,
            alpha: T::zero(),
            offset: T::zero(),
            mass,
            com: [T::zero(); 3],
            inertia: [T::zero(); 6],
            armature: T::zero(),
            viscous,
        };
        Self::new(
            [
                link(arm.m1, arm.l1, arm.fv[0]),
                link(arm.m2, arm.l2, arm.fv[1]),
            ],
            [arm.g, T::zero(), T::zero()],
            arm.inertia_lower_bound(),
        )
    }
}

impl<T: Real, const N: usize> Manipulator<T, N> for SerialChain<T, N> {
    /// `H` by the composite-rigid-body algorithm, the Christoffel `C`, and
    /// `G` from the same composites (module docs).
    fn dynamics(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> Dynamics<T, N> {
        let ks = self.kinematics(q, dq);
        let half = T::c(0.5);
        let mut inertia = RigidInertia::zeros();
        let mut rate = RigidInertia::zeros();
        let mut momentum = Spatial::zeros();
        let mut comp = [Composite {
            a: Spatial::zeros(),
            g: Spatial::zeros(),
            b: Spatial::zeros(),
        }; N];
        for (cm, st) in comp.iter_mut().zip(&ks).rev() {
            inertia += st.inertia;
            rate += st.inertia.rate(&st.v);
            momentum += st.inertia.apply(&st.v);
            // B^c = (I^c' + X) / 2: (v x*) I - I (v x) = I' is the
            // symmetric part (summed as the composite rate I^c'), and
            // X s = s x* sum_i I_i v_i the antisymmetric one.
            let sym = rate.apply(&st.s);
            let skew = st.s.cross_force(&momentum);
            *cm = Composite {
                a: inertia.apply(&st.s),
                g: inertia.apply(&st.s_dot) + (sym + skew) * half,
                b: (sym - skew) * half,
            };
        }
        let c = SMatrix::from_fn(|j, k| {
            if j <= k {
                ks[j].s.dot(&comp[k].g)
            } else {
                comp[j].a.dot(&ks[k].s_dot) + comp[j].b.dot(&ks[k].s)
            }
        });
        let axes = comp.map(|cm| cm.a);
        Dynamics {
            h: self.inertia_matrix(&ks, &axes),
            c,
            g: self.gravity_torque(&axes),
            fv: self.viscous(),
        }
    }

    /// `H` by the composite-rigid-body algorithm as in [`Self::dynamics`];
    /// `C q'` by the recursive Newton-Euler algorithm at `q'' = 0` without
    /// gravity and `C^T q'_j = s'_j . P_j` (module docs), without forming
    /// `C`: `O(N)` work besides the `N (N + 1) / 2` entries of `H`.
    fn terms(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> ModelTerms<T, N> {
        let ks = self.kinematics(q, dq);
        // Forward: each link's momentum I_i v_i and its rate at q'' = 0,
        // f_i = I_i a_i + v_i x* I_i v_i with a_i = sum_{k <= i} s'_k q'_k.
        let mut a = Spatial::zeros();
        let mut link_terms = [(Spatial::zeros(), Spatial::zeros()); N];
        for ((lt, st), &dqi) in link_terms.iter_mut().zip(&ks).zip(dq.iter()) {
            a += st.s_dot * dqi;
            let momentum = st.inertia.apply(&st.v);
            *lt = (momentum, st.inertia.apply(&a) + st.v.cross_force(&momentum));
        }
        // Backward: composites I^c_j, P_j = sum_{i >= j} I_i v_i and
        // F_j = sum_{i >= j} f_i; (C q')_j = s_j . F_j.
        let mut inertia = RigidInertia::zeros();
        let mut momentum = Spatial::zeros();
        let mut force = Spatial::zeros();
        let mut axes = [Spatial::zeros(); N];
        let zero = T::zero();
        let mut c_dq = [zero; N];
        let mut ct_dq = [zero; N];
        for ((((axis, c), ct), st), (p, f)) in axes
            .iter_mut()
            .zip(c_dq.iter_mut())
            .zip(ct_dq.iter_mut())
            .zip(&ks)
            .zip(&link_terms)
            .rev()
        {
            inertia += st.inertia;
            momentum += *p;
            force += *f;
            *axis = inertia.apply(&st.s);
            *c = st.s.dot(&force);
            *ct = st.s_dot.dot(&momentum);
        }
        ModelTerms {
            h: self.inertia_matrix(&ks, &axes),
            c_dq: SVector::from(c_dq),
            ct_dq: SVector::from(ct_dq),
            g: self.gravity_torque(&axes),
            fv: self.viscous(),
        }
    }

    /// Forward dynamics in link coordinates (`serial_chain/link_frames.rs`):
    /// the bias `C q' + G + Fv q'` by one recursive Newton-Euler pass at
    /// `q'' = 0` with gravity as the base's acceleration, `H` by the
    /// composite-rigid-body algorithm, and a Cholesky solve; each link's
    /// inertia a constant of its own frame and the transforms between
    /// neighbours with the Denavit-Hartenberg structure's few non-zeros.
    /// The same `q''` as [`Manipulator::terms`] (world frame) with a
    /// Cholesky solve up to rounding (`tests/serial_chain.rs`).
    fn acceleration(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> Option<SVector<T, N>> {
        link_frames::acceleration(&self.links, &self.frames, &self.gravity, q, dq, tau)
    }

    /// The recursive Newton-Euler algorithm in link coordinates
    /// (`serial_chain/link_frames.rs`), independent of
    /// [`Manipulator::dynamics`]'s world-frame composites.
    fn inverse_dynamics(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        ddq: &SVector<T, N>,
    ) -> SVector<T, N> {
        link_frames::inverse_dynamics(&self.links, &self.frames, &self.gravity, q, dq, ddq)
    }

    /// `P = -g . sum_i m_i c_i`, zero-referenced at the base origin.
    fn potential_energy(&self, q: &SVector<T, N>) -> T {
        let ks = self.kinematics(q, &SVector::zeros());
        let first_moment = ks.iter().fold(Vector3::zeros(), |h, st| h + st.inertia.h);
        -self.gravity.dot(&first_moment)
    }

    fn validate(&self) -> Result<(), ParamError> {
        for (i, link) in self.links.iter().enumerate() {
            link.validate(LINK_NAMES.get(i).unwrap_or(&LATER_LINK_NAMES))?;
        }
        for x in self.gravity.iter() {
            check::open(
                "chain.gravity",
                *x,
                f64::NEG_INFINITY,
                f64::INFINITY,
                "(-inf, inf)",
            )?;
        }
        check::positive("chain.inertia_lower_bound", self.inertia_lower_bound)
    }

    /// The bound given to [`SerialChain::new`].
    fn inertia_lower_bound(&self) -> T {
        self.inertia_lower_bound
    }
}
