//! The arithmetic of [`Q32`](crate::real::Q32) on its raw bits: the
//! multiplication and the division (saturating, exact up to the stated
//! rounding), from `32 x 32 -> 64` products and `32 / 32` divisions only
//! (the operations a Cortex-M3 has in hardware: `umull`, `smull`, `udiv`).
//! ARMv6-M (Cortex-M0/M0+) has none of the `32 x 32 -> 64` products: with
//! the crate feature `armv6m` they are built inline from `16 x 16`
//! products (`umul_32`, `smul_32`), the same bits.

use super::{NEG_OVERFLOW, POS_OVERFLOW};

/// `a b` of Q32.32 numbers (bits), rounded to nearest (ties up) and
/// saturated to the range. Four products of the 32-bit halves (`umull`,
/// `smull` and `mla` on a Cortex-M3, no 128-bit multiplication): exact up
/// to the final rounding (0.5 LSB).
///
/// When both factors are below `2^47` in magnitude (every quantity of the
/// control steps but a saturating torque, `docs/fixed-point.md`) the sum
/// cannot overflow and is formed in `i64`; otherwise in `i128` (additions
/// with carry) and clamped. Both paths give the same bits.
///
/// With the crate feature `armv6m` (a Cortex-M0/M0+, whose only multiply
/// is `muls`, `32 x 32 -> 32`) the low product and, on the `i64` path,
/// the three others are formed from `16 x 16` products inline
/// (`umul_32`, `smul_16_32`) instead of calls to the library's
/// `64 x 64` multiplication; the same bits.
#[inline(always)]
pub fn mul(a: i64, b: i64) -> i64 {
    let (ah, al) = ((a >> 32) as i32, a as u32);
    let (bh, bl) = ((b >> 32) as i32, b as u32);
    // al bl < 2^64 - 2^33: the rounding term cannot overflow.
    let lo = (umul_32(al, bl) + (1 << 31)) >> 32;
    #[cfg(feature = "armv6m")]
    if i32::from(ah as i16) == ah && i32::from(bh as i16) == bh {
        // |ah|, |bh| <= 2^15: ah bh fits in i32, and the bounds below hold.
        return (i64::from(ah * bh) << 32) + smul_16_32(ah, bl) + smul_16_32(bh, al) + lo as i64;
    }
    let hh = i64::from(ah) * i64::from(bh);
    let (m1, m2) = (i64::from(ah) * i64::from(bl), i64::from(al) * i64::from(bh));
    if i32::from(ah as i16) == ah && i32::from(bh as i16) == bh {
        // |ah|, |bh| <= 2^15: |hh 2^32| <= 2^62, |m1|, |m2| < 2^47, lo < 2^32.
        (hh << 32) + m1 + m2 + lo as i64
    } else {
        mul_wide_sum(hh, m1, m2, lo)
    }
}

/// `a b` exactly (`32 x 32 -> 64`): one `umull` where the core has it;
/// with the feature `armv6m`, [`umul_32_halves`].
#[inline(always)]
pub(super) fn umul_32(a: u32, b: u32) -> u64 {
    #[cfg(feature = "armv6m")]
    {
        umul_32_halves(a, b)
    }
    #[cfg(not(feature = "armv6m"))]
    {
        u64::from(a) * u64::from(b)
    }
}

/// `a b` exactly from four `16 x 16 -> 32` products (each below `2^32`):
/// `a1 b1 2^32 + (a1 b0 + a0 b1) 2^16 + a0 b0`, the middle sum's carry
/// and the low word's carry added to the high word.
#[cfg(any(test, feature = "armv6m"))]
#[inline(always)]
fn umul_32_halves(a: u32, b: u32) -> u64 {
    let (a1, a0) = (a >> 16, a & 0xFFFF);
    let (b1, b0) = (b >> 16, b & 0xFFFF);
    let (mid, mid_carry) = (a1 * b0).overflowing_add(a0 * b1);
    let (low, low_carry) = (a0 * b0).overflowing_add(mid << 16);
    // a b < 2^64: the high word cannot overflow.
    let high = a1 * b1 + (mid >> 16) + (u32::from(mid_carry) << 16) + u32::from(low_carry);
    (u64::from(high) << 32) | u64::from(low)
}

/// `a b` exactly, signed (`32 x 32 -> 64`): one `smull` where the core has
/// it; with the feature `armv6m`, the unsigned product of the two's
/// complement words less `2^32 b` if `a < 0` and `2^32 a` if `b < 0`
/// (modulo `2^64`, where the signed product lies).
#[inline(always)]
pub(super) fn smul_32(a: i32, b: i32) -> i64 {
    #[cfg(feature = "armv6m")]
    {
        smul_32_halves(a, b)
    }
    #[cfg(not(feature = "armv6m"))]
    {
        i64::from(a) * i64::from(b)
    }
}

/// [`smul_32`] from [`umul_32_halves`] and two corrections (see [`smul_32`]).
#[cfg(any(test, feature = "armv6m"))]
#[inline(always)]
fn smul_32_halves(a: i32, b: i32) -> i64 {
    let (ua, ub) = (a as u32, b as u32);
    let mut p = umul_32_halves(ua, ub);
    if a < 0 {
        p = p.wrapping_sub(u64::from(ub) << 32);
    }
    if b < 0 {
        p = p.wrapping_sub(u64::from(ua) << 32);
    }
    p as i64
}

/// `h l` exactly for `|h| <= 2^15` (as `i16` holds it) and any `l`, from
/// two `16 x 16` products: `h l1 2^16 + h l0`, each `|h l_i| < 2^31`.
#[cfg(any(test, feature = "armv6m"))]
#[inline(always)]
fn smul_16_32(h: i32, l: u32) -> i64 {
    let (l1, l0) = ((l >> 16) as i32, (l & 0xFFFF) as i32);
    (i64::from(h * l1) << 16) + i64::from(h * l0)
}

/// The sum of [`mul`]'s partial products `hh 2^32 + m1 + m2 + lo` in
/// `i128`, clamped: out of line (and cold), so that the common path of
/// every inlined multiplication stays short.
#[cold]
#[inline(never)]
fn mul_wide_sum(hh: i64, m1: i64, m2: i64, lo: u64) -> i64 {
    let sum = (i128::from(hh) << 32) + i128::from(m1) + i128::from(m2) + i128::from(lo);
    sum.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64
}

/// `a / b` of Q32.32 numbers (bits), truncated toward zero and saturated to
/// the range; `b = 0` gives [`POS_OVERFLOW`] for `a > 0` and
/// [`NEG_OVERFLOW`] otherwise (`0/0` is the analogue of NaN). Exact up to
/// the truncation (below 1 LSB): the quotient is `trunc(a 2^32 / b)`.
///
/// Method: the magnitude `floor(|a| 2^32 / |b|)` by long division in base
/// `2^32` (Knuth's algorithm D) with the divisor normalised to
/// `d` in `[2^63, 2^64)`: two quotient digits, each estimated from the top
/// 64 bits of the partial remainder divided by the top 32 bits of `d` (one
/// `64 / 32` division, `div_64_32` below) and corrected at most twice, with the exact partial
/// remainder from two `32 x 64` products. A 128-bit division (which the
/// compiler expands on a Cortex-M3 into a bit-serial loop, inline at every
/// call) is not used. Out of line: one copy for the 20-odd divisions of a
/// step.
#[inline(never)]
pub fn div(a: i64, b: i64) -> i64 {
    if b == 0 {
        return if a > 0 { POS_OVERFLOW } else { NEG_OVERFLOW };
    }
    let neg = (a < 0) != (b < 0);
    let (ua, ub) = (a.unsigned_abs(), b.unsigned_abs());
    // floor(ua 2^32 / ub) >= 2^63 exactly when ua >= ub 2^31.
    if ua >> 31 >= ub {
        return if neg { NEG_OVERFLOW } else { POS_OVERFLOW };
    }
    let s = ub.leading_zeros();
    let d = ub << s;
    // n = ua 2^(32 + s) < d 2^63 < 2^127 (from the test above): the
    // quotient floor(n / d) has two digits.
    let n = u128::from(ua) << (32 + s);
    let (q1, r) = quotient_digit((n >> 96) as u64, (n >> 32) as u64, d);
    let (q0, _) = quotient_digit(r >> 32, (r << 32) | (n as u64 & 0xFFFF_FFFF), d);
    let q = ((u64::from(q1) << 32) | u64::from(q0)) as i64; // < 2^63
    if neg {
        -q
    } else {
        q
    }
}

/// `floor((u1 2^32 + u0) / v)` for `u1 < v` and `v >= 2^31` (the quotient
/// fits in 32 bits), by two digits in base `2^16`, each from one `32 / 32`
/// division (`udiv` on a Cortex-M3, one instruction) by the top half of `v`
/// and at most two corrections (Knuth, TAOCP vol. 2, 4.3.1, algorithm D,
/// the test of step D3; the same bound as in [`quotient_digit`]). Used
/// instead of the compiler's `u64 / u64` (a library call, a loop).
#[inline(always)]
fn div_64_32(u1: u32, u0: u32, v: u32) -> u32 {
    const B: u32 = 1 << 16;
    // The top bit of v is set: vn1 >= 2^15 (the OR says so to the compiler,
    // so that no division-by-zero path remains).
    let (vn1, vn0) = ((v >> 16) | 0x8000, v & 0xFFFF);
    let (un1, un0) = (u0 >> 16, u0 & 0xFFFF);
    // Each estimate below is at least the digit and at most 2 above it; a
    // correction is due while it is >= B or its product with vn0 exceeds
    // the remainder's next digits (which cannot overflow once it is < B).
    let mut q1 = u1 / vn1;
    let mut rhat = u1 - q1 * vn1;
    for _ in 0..2 {
        if q1 >= B || q1 * vn0 > (rhat << 16) + un1 {
            q1 -= 1;
            rhat += vn1;
            if rhat >= B {
                break;
            }
        } else {
            break;
        }
    }
    // The partial remainder (u1 u0's top 48 bits minus q1 v) is below v.
    let un21 = (u1 << 16)
        .wrapping_add(un1)
        .wrapping_sub(q1.wrapping_mul(v));
    let mut q0 = un21 / vn1;
    let mut rhat = un21 - q0 * vn1;
    for _ in 0..2 {
        if q0 >= B || q0 * vn0 > (rhat << 16) + un0 {
            q0 -= 1;
            rhat += vn1;
            if rhat >= B {
                break;
            }
        } else {
            break;
        }
    }
    (q1 << 16) + q0
}

/// One digit of [`div`]'s long division: `floor(t / d)` and the remainder,
/// for `t = hi 2^64 + lo` (only the low 32 bits of `hi` count) below
/// `d 2^32`, `d` normalised (top bit set).
///
/// The estimate `floor(t_top / d1)` from the top 64 bits of `t` and the top
/// 32 bits `d1` of `d` (`u32::MAX` when `t`'s top digit equals `d1`) is at
/// least the digit and at most 2 above it (Knuth, TAOCP vol. 2, 4.3.1,
/// Theorem B, for a normalised divisor); each correction adds `d` back to the
/// negative remainder.
#[inline(always)]
fn quotient_digit(hi: u64, lo: u64, d: u64) -> (u32, u64) {
    let t2 = hi as u32;
    let d1 = (d >> 32) as u32;
    let mut digit = if t2 >= d1 {
        u32::MAX
    } else {
        div_64_32(t2, (lo >> 32) as u32, d1)
    };
    let t = (u128::from(t2) << 64) | u128::from(lo);
    let prod = u128::from(umul_32(digit, d as u32)) + (u128::from(umul_32(digit, d1)) << 32);
    // t - digit d lies in (-2d, d): the wrapped difference as i128 is exact.
    let mut r = t.wrapping_sub(prod) as i128;
    for _ in 0..2 {
        if r < 0 {
            digit = digit.wrapping_sub(1);
            r += i128::from(d);
        }
    }
    (digit, r as u64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const LSB: f64 = 1.0 / 4_294_967_296.0;

    fn q(x: f64) -> i64 {
        libm::round(x / LSB) as i64
    }
    fn p2(e: i32) -> f64 {
        libm::ldexp(1.0, e)
    }

    #[test]
    fn mul_rounds_and_saturates() {
        assert_eq!(mul(q(1.5), q(-2.0)), q(-3.0));
        assert_eq!(mul(q(1e5), q(1e5)), POS_OVERFLOW);
        assert_eq!(mul(q(-1e5), q(1e5)), NEG_OVERFLOW);
        assert_eq!(mul(i64::MIN, i64::MIN), POS_OVERFLOW);
        assert_eq!(mul(1, q(0.5)), 1); // 0.5 LSB rounds up
        assert_eq!(mul(-1, q(0.5)), 0); // -0.5 LSB rounds up
    }

    /// `trunc(a 2^32 / b)` saturated, by the 128-bit division.
    fn div_reference(a: i64, b: i64) -> i64 {
        if b == 0 {
            return if a > 0 { POS_OVERFLOW } else { NEG_OVERFLOW };
        }
        let q = (i128::from(a) << 32) / i128::from(b);
        q.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64
    }

    #[test]
    fn div_equals_the_128_bit_quotient_at_the_edges() {
        let edges = [
            0,
            1,
            -1,
            2,
            3,
            i64::MAX,
            i64::MIN,
            i64::MIN + 1,
            i64::MAX - 1,
            1 << 31,
            (1 << 31) - 1,
            1 << 32,
            (1 << 32) + 1,
            1 << 62,
            i64::MAX - (1 << 31) + 1,
            0x7FFF_FFFF_0000_0000,
            0x8000_0000_FFFF_FFFF_u64 as i64,
            0xFFFF_FFFF,
            q(1e-3),
            q(3.0),
        ];
        for &a in &edges {
            for &b in &edges {
                for (a, b) in [
                    (a, b),
                    (a.wrapping_neg(), b),
                    (a, b.wrapping_neg()),
                    (a, b >> 1),
                    (a >> 1, b),
                ] {
                    assert_eq!(div(a, b), div_reference(a, b), "div({a}, {b})");
                }
            }
        }
    }

    #[test]
    fn div_truncates_and_saturates() {
        assert_eq!(div(q(1.0), q(4.0)), q(0.25));
        assert_eq!(div(q(-3.0), q(2.0)), q(-1.5));
        assert_eq!(div(q(1e9), q(1e-3)), POS_OVERFLOW);
        assert_eq!(div(q(-1e9), q(1e-3)), NEG_OVERFLOW);
        assert_eq!(div(q(1.0), 0), POS_OVERFLOW);
        assert_eq!(div(q(-1.0), 0), NEG_OVERFLOW);
        assert_eq!(div(0, 0), NEG_OVERFLOW);
        assert_eq!(div(1, q(3.0)), 0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn mul_random(a in any::<i64>(), b in any::<i64>()) {
            let exact = (i128::from(a) * i128::from(b) + (1 << 31)) >> 32;
            let want = exact.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64;
            prop_assert_eq!(mul(a, b), want);
        }

        /// Bit for bit the truncated quotient of the 128-bit division (the
        /// method before the long division), with operands of every
        /// magnitude (random shifts) and divisors near the saturation edge.
        #[test]
        fn div_equals_the_128_bit_quotient(
            a in any::<i64>(),
            b in any::<i64>(),
            sa in 0u32..64,
            sb in 0u32..64,
            near in any::<bool>(),
        ) {
            let a = a >> sa;
            let b = if near { (a >> 31).saturating_add(b >> 60) } else { b >> sb };
            prop_assert_eq!(div(a, b), div_reference(a, b));
        }

        /// Both paths of [`mul`] (factors below and above `2^47`, random
        /// shifts), bit for bit the rounded exact product.
        #[test]
        fn mul_equals_the_exact_product_at_every_magnitude(
            a in any::<i64>(),
            b in any::<i64>(),
            sa in 0u32..64,
            sb in 0u32..64,
        ) {
            let (a, b) = (a >> sa, b >> sb);
            let exact = (i128::from(a) * i128::from(b) + (1 << 31)) >> 32;
            let want = exact.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64;
            prop_assert_eq!(mul(a, b), want);
        }

        /// The `64 / 32` digit division against `u64`'s, with divisors
        /// near both ends of `[2^31, 2^32)` and numerators up to the bound.
        #[test]
        fn div_64_32_equals_u64_division(
            u in any::<u64>(),
            v in any::<u32>(),
            edge in 0u32..4,
        ) {
            let v = match edge {
                0 => v | 0x8000_0000,
                1 => 0x8000_0000 | (v & 0xFF),
                2 => u32::MAX - (v & 0xFF),
                _ => (v | 0x8000_0000) & 0xFFFF_0000,
            };
            let u1 = ((u >> 32) as u32) % v;
            let want = ((u64::from(u1) << 32) | (u & 0xFFFF_FFFF)) / u64::from(v);
            prop_assert_eq!(u64::from(div_64_32(u1, u as u32, v)), want);
            let top = v - 1;
            let want = ((u64::from(top) << 32) | (u & 0xFFFF_FFFF)) / u64::from(v);
            prop_assert_eq!(u64::from(div_64_32(top, u as u32, v)), want);
        }

        /// The ARMv6-M products (feature `armv6m`) against `u64`'s and
        /// `i64`'s, over every magnitude (tested in every build).
        #[test]
        fn the_16_bit_products_are_exact(
            a in any::<u32>(),
            b in any::<u32>(),
            h in any::<i16>(),
            sa in 0u32..32,
        ) {
            let a = a >> sa;
            prop_assert_eq!(umul_32_halves(a, b), u64::from(a) * u64::from(b));
            prop_assert_eq!(umul_32_halves(u32::MAX, b), u64::from(u32::MAX) * u64::from(b));
            prop_assert_eq!(smul_16_32(i32::from(h), b), i64::from(h) * i64::from(b));
            let (sa, sb) = (a as i32, b as i32);
            prop_assert_eq!(smul_32_halves(sa, sb), i64::from(sa) * i64::from(sb));
            prop_assert_eq!(smul_32_halves(i32::MIN, sb), i64::from(i32::MIN) * i64::from(sb));
            prop_assert_eq!(smul_32_halves(i32::MIN, i32::MIN), 1 << 62);
            prop_assert_eq!(smul_16_32(-32768, b), -32768 * i64::from(b));
            prop_assert_eq!(smul_16_32(32767, u32::MAX), 32767 * i64::from(u32::MAX));
        }

        #[test]
        fn div_random(a in any::<i64>(), b in any::<i64>()) {
            let got = div(a, b);
            if b != 0 {
                let exact = (a as f64 / b as f64) * p2(32);
                if exact.abs() < 9.2e18 {
                    // Truncation: below 1 LSB; f64's rounding of the
                    // quotient: 2^-52 relative.
                    prop_assert!((got as f64 - exact).abs() <= 1.0 + exact.abs() * 2.3e-16);
                } else {
                    prop_assert!(got == POS_OVERFLOW || got == NEG_OVERFLOW || got.abs() > 9.1e18 as i64);
                }
            }
        }
    }
}
