//! [`Q32`]: a signed Q32.32 fixed-point scalar (the `fixed` crate's
//! [`I32F32`]) with **saturating** arithmetic, implementing nalgebra's
//! [`RealField`](nalgebra::RealField) and [`Real`], so that every controller runs on it unchanged
//! (one code path for every scalar type), with integer arithmetic only.
//!
//! - Range `[-2^31, 2^31)` (2.1e9), resolution `2^-32` (2.3e-10): one format
//!   for every quantity of the controllers (see `docs/math.md`, "Fixed
//!   point", for the range and resolution each quantity needs).
//! - `+ - *` saturate (never wrap, never panic); `/` saturates, and a
//!   division by zero gives the overflow pattern of the numerator's sign.
//! - The two extreme bit patterns are the overflow values (the analogues of
//!   `+-inf`, `-inf` also of NaN): [`ComplexField::is_finite`](nalgebra::ComplexField::is_finite) is `false`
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

mod traits;
