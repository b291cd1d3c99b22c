//! The scalar type the controllers are generic over, and the two nonlinearities
//! of the paper.
//!
//! Every controller is written once against [`Real`] and instantiated for
//! `f32` (a Cortex-M4F's FPU) and `f64` (the host). The transcendental
//! functions come from `libm` through nalgebra's `libm-force` feature, so the
//! host and the target evaluate the same polynomial approximations.

use nalgebra::RealField;

/// A real scalar: `f32` or `f64`.
///
/// [`RealField`] supplies the arithmetic and the `libm` functions; this trait
/// adds lossless-enough conversions from and to `f64` for constants and
/// reporting.
pub trait Real: RealField + Copy {
    /// Converts an `f64` constant (a parameter default, a literal) to `Self`,
    /// rounding to nearest.
    fn c(x: f64) -> Self;
    /// Widens `self` to `f64` (exact for both implementations).
    fn to_f64(self) -> f64;
}

impl Real for f32 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

/// The signed power `sig^p(x) = |x|^p sign(x)` (paper, notation of (5)).
///
/// `sig^p(0) = 0` for every `p > 0`, and the function is odd:
///
/// ```
/// use controller_core::real::sig;
/// assert_eq!(sig(-4.0_f64, 0.5), -2.0);
/// assert_eq!(sig(0.0_f64, 0.5), 0.0);
/// assert_eq!(sig(8.0_f32, 1.0 / 3.0), 2.0);
/// ```
#[inline]
pub fn sig<T: Real>(x: T, p: T) -> T {
    let a = x.abs().powf(p);
    if x < T::zero() {
        -a
    } else {
        a
    }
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
