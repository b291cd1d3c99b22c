//! Integer kernels of [`Q32`](super::Q32): `log2`, `exp2`, `sqrt`,
//! `sin_cos`, and (in `arith.rs`) the multiplication and the division, on
//! the raw bits of a signed Q32.32 number
//! (`i64`, value `bits / 2^32`).
//!
//! No floating-point operation is used (a Cortex-M3 has no FPU: every `f32`
//! or `f64` operation would be a soft-float call); only integer additions,
//! shifts, `32 x 32 -> 64` products, the 64-bit integer square root, one
//! `64 / 32` division per quotient digit of the division (from `32 / 32`
//! ones), and `i128` arithmetic for the range reduction of `sin_cos` and the
//! rare wide sums of the multiplication (no 128-bit division).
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

mod arith;
pub use arith::{div, mul};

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
    ((arith::smul_32(a, b) + (1 << 30)) >> 31) as i32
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
    let prod = arith::umul_32(m, LOG2_RECIP[i]);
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
            // Checked stepping: the top binade ends at i64::MAX, where
            // `x + step` would overflow (a panic in a debug build).
            let end = lo.saturating_mul(2);
            let mut x = lo;
            loop {
                check_log2(x);
                match x.checked_add(step) {
                    Some(next) if next < end => x = next,
                    _ => break,
                }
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
            // Checked stepping: the top binade ends at i64::MAX, where
            // `x + step` would overflow (a panic in a debug build).
            let end = lo.saturating_mul(2);
            let mut x = lo;
            loop {
                check_sqrt(x);
                match x.checked_add(step) {
                    Some(next) if next < end => x = next,
                    _ => break,
                }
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





    }
}
