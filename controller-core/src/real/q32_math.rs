//! Integer kernels of [`Q32`](super::Q32): `log2`, `exp2`, `sqrt`,
//! `sin_cos` and the division, on the raw bits of a signed Q32.32 number
//! (`i64`, value `bits / 2^32`).
//!
//! No floating-point operation is used (a Cortex-M3 has no FPU: every `f32`
//! or `f64` operation would be a soft-float call); only integer additions,
//! shifts, `32 x 32 -> 64` products, the 64-bit integer square root, one
//! `64 / 32` division per quotient digit of the division, and `i128`
//! additions (no 128-bit product or division).
//!
//! **Format.** `2^-32 = 2.33e-10` is one LSB; the range is
//! `[-2^31, 2^31 - 2^-32]`. The two extreme bit patterns `i64::MIN` and
//! `i64::MAX` stand for an overflow (the analogue of `-inf`/`+inf`, also of
//! NaN): results that leave the range saturate there, and
//! [`Q32::is_finite`](super::Q32) reports them.
//!
//! **Error bounds** (absolute, in LSB, or relative, as stated per kernel):
//! sums of the worst case of each truncation of the series and each rounding
//! of a table entry or a fixed-point product; the tests below check them
//! against `f64` `libm` (error below `1e-16` relative, negligible here) over
//! dense grids and random inputs across the stated ranges.

/// Smallest result bit pattern: overflow below the range, `log2 0`, NaN.
pub const NEG_OVERFLOW: i64 = i64::MIN;
/// Largest result bit pattern: overflow above the range.
pub const POS_OVERFLOW: i64 = i64::MAX;

/// `ceil(2^31 / (1 + i/32))` (Q1.31): the reciprocals that bring a mantissa
/// `m` in `[1 + i/32, 1 + (i+1)/32)` to `m r` in `[1, 1 + 1/32 + 2^-31)`.
const LOG2_RECIP: [u32; 32] = [
    2147483648, 2082408386, 2021161081, 1963413622, 1908874354, 1857283156, 1808407283, 1762037866,
    1717986919, 1676084799, 1636178018, 1598127366, 1561806290, 1527099484, 1493901669, 1462116527,
    1431655766, 1402438301, 1374389535, 1347440721, 1321528399, 1296593901, 1272582903, 1249445032,
    1227133514, 1205604856, 1184818565, 1164736894, 1145324613, 1126548799, 1108378658, 1090785346,
];

/// `-log2(LOG2_RECIP[i] / 2^31)` in Q0.32, rounded to nearest (of the
/// rounded reciprocal, so the identity `log2 m = log2(m r) - log2 r` holds
/// exactly up to this rounding).
const LOG2_TABLE: [u32; 32] = [
    0, 190671291, 375650041, 555266327, 729822323, 899595352, 1064840560, 1225793193, 1382670637,
    1535674164, 1684990499, 1830793181, 1973243775, 2112492959, 2248681475, 2381940978, 2512394807,
    2640158676, 2765341277, 2888044850, 3008365681, 3126394545, 3242217132, 3355914414, 3467562982,
    3577235367, 3685000312, 3790923030, 3895065445, 3997486426, 4098241942, 4197385305,
];

/// `(-1)^(k+1) log2(e) / k`, `k = 1..=6`, in Q2.30: the series of
/// `log2(1 + t)`.
const LOG2_SERIES: [i32; 6] = [
    1549082005, -774541002, 516360668, -387270501, 309816401, -258180334,
];

/// `2^(j/32)` in Q1.31, rounded to nearest.
const EXP2_TABLE: [u32; 32] = [
    2147483648, 2194507417, 2242560872, 2291666561, 2341847524, 2393127307, 2445529972, 2499080105,
    2553802834, 2609723834, 2666869345, 2725266179, 2784941738, 2845924021, 2908241642, 2971923842,
    3037000500, 3103502151, 3171459999, 3240905930, 3311872529, 3384393094, 3458501653, 3534232978,
    3611622603, 3690706840, 3771522796, 3854108391, 3938502376, 4024744348, 4112874773, 4202935003,
];

/// `ln 2` in Q0.32.
const LN2_Q32: u64 = 2977044472;
/// `1/2!, 1/3!, 1/4!` in Q0.32: the series of `e^a - 1`.
const EXP_SERIES: [u64; 3] = [2147483648, 715827883, 178956971];

/// `(-1)^k / (2k+1)!`, `k = 1..=5`, in Q1.31: the series of `sin r / r - 1`.
const SIN_SERIES: [i32; 5] = [-357913941, 17895697, -426088, 5918, -54];
/// `(-1)^k / (2k)!`, `k = 1..=6`, in Q1.31: the series of `(cos r - 1) / r^2`.
const COS_SERIES: [i32; 6] = [-1073741824, 89478485, -2982616, 53261, -592, 4];
/// `2/pi` in Q2.62.
const TWO_OVER_PI_Q62: i128 = 2935890503282001226;
/// `pi/2` in Q2.62.
const HALF_PI_Q62: i128 = 7244019458077122842;

/// `a b` for Q1.31 factors whose exact product is in `(-1, 1)` (every use
/// below: the series' arguments and partial sums are far smaller), rounded to
/// nearest.
#[inline(always)]
fn mul31(a: i32, b: i32) -> i32 {
    ((i64::from(a) * i64::from(b) + (1 << 30)) >> 31) as i32
}

/// `log2(x)` of a Q32.32 `x` (bits), in Q32.32; [`NEG_OVERFLOW`] for
/// `x <= 0` (`log2 0 = -inf`, and the analogue of NaN below 0).
///
/// Method: `x = 2^e m`, `m` in `[1, 2)` (the leading one's position, and the
/// next 31 bits as a Q1.31 mantissa); `m r_i = 1 + t` with the reciprocal
/// `r_i` of the interval `i` (the next 5 bits), `0 <= t < 1/32 + 2^-31`;
/// `log2 m = L_i + log2(1 + t)`, the series to `t^6` in Q2.30 (Horner), the
/// last product scaled to Q32.
///
/// Error: truncation of the series `log2(e) t^7 / 7 < 1.1e-11`; the
/// mantissa's truncation to 31 bits (inputs above `2^-1`) `log2(e) 2^-31`
/// = 2.9 LSB; `t`'s rounding `log2(e) 2^-33` = 0.72 LSB; the table's
/// rounding 0.5 LSB; the Horner sum's roundings, scaled by `t < 2^-5`,
/// below 0.3 LSB; the final product 0.5 LSB: **at most 5 LSB (1.2e-9)**
/// absolute, for every positive input.
#[inline]
pub fn log2(x: i64) -> i64 {
    if x <= 0 {
        return NEG_OVERFLOW;
    }
    let u = x as u64;
    let n = 63 - u.leading_zeros(); // 0..=62
    let m = if n >= 31 {
        (u >> (n - 31)) as u32
    } else {
        (u << (31 - n)) as u32
    };
    let i = ((m >> 26) & 31) as usize;
    // m r in [2^62, 2^62 (1 + 1/32) + 2^33): t in Q0.32, below 2^27 + 2.
    let prod = u64::from(m) * u64::from(LOG2_RECIP[i]);
    let t = ((prod - (1 << 62) + (1 << 29)) >> 30) as i64;
    let c = &LOG2_SERIES;
    let mut h = i64::from(c[5]);
    for &ck in c[..5].iter().rev() {
        h = i64::from(ck) + ((h * t) >> 32);
    }
    // h (Q2.30) times t (Q0.32) is Q.62; >> 30 gives Q32 (rounded).
    let poly = (h * t + (1 << 29)) >> 30;
    ((i64::from(n) - 32) << 32) + i64::from(LOG2_TABLE[i]) + poly
}

/// `2^y` of a Q32.32 `y` (bits), in Q32.32, rounded to nearest;
/// [`POS_OVERFLOW`] from `y >= 31` (beyond the range), `0` below `-32`.
///
/// Method: `y = k + j/32 + g` with the integer `k = floor(y)`, the table
/// index `j` (the next 5 bits) and `0 <= g < 1/32`; `2^g = e^a`, `a = g ln 2
/// < 0.0217`, by its series to `a^4` (Q0.32, Horner), times the table's
/// `2^(j/32)` (Q1.31), shifted by `k` with rounding.
///
/// Error: truncation `a^5 / 120 < 4.1e-11` relative; `a`'s rounding, the
/// series' roundings and the reduction of `2^g` to Q1.31 below `1.5 2^-31`
/// relative; the table `2^-32` relative: **at most `2^-30 |2^y|` + 0.5
/// LSB** (about 1 LSB up to `2^y = 2`, `1e-9` relative above).
#[inline]
pub fn exp2(y: i64) -> i64 {
    let k = y >> 32;
    if k >= 31 {
        return POS_OVERFLOW;
    }
    if k < -32 {
        return 0;
    }
    let f = y as u32;
    let j = (f >> 27) as usize;
    let g = u64::from(f & ((1 << 27) - 1));
    let a = (g * LN2_Q32 + (1 << 31)) >> 32; // Q0.32, < 2^27
    let c = &EXP_SERIES;
    let mut h = c[1] + ((a * c[2]) >> 32);
    h = c[0] + ((a * h) >> 32);
    h = (1 << 32) + ((a * h) >> 32); // Q1.32
    let p = (1 << 32) + ((a * h) >> 32); // 2^g in Q1.32, below 2^32 (1 + 2^-5)
    let p31 = (p + 1) >> 1; // Q1.31, below 2^32
    let mant = u64::from(EXP2_TABLE[j]) * p31; // Q2.62, below 2^63
    let sh = (30 - k) as u32; // 0..=62
    if sh == 0 {
        mant as i64
    } else {
        ((mant + (1 << (sh - 1))) >> sh) as i64
    }
}

/// `sqrt(x)` of a Q32.32 `x` (bits), in Q32.32; [`NEG_OVERFLOW`] for
/// `x < 0` (the analogue of NaN).
///
/// Method: `x 2^32 = m 2^(2e)` with `m` in `[2^62, 2^64)` (an even shift);
/// `r = isqrt(m)` in `[2^31, 2^32)` (truncated: `0 <= sqrt(m) - r < 1`),
/// then `r 2^e` (rounded when `e < 0`).
///
/// Error: `r`'s truncation is below `2^-31` relative; with the final
/// rounding, **at most `2^-31 sqrt(x)` + 0.5 LSB** (exact for perfect
/// squares representable in the format).
#[inline]
pub fn sqrt(x: i64) -> i64 {
    if x <= 0 {
        return if x == 0 { 0 } else { NEG_OVERFLOW };
    }
    let u = x as u64;
    let n = 63 - u.leading_zeros();
    let sh = (63 - n) & !1;
    let r = (u << sh).isqrt();
    // sqrt(x 2^32) = r 2^((32 - sh) / 2), with sh even.
    let e = (32 - sh as i32) / 2;
    if e >= 0 {
        (r << e) as i64
    } else {
        let s = (-e) as u32;
        ((r + (1 << (s - 1))) >> s) as i64
    }
}

/// `(sin x, cos x)` of a Q32.32 `x` (bits, radians), in Q32.32.
///
/// Method: `x = k pi/2 + r`, `k` the nearest integer to `x 2/pi` (`2/pi` in
/// Q2.62, `i128` product), `r = x - k pi/2` in Q2.62 (`pi/2` to 62 bits:
/// error `|k| 2^-63`, below 2^-32 for every `|x| < 2^30`), `|r| <= pi/4`
/// rounded to Q1.31; `sin r = r (1 + r^2 S(r^2))`, `cos r = 1 + r^2 C(r^2)`
/// with the Taylor polynomials to `r^11` and `r^12` (Horner in Q1.31), and
/// the quadrant `k mod 4`.
///
/// Error: truncation `(pi/4)^13 / 13! < 7e-12` (sin) and `(pi/4)^14 / 14!
/// < 4e-13` (cos); the reduction's rounding to Q1.31 (`2^-32`, carried
/// unchanged to `sin`, times `|sin r| <= 0.71` to `cos`); the Horner
/// roundings (half a Q1.31 unit each, six products, the later ones scaled
/// by `r^2 <= 0.62`) and the final scaling to Q32 by a shift (exact):
/// **at most 2.5e-9 absolute** (about 11 LSB) for `|x| < 2^30`.
#[inline]
pub fn sin_cos(x: i64) -> (i64, i64) {
    let xw = i128::from(x);
    let k = ((xw * TWO_OVER_PI_Q62 + (1 << 93)) >> 94) as i64;
    let r62 = (xw << 30) - i128::from(k) * HALF_PI_Q62;
    let r = ((r62 + (1 << 30)) >> 31) as i32; // Q1.31, |r| <= 0.786 + 2^-31
    let z = mul31(r, r);
    let sc = &SIN_SERIES;
    let mut hs = sc[4];
    for &c in sc[..4].iter().rev() {
        hs = c + mul31(z, hs);
    }
    let s = i64::from(r) + i64::from(mul31(mul31(r, z), hs));
    let cc = &COS_SERIES;
    let mut hc = cc[5];
    for &c in cc[..5].iter().rev() {
        hc = c + mul31(z, hc);
    }
    let c = (1 << 31) + i64::from(mul31(z, hc));
    // Q1.31 to Q32.32.
    let (s, c) = (s << 1, c << 1);
    match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `a b` of Q32.32 numbers (bits), rounded to nearest (ties up) and
/// saturated to the range. Four products of the 32-bit halves (`umull`,
/// `smull` and `mla` on a Cortex-M3, no 128-bit multiplication): exact up
/// to the final rounding (0.5 LSB).
///
/// When both factors are below `2^47` in magnitude (every quantity of the
/// control steps but a saturating torque, `docs/fixed-point.md`) the sum
/// cannot overflow and is formed in `i64`; otherwise in `i128` (additions
/// with carry) and clamped. Both paths give the same bits.
#[inline(always)]
pub fn mul(a: i64, b: i64) -> i64 {
    let (ah, al) = ((a >> 32) as i32, a as u32);
    let (bh, bl) = ((b >> 32) as i32, b as u32);
    // al bl < 2^64 - 2^33: the rounding term cannot overflow.
    let lo = (u64::from(al) * u64::from(bl) + (1 << 31)) >> 32;
    let hh = i64::from(ah) * i64::from(bh);
    let (m1, m2) = (i64::from(ah) * i64::from(bl), i64::from(al) * i64::from(bh));
    if i32::from(ah as i16) == ah && i32::from(bh as i16) == bh {
        // |ah|, |bh| <= 2^15: |hh 2^32| <= 2^62, |m1|, |m2| < 2^47, lo < 2^32.
        (hh << 32) + m1 + m2 + lo as i64
    } else {
        mul_wide_sum(hh, m1, m2, lo)
    }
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
/// `64 / 32` division, [`div_64_32`]) and corrected at most twice, with the exact partial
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
    let prod = u128::from(u64::from(digit) * (d & 0xFFFF_FFFF))
        + (u128::from(u64::from(digit) * u64::from(d1)) << 32);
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
#[allow(
    clippy::disallowed_methods,
    reason = "the tests compare against f64 libm"
)]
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
    fn v(b: i64) -> f64 {
        b as f64 * LSB
    }

    #[test]
    fn tables_match_their_definitions() {
        for i in 0..32 {
            let r = libm::ceil(p2(31) / (1.0 + i as f64 / 32.0));
            assert_eq!(LOG2_RECIP[i], r as u32, "recip {i}");
            let l = libm::round(-libm::log2(r / p2(31)) * p2(32));
            assert_eq!(LOG2_TABLE[i], l as u32, "log2 {i}");
            let e = libm::round(libm::exp2(i as f64 / 32.0) * p2(31));
            assert_eq!(EXP2_TABLE[i], e as u32, "exp2 {i}");
        }
        let fact = |n: u32| (1..=n).map(f64::from).product::<f64>();
        for (k, &c) in LOG2_SERIES.iter().enumerate() {
            let k = k as f64 + 1.0;
            let want = core::f64::consts::LOG2_E / k * if k % 2.0 == 1.0 { 1.0 } else { -1.0 };
            assert_eq!(c, libm::round(want * p2(30)) as i32);
        }
        for (k, &c) in SIN_SERIES.iter().enumerate() {
            let sgn = if k % 2 == 0 { -1.0 } else { 1.0 };
            let want = sgn / fact(2 * k as u32 + 3);
            assert_eq!(c, libm::round(want * p2(31)) as i32);
        }
        for (k, &c) in COS_SERIES.iter().enumerate() {
            let sgn = if k % 2 == 0 { -1.0 } else { 1.0 };
            let want = sgn / fact(2 * k as u32 + 2);
            assert_eq!(c, libm::round(want * p2(31)) as i32);
        }
        assert_eq!(
            LN2_Q32,
            libm::round(core::f64::consts::LN_2 * p2(32)) as u64
        );
        for (k, &c) in EXP_SERIES.iter().enumerate() {
            assert_eq!(c, libm::round(p2(32) / fact(k as u32 + 2)) as u64);
        }
        // 2/pi and pi/2 to 62 bits: f64 has 53, so check the leading bits
        // and the product (pi/2 * 2/pi = 1 to 2^-60).
        let prod = (TWO_OVER_PI_Q62 * HALF_PI_Q62) >> 62;
        assert!((prod - (1 << 62)).abs() < 8, "{prod}");
        assert_eq!(
            HALF_PI_Q62 >> 11,
            (core::f64::consts::FRAC_PI_2 * p2(51)) as i128
        );
    }

    /// 5 LSB: see [`log2`].
    fn check_log2(x: i64) {
        let want = libm::log2(v(x));
        let err = (v(log2(x)) - want).abs() / LSB;
        assert!(err <= 5.0, "log2({:e}): {err} LSB", v(x));
    }

    /// `2^-30` relative plus half an LSB (and `libm`'s own rounding of
    /// `2^y`, below 1e-16 relative): see [`exp2`].
    fn check_exp2(y: i64) {
        let want = libm::exp2(v(y));
        let err = (v(exp2(y)) - want).abs();
        let bound = want * p2(-30) + 0.5 * LSB;
        assert!(err <= bound, "exp2({}): {err:e} > {bound:e}", v(y));
    }

    fn check_sqrt(x: i64) {
        let want = libm::sqrt(v(x));
        let err = (v(sqrt(x)) - want).abs();
        let bound = want * p2(-31) + 0.5 * LSB;
        assert!(err <= bound, "sqrt({}): {err:e} > {bound:e}", v(x));
    }

    /// 2.5e-9: see [`sin_cos`].
    fn check_sin_cos(x: i64) {
        let (s, c) = sin_cos(x);
        let es = (v(s) - libm::sin(v(x))).abs();
        let ec = (v(c) - libm::cos(v(x))).abs();
        assert!(
            es <= 2.5e-9 && ec <= 2.5e-9,
            "sin_cos({}): {es:e} {ec:e}",
            v(x)
        );
    }

    #[test]
    fn log2_within_bound_on_every_octave() {
        // Every binade of the format, 4096 points each (dense in the
        // mantissa, the interval boundaries of the table included).
        for e in 0..63 {
            let lo = 1i64 << e;
            let step = (lo >> 12).max(1);
            let mut x = lo;
            while x < lo.saturating_mul(2) && x > 0 {
                check_log2(x);
                x += step;
            }
        }
        check_log2(i64::MAX);
        assert_eq!(log2(0), NEG_OVERFLOW);
        assert_eq!(log2(-5), NEG_OVERFLOW);
        assert_eq!(log2(q(1.0)), 0);
        assert_eq!(log2(q(8.0)), q(3.0));
    }

    #[test]
    fn exp2_within_bound_on_a_dense_grid() {
        let mut y = q(-32.0);
        while y < q(31.0) {
            check_exp2(y);
            y += q(1.0 / 2048.0) + 12345;
        }
        assert_eq!(exp2(q(0.0)), q(1.0));
        assert_eq!(exp2(q(-1.0)), q(0.5));
        assert_eq!(exp2(q(10.0)), q(1024.0));
        assert_eq!(exp2(q(31.0)), POS_OVERFLOW);
        assert_eq!(exp2(i64::MIN), 0);
    }

    #[test]
    fn sqrt_within_bound_and_exact_on_squares() {
        for e in 0..63 {
            let lo = 1i64 << e;
            let step = (lo >> 10).max(1);
            let mut x = lo;
            while x < lo.saturating_mul(2) && x > 0 {
                check_sqrt(x);
                x += step;
            }
        }
        for k in [0.25, 1.0, 4.0, 9.0, 1e6, 0.0625] {
            assert_eq!(sqrt(q(k)), q(libm::sqrt(k)), "sqrt({k})");
        }
        assert_eq!(sqrt(0), 0);
        assert_eq!(sqrt(-1), NEG_OVERFLOW);
    }

    #[test]
    fn sin_cos_within_bound_on_a_dense_grid() {
        let mut x = q(-50.0);
        while x < q(50.0) {
            check_sin_cos(x);
            x += q(1e-3) + 777;
        }
        check_sin_cos(q(1e6));
        check_sin_cos(q(-7e8));
        assert_eq!(sin_cos(0), (0, q(1.0)));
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
        fn log2_random(x in 1i64..i64::MAX) {
            check_log2(x);
        }

        #[test]
        fn exp2_random(y in q(-32.0)..q(31.0)) {
            check_exp2(y);
        }

        #[test]
        fn sqrt_random(x in 0i64..i64::MAX) {
            check_sqrt(x);
        }

        #[test]
        fn sin_cos_random(x in -q(1e4)..q(1e4)) {
            check_sin_cos(x);
        }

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
