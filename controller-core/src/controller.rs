//! The interface every controller of this crate implements: one step at a
//! fixed sample time, a plain input struct in and a plain output struct out.

use nalgebra::SVector;

use crate::Real;

/// What the controller sees at one sample `t_k`: the measured joint state and
/// the reference at the same instant, and optionally the torque the
/// actuators applied.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepInput<T: Real, const N: usize> {
    /// Sample time `t_k` (s) since the start of the trajectory.
    pub t: T,
    /// Measured joint positions `q` (rad).
    pub q: SVector<T, N>,
    /// Measured joint velocities `q'` (rad/s).
    pub dq: SVector<T, N>,
    /// Reference positions `qd` (rad).
    pub qd: SVector<T, N>,
    /// Reference velocities `qd'` (rad/s).
    pub dqd: SVector<T, N>,
    /// Reference accelerations `qd''` (rad/s^2).
    pub ddqd: SVector<T, N>,
    /// Measured applied torque (N m): what the actuators delivered over the
    /// sample interval that ended at the measurement of `q` (as old as `q`),
    /// from a board's current sensing times the motors' torque constants.
    /// An observer uses it instead of the torque it commanded, so that a
    /// fault or a saturation it was not told of is not taken for a
    /// disturbance. `None`: no current sensing (the commanded torque,
    /// after the controller's own limit, is used).
    pub tau_applied: Option<SVector<T, N>>,
}

impl<T: Real, const N: usize> StepInput<T, N> {
    /// `true` when every field is finite.
    pub fn is_finite(&self) -> bool {
        let all = |v: &SVector<T, N>| v.iter().all(|x| x.is_finite());
        self.t.is_finite()
            && all(&self.q)
            && all(&self.dq)
            && all(&self.qd)
            && all(&self.dqd)
            && all(&self.ddqd)
            && self.tau_applied.as_ref().is_none_or(all)
    }

    /// The same sample in another scalar type: `f` applied to every value
    /// (a rounding to `f32`, a widening, a fixed-point conversion).
    pub fn map_scalar<U: Real>(&self, f: impl Fn(T) -> U) -> StepInput<U, N> {
        let v = |x: &SVector<T, N>| x.map(&f);
        StepInput {
            t: f(self.t),
            q: v(&self.q),
            dq: v(&self.dq),
            qd: v(&self.qd),
            dqd: v(&self.dqd),
            ddqd: v(&self.ddqd),
            tau_applied: self.tau_applied.as_ref().map(v),
        }
    }
}

bitflags::bitflags! {
    /// Status flags of one step, a bit set that fits a wire protocol byte.
    /// Unknown bits are kept (`from_bits_retain`; every bit is declared
    /// known, so `from_bits` never fails either).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    pub struct Status: u8 {
        /// A measurement or reference was NaN or infinite. The torque is zero and
        /// the controller state was left untouched.
        const NONFINITE_INPUT = 1 << 0;
        /// The computed torque was not finite (overflow on an absurd but finite
        /// state). The torque is zero and the controller state was left untouched.
        const NONFINITE_OUTPUT = 1 << 1;
        /// At least one joint's torque was clipped to the torque limit; that
        /// joint's adaptation was frozen for this step.
        const SATURATED = 1 << 2;
        /// At least one adaptive gain is at its upper limit `K_max`.
        const GAIN_LIMIT = 1 << 3;
        // The other bits are kept, not dropped (the host adds its own).
        const _ = !0;
    }
}

impl Status {
    /// No flag set: a normal step.
    pub const OK: Status = Status::empty();

    /// `true` when the step returned the safe (zero) torque because of bad
    /// input or output.
    pub const fn is_fault(self) -> bool {
        self.intersects(Self::NONFINITE_INPUT.union(Self::NONFINITE_OUTPUT))
    }
}

#[cfg(feature = "defmt")]
impl defmt::Format for Status {
    fn format(&self, f: defmt::Formatter<'_>) {
        defmt::write!(f, "Status({=u8:#04x})", self.bits());
    }
}

/// The control torque split into the terms of its law, for telemetry.
///
/// Before saturation, `torque = equivalent + linear + switching + observer`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Terms<T: Real, const N: usize> {
    /// Model-based equivalent control (cancels `C q' + G + Fv q'` and shapes
    /// the reference acceleration).
    pub equivalent: SVector<T, N>,
    /// Linear reaching term (`-(lambda + K1) s` for OFASTSMC, `-k1 s` for
    /// AGITSMC).
    pub linear: SVector<T, N>,
    /// Smoothed switching term (`-K2 |s|^rho sat(s/phi)` for OFASTSMC,
    /// `-K_hat sat(s/phi)` for AGITSMC).
    pub switching: SVector<T, N>,
    /// Disturbance compensation `-tau_hat` (zero without an observer).
    pub observer: SVector<T, N>,
}

impl<T: Real, const N: usize> Terms<T, N> {
    /// All terms zero.
    pub fn zeros() -> Self {
        Self {
            equivalent: SVector::zeros(),
            linear: SVector::zeros(),
            switching: SVector::zeros(),
            observer: SVector::zeros(),
        }
    }
    /// The sum of the terms: the unsaturated torque.
    pub fn sum(&self) -> SVector<T, N> {
        self.equivalent + self.linear + self.switching + self.observer
    }

    /// The same terms in another scalar type: `f` applied to every value.
    pub fn map_scalar<U: Real>(&self, f: impl Fn(T) -> U) -> Terms<U, N> {
        Terms {
            equivalent: self.equivalent.map(&f),
            linear: self.linear.map(&f),
            switching: self.switching.map(&f),
            observer: self.observer.map(&f),
        }
    }
}

/// Which optional diagnostics of [`StepOutput`] a controller fills
/// ([`Controller::telemetry`]); a field it does not fill is zero, which this
/// tells apart from a real zero. `torque`, `terms`, `e1`, `e2` and `status`
/// are always filled; a fault step ([`Status::is_fault`]) fills none of the
/// diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Telemetry {
    /// `s` is the controller's sliding variable (or filtered error).
    pub surface: bool,
    /// `gain1` is an adaptive gain.
    pub gain1: bool,
    /// `gain2` is a second adaptive gain.
    pub gain2: bool,
    /// `tau_hat` is an observer's disturbance estimate.
    pub tau_hat: bool,
    /// `p1`, `p2` are surface exponents.
    pub exponents: bool,
}

impl Telemetry {
    /// Only the fields every controller fills.
    pub const BASIC: Telemetry = Telemetry {
        surface: false,
        gain1: false,
        gain2: false,
        tau_hat: false,
        exponents: false,
    };
}

/// The result of one step: the torque to hold until the next sample, and
/// diagnostics. Fields that a controller does not have are zero; which ones
/// it has is [`Controller::telemetry`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepOutput<T: Real, const N: usize> {
    /// Commanded joint torque `u_k` (N m), after the optional torque limit.
    pub torque: SVector<T, N>,
    /// The torque split into its terms (before the torque limit).
    pub terms: Terms<T, N>,
    /// Position error `e1 = q - qd`.
    pub e1: SVector<T, N>,
    /// Velocity error `e2 = q' - qd'`.
    pub e2: SVector<T, N>,
    /// Sliding variable `s`.
    pub s: SVector<T, N>,
    /// First adaptive gain used at this step (OFASTSMC `K1`, AGITSMC `K_hat`).
    pub gain1: SVector<T, N>,
    /// Second adaptive gain used at this step (OFASTSMC `K2`, AGITSMC 0).
    pub gain2: SVector<T, N>,
    /// Observer estimate `tau_hat` of the lumped disturbance (0 without one).
    pub tau_hat: SVector<T, N>,
    /// Surface exponent `p1` (OFASTSMC; 0 for AGITSMC).
    pub p1: SVector<T, N>,
    /// Surface exponent `p2` (OFASTSMC; 0 for AGITSMC).
    pub p2: SVector<T, N>,
    /// Status flags.
    pub status: Status,
}

impl<T: Real, const N: usize> StepOutput<T, N> {
    /// The safe output: zero torque and zero diagnostics, with `status`.
    pub fn safe(status: Status) -> Self {
        let z = SVector::zeros();
        Self {
            torque: z,
            terms: Terms::zeros(),
            e1: z,
            e2: z,
            s: z,
            gain1: z,
            gain2: z,
            tau_hat: z,
            p1: z,
            p2: z,
            status,
        }
    }

    /// The same output in another scalar type: `f` applied to every value,
    /// the status kept.
    pub fn map_scalar<U: Real>(&self, f: impl Fn(T) -> U) -> StepOutput<U, N> {
        let v = |x: &SVector<T, N>| x.map(&f);
        StepOutput {
            torque: v(&self.torque),
            terms: self.terms.map_scalar(&f),
            e1: v(&self.e1),
            e2: v(&self.e2),
            s: v(&self.s),
            gain1: v(&self.gain1),
            gain2: v(&self.gain2),
            tau_hat: v(&self.tau_hat),
            p1: v(&self.p1),
            p2: v(&self.p2),
            status: self.status,
        }
    }
}

/// A joint-space tracking controller stepped at a fixed sample time.
pub trait Controller<T: Real, const N: usize> {
    /// Computes the torque for the sample `input`, and advances the internal
    /// state (integrals, adaptive gains, observer memory) by one sample.
    ///
    /// Never panics and never returns a non-finite torque: a non-finite input,
    /// or a torque that would not be finite, gives [`StepOutput::safe`] with a
    /// fault flag and leaves the state exactly as it was.
    #[must_use = "the torque must be applied (or the step not taken)"]
    fn step(&mut self, input: &StepInput<T, N>) -> StepOutput<T, N>;

    /// Returns the controller to its initial state (as constructed).
    fn reset(&mut self);

    /// The sample time `Ts` (s) the controller was designed for.
    fn sample_time(&self) -> T;

    /// Which optional fields of [`StepOutput`] this controller fills (the
    /// others are zero). Constant per controller, outside the step: the step
    /// and its output cost nothing for it. Default: [`Telemetry::BASIC`].
    fn telemetry(&self) -> Telemetry {
        Telemetry::BASIC
    }
}

/// The torque of a step: the sum of `terms`, refused when not finite (the
/// caller then returns the `Err` safe output with its state untouched), and
/// clipped per joint to `[-l, l]`, `l` the smaller of the controller's own
/// `limit` (when set) and the board's per-joint `board_limit`
/// ([`crate::Board::limits`]). Returns the torque, which joints were
/// clipped, and the status (`SATURATED` if any).
pub(crate) fn commanded_torque<T: Real, const N: usize>(
    terms: &Terms<T, N>,
    limit: Option<T>,
    board_limit: &SVector<T, N>,
) -> Result<(SVector<T, N>, [bool; N], Status), StepOutput<T, N>> {
    let limits = match limit {
        Some(l) => board_limit.map(|b| b.min(l)),
        None => *board_limit,
    };
    commanded_torque_within(terms, &limits)
}

/// [`commanded_torque`] with one limit per joint (the largest finite value
/// of `T` where there is none).
pub(crate) fn commanded_torque_within<T: Real, const N: usize>(
    terms: &Terms<T, N>,
    limits: &SVector<T, N>,
) -> Result<(SVector<T, N>, [bool; N], Status), StepOutput<T, N>> {
    let mut torque = terms.sum();
    if !torque.iter().all(|u| u.is_finite()) {
        return Err(StepOutput::safe(Status::NONFINITE_OUTPUT));
    }
    let mut clipped = [false; N];
    for ((u, c), &lim) in torque.iter_mut().zip(clipped.iter_mut()).zip(limits.iter()) {
        if u.abs() > lim {
            *u = u.clamp(-lim, lim);
            *c = true;
        }
    }
    let mut status = Status::OK;
    if clipped.iter().any(|&c| c) {
        status.insert(Status::SATURATED);
    }
    Ok((torque, clipped, status))
}
