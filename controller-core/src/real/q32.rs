//! [`Q32`]: a signed Q32.32 fixed-point scalar (the `fixed` crate's
//! [`I32F32`]) with **saturating** arithmetic, implementing nalgebra's
//! [`RealField`] and [`Real`], so that every controller runs on it unchanged
//! (one code path for every scalar type), with integer arithmetic only.
//!
//! - Range `[-2^31, 2^31)` (2.1e9), resolution `2^-32` (2.3e-10): one format
//!   for every quantity of the controllers (see `docs/math.md`, "Fixed
//!   point", for the range and resolution each quantity needs).
//! - `+ - *` saturate (never wrap, never panic); `/` saturates, and a
//!   division by zero gives the overflow pattern of the numerator's sign.
//! - The two extreme bit patterns are the overflow values (the analogues of
//!   `+-inf`, `-inf` also of NaN): [`ComplexField::is_finite`] is `false`
//!   there, so a step whose torque overflows answers with the safe torque and
//!   a fault flag, as `f32`/`f64` do for a non-finite torque. Saturation is
//!   not sticky (`MAX - 1` is finite again); it is the bound of the range.
//! - `log2`, `exp2`, `sqrt`, `sin_cos` and the division are the integer
//!   kernels of [`q32_math`], with their error bounds.
//! - Conversions from and to `f64` ([`Real::c`], [`Real::to_f64`]) are the
//!   only floating-point code; `c` of a literal folds to a constant.
//!   Functions no controller step uses (`atan2`, `asin`, `sinh`, ...) go
//!   through `f64` `libm` (soft float on a core without an FPU), documented
//!   as such.

use core::fmt;
use core::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

use fixed::types::I32F32;
use nalgebra::{ComplexField, Field, RealField, SimdValue};
use num_traits::{FromPrimitive, Num, One, Signed, Zero};
use simba::scalar::SubsetOf;

use super::q32_math;
use super::Real;

/// A signed Q32.32 fixed-point number with saturating arithmetic; see the
/// [module docs](self).
///
/// ```
/// use controller_core::real::Q32;
/// use controller_core::Real;
/// let a = Q32::c(1.5);
/// assert_eq!((a * a).to_f64(), 2.25);
/// assert_eq!(Q32::MAX + a, Q32::MAX); // saturates, never wraps
/// assert!(!nalgebra::ComplexField::is_finite(&(a / Q32::ZERO)));
/// ```
#[derive(Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(transparent)]
pub struct Q32(I32F32);

/// Bits of 1.0.
const ONE_BITS: i64 = 1 << 32;

impl Q32 {
    /// 0.
    pub const ZERO: Q32 = Q32::from_bits(0);
    /// 1.
    pub const ONE: Q32 = Q32::from_bits(ONE_BITS);
    /// The positive overflow value (`+inf`).
    pub const MAX: Q32 = Q32::from_bits(q32_math::POS_OVERFLOW);
    /// The negative overflow value (`-inf`, NaN).
    pub const MIN: Q32 = Q32::from_bits(q32_math::NEG_OVERFLOW);
    /// One LSB, `2^-32`.
    pub const DELTA: Q32 = Q32::from_bits(1);

    /// The number with these raw bits (value `bits / 2^32`).
    #[inline(always)]
    pub const fn from_bits(bits: i64) -> Q32 {
        Q32(I32F32::from_bits(bits))
    }

    /// The raw bits (value `bits / 2^32`).
    #[inline(always)]
    pub const fn to_bits(self) -> i64 {
        self.0.to_bits()
    }

    /// The `fixed` number.
    #[inline(always)]
    pub const fn to_fixed(self) -> I32F32 {
        self.0
    }

    /// `x` rounded to nearest (ties away from zero) and saturated, by
    /// integer operations on its bits only (no soft-float call on a core
    /// without an FPU: the conversion of a wire format's `f32`); equal to
    /// `Q32::c(f64::from(x))` for every `x`. NaN gives [`Q32::MIN`].
    #[inline]
    pub fn from_f32(x: f32) -> Q32 {
        let bits = x.to_bits();
        let neg = bits >> 31 == 1;
        let exp = ((bits >> 23) & 0xff) as i32;
        let frac = u64::from(bits & 0x7f_ffff);
        let mag = match exp {
            0xff if frac != 0 => return Q32::MIN,
            0xff => q32_math::POS_OVERFLOW as u64,
            // Subnormals are below 2^-126: 0 in Q32.32.
            0 => 0,
            _ => {
                let m = frac | 0x80_0000;
                // x = m 2^(exp - 150); bits = m 2^(exp - 118).
                let sh = exp - 118;
                if sh >= 40 {
                    q32_math::POS_OVERFLOW as u64
                } else if sh >= 0 {
                    m << sh
                } else if sh > -40 {
                    let s = (-sh) as u32;
                    (m + (1 << (s - 1))) >> s
                } else {
                    0
                }
            }
        };
        // mag <= POS_OVERFLOW (m < 2^24, shifted by at most 39).
        let q = Q32::from_bits(mag as i64);
        if neg {
            -q
        } else {
            q
        }
    }

    /// `self` rounded to the nearest `f32` (ties to even), by integer
    /// operations only; equal to `self.to_f64() as f32` (the overflow values
    /// give `-2^31` and `2^31`). The magnitude is normalised once (leading
    /// one at bit 63); its top 24 bits are the mantissa, the next 8 and a
    /// sticky bit of the rest decide the rounding (32-bit operations).
    #[inline]
    pub fn to_f32(self) -> f32 {
        let b = self.to_bits();
        let a = b.unsigned_abs();
        if a == 0 {
            return 0.0;
        }
        let lz = a.leading_zeros(); // 0..=63
        let norm = a << lz;
        let hi = (norm >> 32) as u32;
        let sticky = norm as u32 != 0;
        let m = hi >> 8; // 24 bits, the hidden one at bit 23
        let rem = hi & 0xFF;
        let up = rem > 0x80 || (rem == 0x80 && (sticky || m & 1 == 1));
        // |self| = norm 2^(-32 - lz): biased exponent 158 - lz; adding m
        // (hidden bit included) to (e - 1) << 23 carries a rounded-up
        // mantissa into the exponent.
        let e = 158 - lz;
        let mag = ((e - 1) << 23) + m + u32::from(up);
        f32::from_bits(mag | if b < 0 { 1 << 31 } else { 0 })
    }

    #[inline(always)]
    fn map_bits(self, f: impl FnOnce(i64) -> i64) -> Q32 {
        Q32::from_bits(f(self.to_bits()))
    }

    /// `f(self)` through `f64` (for the functions no control step uses).
    #[inline]
    fn via_f64(self, f: impl FnOnce(f64) -> f64) -> Q32 {
        Q32::c(f(self.to_f64()))
    }
}

impl Real for Q32 {
    const NAME: &'static str = "Q32.32";
    const SMALLEST: f64 = 1.0 / 4_294_967_296.0;
    /// `2^31 - 1`: the largest `f64` that converts below the overflow value
    /// (`f64`'s spacing at `2^31` is `2^-22`, so `2^31 - 2^-32` itself
    /// rounds to `2^31`).
    const LARGEST: f64 = 2_147_483_647.0;
    /// Rounds to nearest (ties away from zero) and saturates; NaN gives
    /// [`Q32::MIN`]. Plain `f64` arithmetic and a saturating `as` cast, so
    /// that a literal folds to a constant (the `fixed` crate's conversion
    /// panics on NaN and does not fold).
    #[inline(always)]
    fn c(x: f64) -> Self {
        if x.is_nan() {
            return Q32::MIN;
        }
        let y = x * 4_294_967_296.0;
        let r = if y >= 0.0 { y + 0.5 } else { y - 0.5 };
        Q32::from_bits(r as i64)
    }
    /// Exact for `|self| < 2^21`, rounded to 53 bits above.
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self.to_bits() as f64 * (1.0 / 4_294_967_296.0)
    }
    #[inline(always)]
    fn exp2_r(self) -> Self {
        self.map_bits(q32_math::exp2)
    }
    #[inline(always)]
    fn sin_cos_r(self) -> (Self, Self) {
        let (s, c) = q32_math::sin_cos(self.to_bits());
        (Q32::from_bits(s), Q32::from_bits(c))
    }
    #[inline(always)]
    fn sqrt_r(self) -> Self {
        self.map_bits(q32_math::sqrt)
    }
}

impl Add for Q32 {
    type Output = Q32;
    #[inline(always)]
    fn add(self, rhs: Q32) -> Q32 {
        Q32(self.0.saturating_add(rhs.0))
    }
}

impl Sub for Q32 {
    type Output = Q32;
    #[inline(always)]
    fn sub(self, rhs: Q32) -> Q32 {
        Q32(self.0.saturating_sub(rhs.0))
    }
}

impl Mul for Q32 {
    type Output = Q32;
    #[inline(always)]
    fn mul(self, rhs: Q32) -> Q32 {
        Q32::from_bits(q32_math::mul(self.to_bits(), rhs.to_bits()))
    }
}

impl Div for Q32 {
    type Output = Q32;
    #[inline(always)]
    fn div(self, rhs: Q32) -> Q32 {
        Q32::from_bits(q32_math::div(self.to_bits(), rhs.to_bits()))
    }
}

impl Rem for Q32 {
    type Output = Q32;
    /// The remainder of the truncated division; [`Q32::MIN`] for `rhs = 0`.
    #[inline]
    fn rem(self, rhs: Q32) -> Q32 {
        self.0.checked_rem(rhs.0).map_or(Q32::MIN, Q32)
    }
}

impl Neg for Q32 {
    type Output = Q32;
    /// Saturating; the two overflow values swap (`-(-inf) = +inf`).
    #[inline(always)]
    fn neg(self) -> Q32 {
        if self == Q32::MAX {
            Q32::MIN
        } else {
            Q32(self.0.saturating_neg())
        }
    }
}

macro_rules! assign_ops {
    ($($Tr:ident $f:ident $op:tt),*) => {$(
        impl $Tr for Q32 {
            #[inline(always)]
            fn $f(&mut self, rhs: Q32) {
                *self = *self $op rhs;
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *,
    DivAssign div_assign /, RemAssign rem_assign %);

impl fmt::Debug for Q32 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.0, f)
    }
}

/// The exact decimal value (the `fixed` crate's integer formatting).
impl fmt::Display for Q32 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.0, f)
    }
}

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
