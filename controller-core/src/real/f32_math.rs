//! Single-precision `exp2` and `sin_cos` computed in `f32` only, for the
//! [`Real`](super::Real) implementation of `f32`.
//!
//! `libm`'s `exp2f` and `sincosf` (musl/FreeBSD heritage) evaluate their
//! kernels in `f64`; on a single-precision FPU (Cortex-M4F) every `f64`
//! operation is a soft-float call, about 80 % of a controller step. These
//! kernels use `f32` additions and multiplications and integer bit
//! manipulation only, so they run on the FPU and give the same bits on every
//! IEEE 754 target (no fused multiply-add is used, none is generated).
//! `log2f` of `libm` is already pure `f32` (FreeBSD `e_log2f.c`) and is kept;
//! the square root is in [`sqrt`].
//!
//! **Error bounds.** `u = 2^-24` is the unit roundoff of `f32`; every `f32`
//! operation returns the exact result times `(1 + d)`, `|d| <= u`; an `ulp`
//! of a result `y` with `2^e <= |y| < 2^(e+1)` is `2^(e-23)`, which exceeds
//! `u |y|`. The bounds below are sums of the worst case of each rounding and
//! of the truncation of each series; the tests (`tests` below) check them as
//! stated over dense grids and random inputs against `f64` `libm` (whose own
//! error, below `1e-16` relative, is negligible at this scale).
// The one exception to the workspace's `unsafe_code = "deny"`: `sqrt` issues
// `vsqrt.f32` by inline assembly (`core::arch::asm!` is `unsafe`), because
// stable Rust offers no other way to the instruction on a Cortex-M4F (see
// `sqrt`'s documentation); the block states its safety argument.
#![allow(unsafe_code)]

/// `1.5 * 2^23`: adding and subtracting it rounds an `|x| < 2^22` to the
/// nearest integer (ties to even), exactly.
const ROUND_SHIFTER: f32 = 12_582_912.0;

/// `ln(2)^k / k!` for `k = 1..=7`, rounded to `f32`: the Taylor series of
/// `2^r = exp(r ln 2)`.
const EXP2_C: [f32; 7] = [
    f32::from_bits(0x3f31_7218), // 6.931_472e-1
    f32::from_bits(0x3e75_fdf0), // 2.402_265e-1
    f32::from_bits(0x3d63_5847), // 5.550_411e-2
    f32::from_bits(0x3c1d_955b), // 9.618_129e-3
    f32::from_bits(0x3aae_c3ff), // 1.333_356e-3
    f32::from_bits(0x3921_8489), // 1.540_353e-4
    f32::from_bits(0x377f_e5fe), // 1.525_273e-5
];

/// `2^x` in `f32` arithmetic.
///
/// Method: `x = n + r` with `n` the nearest integer (exact) and
/// `|r| <= 1/2`; `2^r` by its Taylor polynomial of degree 7 in Horner form,
/// `1 + r (c1 + r (c2 + ... + r c7))`, `c_k = ln(2)^k / k!` rounded to `f32`
/// (computed to 200 bits and rounded); then the exact scaling by `2^n`
/// through the exponent bits (in two factors when `2^n` is not a normal
/// `f32`, so that a subnormal result is rounded once).
///
/// Error, normal results: truncation `(ln(2)/2)^8 / 8! * sqrt(2) < 7.3e-9`
/// (below 0.17 ulp); the Horner sum `q = c1 + r (...)` carries at most
/// `2.5 u` relative error (the coefficients' rounding included), `y = r q`
/// at most `3.5 u`, and `1 + y` one more rounding. For `r >= 0`
/// (`1 <= 2^r < sqrt 2`, `|y| <= 0.415`, ulp `2u`): `3.5 u * 0.415 + u` =
/// 1.23 ulp; for `r < 0` (`1/sqrt 2 <= 2^r < 1`, `|y| <= 0.293`, ulp `u`):
/// `3.5 u * 0.293 + u/2` = 1.53 ulp; with the truncation, **at most 2 ulp**
/// (subnormal results: half an ulp more for the rounding of the scaling,
/// **at most 2.5 ulp** of the subnormal spacing). Exact at every integer `x`
/// in the normal range. Measured by the tests: see `docs/performance.md`.
///
/// Special values: `exp2(-inf) = 0` (so `|0|^p = 0` in
/// [`pow_from_log2`](super::pow_from_log2)), `exp2(+inf) = +inf`, NaN in
/// NaN out, overflow to `+inf` from `x >= 128`, underflow to `0` below -150.
#[inline]
pub fn exp2(x: f32) -> f32 {
    if x >= 128.0 {
        return f32::INFINITY;
    }
    if x < -160.0 {
        return 0.0;
    }
    // |x| <= 160: the shifter rounds exactly; r = x - n is exact.
    let nf = (x + ROUND_SHIFTER) - ROUND_SHIFTER;
    let r = x - nf;
    let c = &EXP2_C;
    let q = c[0] + r * (c[1] + r * (c[2] + r * (c[3] + r * (c[4] + r * (c[5] + r * c[6])))));
    let p = 1.0 + r * q;
    // NaN gives nf = NaN and n = 0: the NaN propagates through p.
    let n = nf as i32;
    if n > 127 {
        // n = 128 (x in [127.5, 128)): 2^127 * 2, overflowing when it must.
        p * pow2i(n - 1) * 2.0
    } else if n < -126 {
        // 2^(n+64) is normal for n >= -160; one rounding into the subnormals.
        p * pow2i(n + 64) * f32::from_bits(0x1f80_0000) // 2^-64
    } else {
        p * pow2i(n)
    }
}

/// `2^n` for `-126 <= n <= 127`, from the exponent bits (exact).
#[inline(always)]
fn pow2i(n: i32) -> f32 {
    // In range by the callers; the mask keeps any other value a finite f32.
    f32::from_bits((((n + 127) as u32) & 0xff) << 23)
}

/// `pi/2 = PIO2[0] + PIO2[1] + PIO2[2] + PIO2[3]` to about `2^-68`: the first
/// three have 12 significant bits (so `k * PIO2[i]` is exact for `k < 2^12`),
/// the last is the rest rounded to `f32` (remainder `2.0e-21`). Computed to
/// 200 bits.
const PIO2: [f32; 4] = [
    f32::from_bits(0x3fc9_1000), //  1.570_800_8
    f32::from_bits(0xb695_7000), // -4.453_585e-6
    f32::from_bits(0xb06f_5000), // -8.706_138e-10
    f32::from_bits(0x298c_234c), //  6.223_372e-14
];

/// `2/pi` rounded to `f32`.
const FRAC_2_PI: f32 = f32::from_bits(0x3f22_f983);

/// Largest `|x|` of the `f32` path of [`sin_cos`]: `k = round(x 2/pi) < 2^12`.
pub const SIN_COS_FAST_LIMIT: f32 = 4096.0;

/// `(-1)^k / (2k+1)!`, `k = 1..=4`, rounded to `f32`: Taylor series of
/// `sin r / r - 1` in `r^2`.
const SIN_C: [f32; 4] = [
    f32::from_bits(0xbe2a_aaab), // -1/3!
    f32::from_bits(0x3c08_8889), //  1/5!
    f32::from_bits(0xb950_0d01), // -1/7!
    f32::from_bits(0x3638_ef1d), //  1/9!
];

/// `(-1)^k / (2k)!`, `k = 2..=5`, rounded to `f32` (the `r^2` term, `-1/2`,
/// is exact): Taylor series of `cos r`.
const COS_C: [f32; 4] = [
    f32::from_bits(0x3d2a_aaab), //  1/4!
    f32::from_bits(0xbab6_0b61), // -1/6!
    f32::from_bits(0x37d0_0d01), //  1/8!
    f32::from_bits(0xb493_f27e), // -1/10!
];

/// `(sin x, cos x)` in `f32` arithmetic for `|x| < 4096`
/// ([`SIN_COS_FAST_LIMIT`]); `libm::sincosf` beyond (and for NaN and
/// infinities), which is correct there but computes in `f64`.
///
/// Method: `k = round(x 2/pi)` (`|k| < 2^12`) and the Cody-Waite reduction
/// `r = (((x - k P0) - k P1) - k P2) - k P3` with the split `pi/2` of the
/// constant `PIO2` (three 12-bit parts and an `f32` rest); then
/// `sin r = r + r z S(z)` and `cos r = 1 - z/2 + z^2 C(z)`, `z = r^2`, with the Taylor coefficients up to `r^9` and `r^10` rounded
/// to `f32`, and the quadrant `k mod 4` selecting and negating them.
///
/// Error (`|r| <= pi/4` up to a few ulp when `k` is off by one at a quadrant
/// boundary): `x - k P0` is exact (Sterbenz), and so is each further step
/// whenever `|r|` is small against the term subtracted; otherwise each step
/// rounds by at most `u` relative to a value within `4e-4` of `r`; the
/// rounding of `k P3` and the rest of `pi/2` add below `2.2e-17` absolute,
/// under `0.1 u |r|` because `|r| >= 4.18e-9` for every `f32` with
/// `|x| < 4096` (found by checking the nearest `f32`s of every multiple of
/// `pi/2` there). So the reduced argument has a relative error of at most
/// `3.1 u`. Series truncation: `|r|^10 / 11! < 2.3e-9` relative for `sin`,
/// `|r|^12 / 12! < 1.2e-10` for `cos`. Polynomial roundings: `sin` `0.44`
/// ulp and `0.5` for the final sum; `cos` `0.36` ulp for `z/2` and the higher
/// terms, `0.5` for the final sum, and `sin(r) * 3.1 u |r| <= 1.72 u` from the
/// reduction. Hence **`sin` at most 4.5 ulp and `cos` at most 3 ulp** (of
/// the result of each quadrant's function, i.e. `sin r` or `cos r`, up to
/// sign). Measured by the tests: see `docs/performance.md`.
#[inline]
pub fn sin_cos(x: f32) -> (f32, f32) {
    if x.abs() < SIN_COS_FAST_LIMIT {
        sin_cos_reduced(x)
    } else {
        libm::sincosf(x)
    }
}

/// [`sin_cos`] for `|x| < SIN_COS_FAST_LIMIT`.
#[inline]
fn sin_cos_reduced(x: f32) -> (f32, f32) {
    let kf = (x * FRAC_2_PI + ROUND_SHIFTER) - ROUND_SHIFTER;
    let r = x - kf * PIO2[0];
    let r = r - kf * PIO2[1];
    let r = r - kf * PIO2[2];
    let r = r - kf * PIO2[3];
    let z = r * r;
    let s = r + r * (z * (SIN_C[0] + z * (SIN_C[1] + z * (SIN_C[2] + z * SIN_C[3]))));
    let c = 1.0 + z * (-0.5 + z * (COS_C[0] + z * (COS_C[1] + z * (COS_C[2] + z * COS_C[3]))));
    // |kf| < 2^12: the conversion is exact; two's complement & 3 is k mod 4.
    match (kf as i32) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The correctly rounded square root: one `vsqrt.f32` on an ARM hard-float
/// target, `libm::sqrtf` (also correctly rounded, so the same bits)
/// elsewhere.
///
/// The instruction is issued by inline assembly on general registers:
/// stable Rust exposes no single-precision VFP register class for
/// `thumbv7em-none-eabihf` (its `sreg` class requires the `vfp2` feature,
/// which implies double precision and is off on a Cortex-M4F), and
/// `f32::sqrt` is not in `core`. `s15` is saved and restored around it.
#[inline(always)]
pub fn sqrt(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        let bits: u32;
        // SAFETY: the assembly reads and writes only the named general
        // registers and s15, which it restores; no memory, no stack. Every
        // ARM hard-float (eabihf) target has a VFP unit with `vsqrt.f32`.
        unsafe {
            core::arch::asm!(
                "vmov {save}, s15",
                "vmov s15, {x}",
                "vsqrt.f32 s15, s15",
                "vmov {y}, s15",
                "vmov s15, {save}",
                x = in(reg) x.to_bits(),
                y = lateout(reg) bits,
                save = out(reg) _,
                options(pure, nomem, nostack),
            );
        }
        f32::from_bits(bits)
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    {
        libm::sqrtf(x)
    }
}

#[cfg(test)]
mod tests {
    //! The stated bounds, checked as stated: the tolerances are the bounds of
    //! the doc comments, not measured values.
    use super::*;
    use proptest::prelude::*;
    extern crate std;
    use std::println;

    /// The bound of [`exp2`] for normal and for subnormal results (ulp).
    const EXP2_ULP: f64 = 2.0;
    const EXP2_SUBNORMAL_ULP: f64 = 2.5;
    /// The bounds of [`sin_cos`] (ulp).
    const SIN_ULP: f64 = 4.5;
    const COS_ULP: f64 = 3.0;

    /// The spacing of `f32` at the exact value `y` (subnormal spacing below
    /// `2^-126`).
    fn ulp(y: f64) -> f64 {
        let a = y.abs();
        if a < f64::from(f32::MIN_POSITIVE) {
            return 2f64.powi(-149);
        }
        let e = libm::floor(libm::log2(a));
        // Correct a log2 rounded across a power of two.
        let e = if 2f64.powf(e) > a { e - 1.0 } else { e };
        2f64.powf(e - 23.0)
    }

    /// `|got - exact| / ulp(exact)`.
    fn ulp_err(got: f32, exact: f64) -> f64 {
        (f64::from(got) - exact).abs() / ulp(exact)
    }

    fn exp2_err(x: f32) -> f64 {
        ulp_err(exp2(x), libm::exp2(f64::from(x)))
    }

    fn exp2_bound(x: f32) -> f64 {
        if libm::exp2(f64::from(x)) < f64::from(f32::MIN_POSITIVE) {
            EXP2_SUBNORMAL_ULP
        } else {
            EXP2_ULP
        }
    }

    /// `(sin error, cos error)` in ulp of each exact value.
    fn sin_cos_err(x: f32) -> (f64, f64) {
        let (s, c) = sin_cos(x);
        let xd = f64::from(x);
        (ulp_err(s, libm::sin(xd)), ulp_err(c, libm::cos(xd)))
    }

    /// Every `step`-th `f32` from `lo` up to `hi` (both positive).
    fn f32s(lo: f32, hi: f32, step: u32) -> impl Iterator<Item = f32> {
        (lo.to_bits()..hi.to_bits())
            .step_by(step as usize)
            .map(f32::from_bits)
    }

    /// Dense grids over the domain the controllers use (`exp2` of
    /// `p log2|e|` and `-|x| log2 e`: below 0 down to the underflow, and up
    /// to a few tens) and of the whole finite range of results: every
    /// `f32` with stride 61 in `[2^-30, 160]` of both signs (below 128), and the grid
    /// `k / 4096` over `[-160, 128)`.
    #[test]
    fn exp2_within_bound_on_dense_grids() {
        let mut worst: (f64, f32) = (0.0, 0.0);
        let grid = (-160 * 4096..128 * 4096).map(|k| k as f32 / 4096.0);
        let bits = f32s(9.313_226e-10, 160.0, 61)
            .flat_map(|x| [x, -x])
            .filter(|&x| x < 128.0);
        for x in grid.chain(bits) {
            let e = exp2_err(x);
            assert!(e <= exp2_bound(x), "exp2({x:e}) off by {e} ulp");
            if e > worst.0 {
                worst = (e, x);
            }
        }
        println!("exp2: max {:.3} ulp at {:e}", worst.0, worst.1);
    }

    #[test]
    fn exp2_special_values() {
        assert_eq!(exp2(f32::NEG_INFINITY), 0.0);
        assert_eq!(exp2(f32::INFINITY), f32::INFINITY);
        assert!(exp2(f32::NAN).is_nan());
        assert_eq!(exp2(128.0), f32::INFINITY);
        assert_eq!(exp2(-200.0), 0.0);
        assert_eq!(exp2(-149.0), f32::from_bits(1));
        for n in -149..128 {
            assert_eq!(exp2(n as f32), libm::exp2(f64::from(n)) as f32, "2^{n}");
        }
        assert!(exp2(127.999_99).is_finite());
    }

    /// Every `f32` with stride 17 in `[2^-30, 64)` of both signs (the joint
    /// angles of the controllers and far beyond), a stride-4099 sweep up to
    /// the fast path's limit, and the three nearest `f32`s of every
    /// multiple of `pi/2` below it (the hardest cases of the reduction).
    #[test]
    fn sin_cos_within_bound_on_dense_grids() {
        let mut worst = (0.0_f64, 0.0_f32, 0.0_f64, 0.0_f32);
        let near = (1..2608).flat_map(|k| {
            let x = (f64::from(k) * core::f64::consts::FRAC_PI_2) as f32;
            [-1_i32, 0, 1].map(|d| f32::from_bits(x.to_bits().wrapping_add_signed(d)))
        });
        let xs = f32s(9.313_226e-10, 64.0, 17)
            .chain(f32s(64.0, SIN_COS_FAST_LIMIT, 4099))
            .chain(near)
            .filter(|x| x.abs() < SIN_COS_FAST_LIMIT)
            .flat_map(|x| [x, -x]);
        for x in xs {
            let (es, ec) = sin_cos_err(x);
            assert!(es <= SIN_ULP, "sin({x:e}) off by {es} ulp");
            assert!(ec <= COS_ULP, "cos({x:e}) off by {ec} ulp");
            if es > worst.0 {
                (worst.0, worst.1) = (es, x);
            }
            if ec > worst.2 {
                (worst.2, worst.3) = (ec, x);
            }
        }
        println!(
            "sin: max {:.3} ulp at {:e}; cos: max {:.3} ulp at {:e}",
            worst.0, worst.1, worst.2, worst.3
        );
    }

    #[test]
    fn sin_cos_small_and_outside_the_fast_path() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(1e-30), (1e-30, 1.0));
        for x in [4096.0, -5000.5, 1e9, f32::MAX] {
            assert_eq!(sin_cos(x), libm::sincosf(x));
        }
        let (s, c) = sin_cos(f32::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f32::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn sqrt_is_correctly_rounded() {
        for x in f32s(1e-40, 1e30, 100_003) {
            let r = sqrt(x);
            // Correct rounding: r^2 brackets x closer than its neighbours'.
            let d = |y: f32| (f64::from(y) * f64::from(y) - f64::from(x)).abs();
            let up = f32::from_bits(r.to_bits() + 1);
            let down = f32::from_bits(r.to_bits() - 1);
            assert!(d(r) <= d(up) && d(r) <= d(down), "sqrt({x:e}) = {r:e}");
        }
        assert_eq!(sqrt(0.0), 0.0);
        assert!(sqrt(-1.0).is_nan());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn exp2_random(x in -160.0_f32..128.0) {
            let e = exp2_err(x);
            prop_assert!(e <= exp2_bound(x), "exp2({:e}) off by {} ulp", x, e);
        }

        #[test]
        fn sin_cos_random(x in -SIN_COS_FAST_LIMIT..SIN_COS_FAST_LIMIT) {
            let (es, ec) = sin_cos_err(x);
            prop_assert!(es <= SIN_ULP, "sin({:e}) off by {} ulp", x, es);
            prop_assert!(ec <= COS_ULP, "cos({:e}) off by {} ulp", x, ec);
        }

        #[test]
        fn sin_cos_random_small(x in -8.0_f32..8.0) {
            let (es, ec) = sin_cos_err(x);
            prop_assert!(es <= SIN_ULP && ec <= COS_ULP, "{:e}: {} {}", x, es, ec);
        }
    }
}
