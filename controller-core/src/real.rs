//! The scalar type the controllers are generic over, and the two nonlinearities
//! of the paper.
//!
//! Every controller is written once against [`Real`] and instantiated for
//! `f32` (a Cortex-M4F's FPU), `f64` (the host) and [`Q32`] (Q32.32 fixed
//! point with saturating integer arithmetic and its own integer kernels in
//! [`q32_math`], for cores without an FPU). The transcendental
//! functions of the control step go through [`Real::exp2_r`],
//! [`Real::sin_cos_r`] and [`Real::sqrt_r`]: for `f64` they are `libm`'s
//! (through nalgebra's `libm-force` feature, as before), for `f32` the
//! `f32`-only kernels of [`f32_math`] (`libm`'s `exp2f` and `sincosf` compute
//! in `f64`, which a single-precision FPU does in software) and a
//! `vsqrt.f32` on the target. `log2` is `libm`'s for both (`log2f` is pure
//! `f32`). Host and target evaluate the same `f32` operations, so they agree
//! bit for bit.

use nalgebra::{ComplexField, RealField};

pub mod f32_boundary;
pub mod f32_math;
pub mod q32;
pub mod q32_math;

pub use f32_boundary::F32Boundary;
pub use q32::Q32;

/// A real scalar: `f32`, `f64` or the fixed-point [`Q32`].
///
/// [`RealField`] supplies the arithmetic and the `libm` functions; this trait
/// adds lossless-enough conversions from and to `f64` for constants and
/// reporting.
pub trait Real: RealField + Copy {
    /// The type's name in reports and messages (`f32`, `f64`, `Q32.32`).
    const NAME: &'static str;
    /// The smallest positive value the type holds at full relative precision
    /// (`f32`, `f64`: the smallest normal number; [`Q32`]: its resolution
    /// `2^-32`, below which a value becomes 0).
    const SMALLEST: f64;
    /// The largest finite value.
    const LARGEST: f64;
    /// Converts an `f64` constant (a parameter default, a literal) to `Self`,
    /// rounding to nearest.
    fn c(x: f64) -> Self;
    /// Widens `self` to `f64` (exact for `f32` and `f64`, and for a [`Q32`]
    /// below `2^21` in magnitude).
    fn to_f64(self) -> f64;
    /// `2^self`; `libm`'s `exp2` unless the implementation provides its own
    /// (`f32`: [`f32_math::exp2`], at most 2 ulp).
    #[inline(always)]
    #[allow(
        clippy::disallowed_methods,
        reason = "the default (f64) implementation is libm's, by design"
    )]
    fn exp2_r(self) -> Self {
        ComplexField::exp2(self)
    }
    /// `(sin self, cos self)`; `libm`'s unless the implementation provides
    /// its own (`f32`: [`f32_math::sin_cos`], at most 4.5 and 3 ulp).
    #[inline(always)]
    #[allow(
        clippy::disallowed_methods,
        reason = "the default (f64) implementation is libm's, by design"
    )]
    fn sin_cos_r(self) -> (Self, Self) {
        ComplexField::sin_cos(self)
    }
    /// The correctly rounded square root; `libm`'s unless the implementation
    /// provides its own (`f32`: [`f32_math::sqrt`], `vsqrt.f32` on ARM
    /// hard-float targets).
    #[inline(always)]
    #[allow(
        clippy::disallowed_methods,
        reason = "the default (f64) implementation is libm's, by design"
    )]
    fn sqrt_r(self) -> Self {
        ComplexField::sqrt(self)
    }
}

impl Real for f32 {
    const NAME: &'static str = "f32";
    const SMALLEST: f64 = f32::MIN_POSITIVE as f64;
    const LARGEST: f64 = f32::MAX as f64;
    #[inline(always)]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn exp2_r(self) -> Self {
        f32_math::exp2(self)
    }
    #[inline(always)]
    fn sin_cos_r(self) -> (Self, Self) {
        f32_math::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt_r(self) -> Self {
        f32_math::sqrt(self)
    }
}

impl Real for f64 {
    const NAME: &'static str = "f64";
    const SMALLEST: f64 = f64::MIN_POSITIVE;
    const LARGEST: f64 = f64::MAX;
    #[inline(always)]
    fn c(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

/// `|x|^p` for `p > 0`, as `exp2(p log2|x|)`, so that several powers of the
/// same `x` can share one logarithm ([`log2_abs`], then [`pow_from_log2`]);
/// `0^p = 0` (`log2 0 = -inf`, `exp2(-inf) = 0`).
///
/// `libm`'s `pow` costs several `exp`s (it carries extra precision), and its
/// table-driven `exp2` is about twice as fast as `exp`; this form costs one
/// `log2` and one `exp2`, with a relative error of about `|p log2|x|| + 2`
/// ulp, far below what the control laws can resolve.
///
/// ```
/// use controller_core::real::{abs_pow, log2_abs, pow_from_log2};
/// assert!((abs_pow(-8.0_f64, 1.0 / 3.0) - 2.0).abs() < 1e-15);
/// assert_eq!(abs_pow(0.0_f32, 0.7), 0.0);
/// let l = log2_abs(0.25_f64);
/// assert!((pow_from_log2(l, 0.5) - 0.5).abs() < 1e-15);
/// ```
#[inline]
pub fn abs_pow<T: Real>(x: T, p: T) -> T {
    pow_from_log2(log2_abs(x), p)
}

/// `|x|^rho` of the super-twisting terms (8), (9): a square root for the
/// paper's `rho = 1/2` (exact, and one `vsqrt` instruction on an FPU),
/// [`abs_pow`] otherwise.
///
/// ```
/// use controller_core::real::abs_pow_rho;
/// assert_eq!(abs_pow_rho(-0.25_f32, 0.5), 0.5);
/// ```
#[inline]
pub fn abs_pow_rho<T: Real>(x: T, rho: T) -> T {
    if rho == T::c(0.5) {
        x.abs().sqrt_r()
    } else {
        abs_pow(x, rho)
    }
}

/// `log2|x|`, `-inf` at 0: the shared logarithm of [`pow_from_log2`].
#[inline]
pub fn log2_abs<T: Real>(x: T) -> T {
    x.abs().log2()
}

/// `|x|^p = exp2(p log2|x|)` from `log2|x|`.
#[inline]
pub fn pow_from_log2<T: Real>(log2_abs_x: T, p: T) -> T {
    (p * log2_abs_x).exp2_r()
}

/// `exp(-|x|)`, as `exp2(-|x| log2(e))` (the faster `exp2`; relative error
/// about `|x| log2(e) + 1` ulp).
///
/// ```
/// use controller_core::real::exp_neg_abs;
/// assert!((exp_neg_abs(-2.0_f64) - (-2.0_f64).exp()).abs() < 1e-16);
/// ```
#[inline]
pub fn exp_neg_abs<T: Real>(x: T) -> T {
    (-x.abs() * T::c(core::f64::consts::LOG2_E)).exp2_r()
}

/// `sign(x)` as `-1` or `1` (`1` at 0): multiplies a power of `|x|` that is 0
/// at `x = 0` anyway.
#[inline]
pub fn sign<T: Real>(x: T) -> T {
    if x < T::zero() {
        -T::one()
    } else {
        T::one()
    }
}

/// The signed power `sig^p(x) = |x|^p sign(x)` (paper, notation of (5)).
///
/// `sig^p(0) = 0` for every `p > 0`, and the function is odd:
///
/// ```
/// use controller_core::real::sig;
/// assert!((sig(-4.0_f64, 0.5) + 2.0).abs() < 1e-15);
/// assert_eq!(sig(0.0_f64, 0.5), 0.0);
/// assert!((sig(8.0_f32, 1.0 / 3.0) - 2.0).abs() < 1e-6);
/// ```
#[inline]
pub fn sig<T: Real>(x: T, p: T) -> T {
    abs_pow(x, p) * sign(x)
}

/// The boundary-layer saturation `sat(x) = clamp(x, -1, 1)`, which replaces
/// `sign(x)` in the control laws (paper, text after (9)).
///
/// ```
/// use controller_core::real::sat;
/// assert_eq!(sat(0.25_f64), 0.25);
/// assert_eq!(sat(-3.0_f64), -1.0);
/// ```
#[inline]
pub fn sat<T: Real>(x: T) -> T {
    x.clamp(-T::one(), T::one())
}
