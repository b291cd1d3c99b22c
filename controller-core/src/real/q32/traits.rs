//! The number traits of [`Q32`] (`num-traits`, `approx`) and nalgebra's
//! scalar traits (`simba`'s `SimdValue`, `SubsetOf`, nalgebra's `Field`,
//! `ComplexField`, `RealField`), which let nalgebra's vectors and matrices,
//! and so every controller, run on it. The kernels behind them are
//! [`q32_math`](super::super::q32_math)'s; functions no controller step uses
//! go through `f64` `libm`, as the parent module's docs say.

use fixed::types::I32F32;
use nalgebra::{ComplexField, Field, RealField, SimdValue};
use num_traits::{FromPrimitive, Num, One, Signed, Zero};
use simba::scalar::SubsetOf;

use super::super::q32_math;
use super::super::Real;
use super::{ONE_BITS, Q32};

impl Zero for Q32 {
    #[inline(always)]
    fn zero() -> Q32 {
        Q32::ZERO
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.to_bits() == 0
    }
}

impl One for Q32 {
    #[inline(always)]
    fn one() -> Q32 {
        Q32::ONE
    }
}

impl Num for Q32 {
    type FromStrRadixErr = fixed::ParseFixedError;
    /// Radix 2, 8 and 16 as the `fixed` crate reads them, decimal otherwise.
    fn from_str_radix(s: &str, radix: u32) -> Result<Q32, Self::FromStrRadixErr> {
        match radix {
            2 => I32F32::from_str_binary(s),
            8 => I32F32::from_str_octal(s),
            16 => I32F32::from_str_hex(s),
            _ => s.parse::<I32F32>(),
        }
        .map(Q32)
    }
}

impl Signed for Q32 {
    #[inline]
    fn abs(&self) -> Q32 {
        Q32(self.0.saturating_abs())
    }
    #[inline]
    fn abs_sub(&self, other: &Q32) -> Q32 {
        Ord::max(*self - *other, Q32::ZERO)
    }
    #[inline]
    fn signum(&self) -> Q32 {
        Q32::from_bits(self.to_bits().signum() << 32)
    }
    #[inline]
    fn is_positive(&self) -> bool {
        self.to_bits() > 0
    }
    #[inline]
    fn is_negative(&self) -> bool {
        self.to_bits() < 0
    }
}

impl FromPrimitive for Q32 {
    fn from_i64(n: i64) -> Option<Q32> {
        Some(Q32::from_bits(n.saturating_mul(ONE_BITS)))
    }
    fn from_u64(n: u64) -> Option<Q32> {
        Some(Q32::from_bits(
            i64::try_from(n)
                .unwrap_or(i64::MAX)
                .saturating_mul(ONE_BITS),
        ))
    }
    fn from_f64(x: f64) -> Option<Q32> {
        Some(Q32::c(x))
    }
    fn from_f32(x: f32) -> Option<Q32> {
        Some(Q32::c(f64::from(x)))
    }
}

impl approx::AbsDiffEq for Q32 {
    type Epsilon = Q32;
    fn default_epsilon() -> Q32 {
        Q32::DELTA
    }
    fn abs_diff_eq(&self, other: &Q32, epsilon: Q32) -> bool {
        Signed::abs(&(*self - *other)) <= epsilon
    }
}

impl approx::RelativeEq for Q32 {
    fn default_max_relative() -> Q32 {
        // 2^-30: a few roundings of the kernels.
        Q32::from_bits(4)
    }
    fn relative_eq(&self, other: &Q32, epsilon: Q32, max_relative: Q32) -> bool {
        let d = (*self - *other).abs();
        d <= epsilon || d <= Ord::max(Signed::abs(self), Signed::abs(other)) * max_relative
    }
}

impl approx::UlpsEq for Q32 {
    fn default_max_ulps() -> u32 {
        4
    }
    fn ulps_eq(&self, other: &Q32, epsilon: Q32, max_ulps: u32) -> bool {
        let d = self.to_bits().abs_diff(other.to_bits());
        d <= u64::from(max_ulps) || approx::AbsDiffEq::abs_diff_eq(self, other, epsilon)
    }
}

impl SimdValue for Q32 {
    const LANES: usize = 1;
    type Element = Q32;
    type SimdBool = bool;
    #[inline(always)]
    fn splat(val: Q32) -> Q32 {
        val
    }
    #[inline(always)]
    fn extract(&self, _: usize) -> Q32 {
        *self
    }
    #[inline(always)]
    #[allow(
        unsafe_code,
        reason = "the trait's signature; the body does nothing unsafe"
    )]
    unsafe fn extract_unchecked(&self, _: usize) -> Q32 {
        *self
    }
    #[inline(always)]
    fn replace(&mut self, _: usize, val: Q32) {
        *self = val;
    }
    #[inline(always)]
    #[allow(
        unsafe_code,
        reason = "the trait's signature; the body does nothing unsafe"
    )]
    unsafe fn replace_unchecked(&mut self, _: usize, val: Q32) {
        *self = val;
    }
    #[inline(always)]
    fn select(self, cond: bool, other: Q32) -> Q32 {
        if cond {
            self
        } else {
            other
        }
    }
}

impl Field for Q32 {}

impl SubsetOf<Q32> for Q32 {
    fn to_superset(&self) -> Q32 {
        *self
    }
    fn from_superset_unchecked(element: &Q32) -> Q32 {
        *element
    }
    fn is_in_subset(_: &Q32) -> bool {
        true
    }
}

impl SubsetOf<Q32> for f64 {
    fn to_superset(&self) -> Q32 {
        Q32::c(*self)
    }
    fn from_superset_unchecked(element: &Q32) -> f64 {
        element.to_f64()
    }
    fn is_in_subset(_: &Q32) -> bool {
        true
    }
}

impl SubsetOf<Q32> for f32 {
    fn to_superset(&self) -> Q32 {
        Q32::c(f64::from(*self))
    }
    fn from_superset_unchecked(element: &Q32) -> f32 {
        element.to_f64() as f32
    }
    fn is_in_subset(_: &Q32) -> bool {
        true
    }
}

#[allow(
    clippy::disallowed_methods,
    reason = "the ComplexField methods of Q32 are the integer kernels themselves"
)]
impl ComplexField for Q32 {
    type RealField = Q32;

    #[inline(always)]
    fn from_real(re: Q32) -> Q32 {
        re
    }
    #[inline(always)]
    fn real(self) -> Q32 {
        self
    }
    #[inline(always)]
    fn imaginary(self) -> Q32 {
        Q32::ZERO
    }
    #[inline(always)]
    fn modulus(self) -> Q32 {
        Signed::abs(&self)
    }
    #[inline(always)]
    fn modulus_squared(self) -> Q32 {
        self * self
    }
    #[inline]
    fn argument(self) -> Q32 {
        if self.to_bits() < 0 {
            Q32::pi()
        } else {
            Q32::ZERO
        }
    }
    #[inline(always)]
    fn norm1(self) -> Q32 {
        Signed::abs(&self)
    }
    #[inline(always)]
    fn scale(self, factor: Q32) -> Q32 {
        self * factor
    }
    #[inline(always)]
    fn unscale(self, factor: Q32) -> Q32 {
        self / factor
    }
    #[inline]
    fn floor(self) -> Q32 {
        self.map_bits(|b| b & !(ONE_BITS - 1))
    }
    #[inline]
    fn ceil(self) -> Q32 {
        self.map_bits(|b| b.saturating_add(ONE_BITS - 1) & !(ONE_BITS - 1))
    }
    /// Half-way cases away from zero, as `f64::round`.
    #[inline]
    fn round(self) -> Q32 {
        let half = Q32::from_bits(ONE_BITS / 2);
        if self.to_bits() < 0 {
            -(-self + half).floor()
        } else {
            (self + half).floor()
        }
    }
    #[inline]
    fn trunc(self) -> Q32 {
        if self.to_bits() < 0 {
            -(-self).floor()
        } else {
            self.floor()
        }
    }
    #[inline]
    fn fract(self) -> Q32 {
        self - self.trunc()
    }
    #[inline(always)]
    fn mul_add(self, a: Q32, b: Q32) -> Q32 {
        self * a + b
    }
    #[inline(always)]
    fn abs(self) -> Q32 {
        Signed::abs(&self)
    }
    /// `max sqrt(1 + (min/max)^2)`: no overflow of the squares.
    #[inline]
    fn hypot(self, other: Q32) -> Q32 {
        let (a, b) = (Signed::abs(&self), Signed::abs(&other));
        let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
        if hi.is_zero() {
            return Q32::ZERO;
        }
        let r = lo / hi;
        hi * (Q32::ONE + r * r).sqrt_r()
    }
    #[inline(always)]
    fn recip(self) -> Q32 {
        Q32::ONE / self
    }
    #[inline(always)]
    fn conjugate(self) -> Q32 {
        self
    }
    #[inline]
    fn sin(self) -> Q32 {
        self.sin_cos_r().0
    }
    #[inline]
    fn cos(self) -> Q32 {
        self.sin_cos_r().1
    }
    #[inline]
    fn sin_cos(self) -> (Q32, Q32) {
        self.sin_cos_r()
    }
    #[inline]
    fn tan(self) -> Q32 {
        let (s, c) = self.sin_cos_r();
        s / c
    }
    /// Through `f64` `libm` (no step uses it).
    fn asin(self) -> Q32 {
        self.via_f64(libm::asin)
    }
    /// Through `f64` `libm` (no step uses it).
    fn acos(self) -> Q32 {
        self.via_f64(libm::acos)
    }
    /// Through `f64` `libm` (no step uses it).
    fn atan(self) -> Q32 {
        self.via_f64(libm::atan)
    }
    /// Through `f64` `libm` (no step uses it).
    fn sinh(self) -> Q32 {
        self.via_f64(libm::sinh)
    }
    /// Through `f64` `libm` (no step uses it).
    fn cosh(self) -> Q32 {
        self.via_f64(libm::cosh)
    }
    /// Through `f64` `libm` (no step uses it).
    fn tanh(self) -> Q32 {
        self.via_f64(libm::tanh)
    }
    /// Through `f64` `libm` (no step uses it).
    fn asinh(self) -> Q32 {
        self.via_f64(libm::asinh)
    }
    /// Through `f64` `libm` (no step uses it).
    fn acosh(self) -> Q32 {
        self.via_f64(libm::acosh)
    }
    /// Through `f64` `libm` (no step uses it).
    fn atanh(self) -> Q32 {
        self.via_f64(libm::atanh)
    }
    #[inline]
    fn log(self, base: Q32) -> Q32 {
        self.log2() / base.log2()
    }
    #[inline]
    fn log2(self) -> Q32 {
        self.map_bits(q32_math::log2)
    }
    #[inline]
    fn log10(self) -> Q32 {
        self.log2() * Q32::c(core::f64::consts::LOG10_2)
    }
    #[inline]
    fn ln(self) -> Q32 {
        self.log2() * Q32::c(core::f64::consts::LN_2)
    }
    #[inline]
    fn ln_1p(self) -> Q32 {
        (Q32::ONE + self).ln()
    }
    #[inline]
    fn sqrt(self) -> Q32 {
        self.sqrt_r()
    }
    #[inline]
    fn exp(self) -> Q32 {
        (self * Q32::c(core::f64::consts::LOG2_E)).exp2_r()
    }
    #[inline]
    fn exp2(self) -> Q32 {
        self.exp2_r()
    }
    #[inline]
    fn exp_m1(self) -> Q32 {
        self.exp() - Q32::ONE
    }
    /// By repeated squaring (saturating).
    fn powi(self, n: i32) -> Q32 {
        let mut base = self;
        let mut acc = Q32::ONE;
        let mut e = n.unsigned_abs();
        while e > 0 {
            if e & 1 == 1 {
                acc *= base;
            }
            base *= base;
            e >>= 1;
        }
        if n < 0 {
            acc.recip()
        } else {
            acc
        }
    }
    /// `exp2(n log2 x)` for `x > 0`; `0^n` is 0 for `n > 0`, 1 for `n = 0`;
    /// a negative base gives [`Q32::MIN`] (NaN).
    fn powf(self, n: Q32) -> Q32 {
        match self.to_bits() {
            0 if n.to_bits() > 0 => Q32::ZERO,
            0 if n.to_bits() == 0 => Q32::ONE,
            0 => Q32::MAX,
            b if b < 0 => Q32::MIN,
            _ => (n * self.log2()).exp2_r(),
        }
    }
    #[inline]
    fn powc(self, n: Q32) -> Q32 {
        self.powf(n)
    }
    #[inline]
    fn cbrt(self) -> Q32 {
        let m = (Signed::abs(&self).log2() / Q32::c(3.0)).exp2_r();
        if self.to_bits() < 0 {
            -m
        } else {
            m
        }
    }
    /// `false` at the two overflow values only.
    #[inline(always)]
    fn is_finite(&self) -> bool {
        *self != Q32::MAX && *self != Q32::MIN
    }
    #[inline]
    fn try_sqrt(self) -> Option<Q32> {
        (self.to_bits() >= 0).then(|| self.sqrt_r())
    }
}

impl RealField for Q32 {
    #[inline(always)]
    fn is_sign_positive(&self) -> bool {
        self.to_bits() >= 0
    }
    #[inline(always)]
    fn is_sign_negative(&self) -> bool {
        self.to_bits() < 0
    }
    #[inline]
    fn copysign(self, sign: Q32) -> Q32 {
        let a = Signed::abs(&self);
        if sign.to_bits() < 0 {
            -a
        } else {
            a
        }
    }
    #[inline(always)]
    fn max(self, other: Q32) -> Q32 {
        Ord::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Q32) -> Q32 {
        Ord::min(self, other)
    }
    #[inline(always)]
    fn clamp(self, min: Q32, max: Q32) -> Q32 {
        if self < min {
            min
        } else if self > max {
            max
        } else {
            self
        }
    }
    /// Through `f64` `libm` (no step uses it).
    fn atan2(self, other: Q32) -> Q32 {
        Q32::c(libm::atan2(self.to_f64(), other.to_f64()))
    }
    /// The smallest finite value, `-2^31 + 2^-32`.
    fn min_value() -> Option<Q32> {
        Some(Q32::from_bits(i64::MIN + 1))
    }
    /// The largest finite value, `2^31 - 2^-31`.
    fn max_value() -> Option<Q32> {
        Some(Q32::from_bits(i64::MAX - 1))
    }
    fn pi() -> Q32 {
        Q32::c(core::f64::consts::PI)
    }
    fn two_pi() -> Q32 {
        Q32::c(core::f64::consts::TAU)
    }
    fn frac_pi_2() -> Q32 {
        Q32::c(core::f64::consts::FRAC_PI_2)
    }
    fn frac_pi_3() -> Q32 {
        Q32::c(core::f64::consts::FRAC_PI_3)
    }
    fn frac_pi_4() -> Q32 {
        Q32::c(core::f64::consts::FRAC_PI_4)
    }
    fn frac_pi_6() -> Q32 {
        Q32::c(core::f64::consts::FRAC_PI_6)
    }
    fn frac_pi_8() -> Q32 {
        Q32::c(core::f64::consts::FRAC_PI_8)
    }
    fn frac_1_pi() -> Q32 {
        Q32::c(core::f64::consts::FRAC_1_PI)
    }
    fn frac_2_pi() -> Q32 {
        Q32::c(core::f64::consts::FRAC_2_PI)
    }
    fn frac_2_sqrt_pi() -> Q32 {
        Q32::c(core::f64::consts::FRAC_2_SQRT_PI)
    }
    fn e() -> Q32 {
        Q32::c(core::f64::consts::E)
    }
    fn log2_e() -> Q32 {
        Q32::c(core::f64::consts::LOG2_E)
    }
    fn log10_e() -> Q32 {
        Q32::c(core::f64::consts::LOG10_E)
    }
    fn ln_2() -> Q32 {
        Q32::c(core::f64::consts::LN_2)
    }
    fn ln_10() -> Q32 {
        Q32::c(core::f64::consts::LN_10)
    }
}
