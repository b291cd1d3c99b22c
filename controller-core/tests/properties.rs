//! Property tests of `controller-core` against its contract (SPEC sections 4
//! and 5, and the documentation of [`Controller::step`] and [`ParamError`]).
//!
//! Properties, each a proptest over random valid parameters, random nominal
//! models and random sequences of samples in a wide box of states:
//!
//! 1. finite torque, and no fault, from both controllers in `f32` and `f64`
//!    over [`STEPS`] samples in a row (every law: Paper, Corrected, Digital;
//!    every observer: Paper, Eso, None; with and without a torque limit);
//! 2. OFASTSMC exponents `p1`, `p2` lie in `[1/(1+kappa), 1]`, strictly below
//!    1 wherever the rounding of `1/(1 + kappa exp(-|x|))` allows it (see
//!    [`check_exponents`] for why the upper end is closed);
//! 3. adaptive gains never decrease and stay in the design ranges
//!    `Ofastsmc::design().k1_range`, `k2_range` (OFASTSMC; exactly
//!    `[K(0), K_max]` for the Paper and Corrected laws, `[min(K(0), cap),
//!    cap]` with `cap <= K_max` for the Digital law, see
//!    [`check_design_ranges`]) or `[0, K_max]` (AGITSMC); the gains reported
//!    are the ones before the update; `GAIN_LIMIT` is set exactly when a gain
//!    reached the upper end of its range; OFASTSMC's gains follow (8)
//!    bit-exactly with the design ranges and dead-zone;
//! 4. with a torque limit, `|torque_i| <= limit`; `SATURATED` is set exactly
//!    when some joint was clipped, and a clipped joint's gains (and AGITSMC
//!    integral) did not change in that step;
//! 5. a non-finite value in any single field of [`StepInput`] gives zero torque,
//!    a `NONFINITE_INPUT` fault and an untouched state (with the ESO too:
//!    its memory `eso` and `u_prev`), and is transparent to the following
//!    valid samples;
//! 6. the `f32` and `f64` controllers agree on the same (`f32`-representable)
//!    sample within a rounding-error bound derived in [`ofastsmc_envelope`]
//!    (with the Digital law's core width, smoothed core and capped gains),
//!    [`agitsmc_envelope`] and [`equivalent_envelope`];
//! 7. parameter validation names exactly the offending field (`NonFinite` for
//!    NaN and infinities, the right range for specific invalid values, the
//!    new fields `eso_omega`, `eso_rate_bound`, `loop_gain_bound` included),
//!    and the `Display` of the error spells the field and the range; the
//!    Digital law's `OutOfRange { field: "lambda" }` happens exactly when
//!    `loop_gain_bound * mu / ts <= lambda` ([`check_lambda_bound`]);
//! 8. the ESO ([`ObserverKind::Eso`]): finite torque and `tau_hat` and no
//!    fault over sequences, `tau_hat = 0` on the first step and `= d_hat`
//!    after each ([`check_eso_run`]); [`implicit_correction`] returns
//!    `|sigma| <= 1`, `sign e = sign w` or `e = 0`, `e = 0` iff `|w| <= c`,
//!    and solves its equation to a derived rounding tolerance
//!    ([`check_implicit`]); [`update`] drives `d_hat` to a constant
//!    disturbance on an exactly integrated momentum model within the steps
//!    derived from the double eigenvalue `1/(1 + omega Ts)`
//!    ([`check_eso_converges`]), and is exact one step after an error inside
//!    the implicit zone ([`check_eso_exact_in_zone`]);
//! 9. the Digital law: its design meets the sampled-loop bounds it documents
//!    ([`check_digital_design`]); s is finite over sequences, continuous
//!    across `|e1| = delta`, odd, and its slope at `e1 = 0` is the cubic's,
//!    below the design bound `(alpha1 + alpha2)(3 - p_min)/2
//!    delta^(p_min - 1)` wherever that bound follows from `p >= p_min`
//!    ([`check_digital_surface`]); its equivalent control is on that
//!    surface, `Psi = (ds/de1) e2` clamped ([`check_digital_psi`]).
//!
//! Findings of this file, since fixed in controller-core (each kept as a
//! regression test):
//!
//! 1. The Digital design bounds the surface slope at `e1 = 0` only for the
//!    smallest exponent `p_min`: `f(p) = (3 - p)/2 delta^(p-1)` increases in
//!    p once `delta > e^(1/(3 - p_min))` (~1.4-1.6 rad), and at `p = 1`
//!    (`|q'|` large) the slope is `alpha1 + alpha2` whatever delta is. So
//!    `Ts alpha g'(0) <= b`, documented on `Design::new`, fails whenever
//!    `Ts (alpha1 + alpha2) > b`, which `Ofastsmc::new` accepts (~7% of the
//!    valid Digital draws here). Input: `ts = 0.05, alpha1 = alpha2 = 50,
//!    lambda = 1`, other defaults, paper arm, `e1 = +-1e-6 delta`,
//!    `q' = qd' = 50`: `Ts slope = 3 > b = 1` (delta = 17.2 rad)
//!    (`finding_1_fixed_unboundable_slope_is_rejected_naming_ts`). Property 9 checks the
//!    bound only where it holds.
//! 2. In `f32`, delta underflows to 0 for small `Ts alpha` and `kappa`
//!    (`ts = 1e-4, alpha1 = alpha2 = kappa1 = kappa2 = 0.1`, other defaults:
//!    delta = 3.3e-52 in `f64`), and then `e1 = 0` takes the sig^p branch
//!    with slope `p 0/0`: NaN `Psi`, `NONFINITE_OUTPUT` at `q = qd`
//!    (`finding_2_fixed_f32_delta_is_floored_and_e1_zero_does_not_fault`).
//! 3. In `f32`, delta overflows for a small `loop_gain_bound` (`ts = 0.05,
//!    alpha1 = alpha2 = 50, kappa1 = kappa2 = 0.1, loop_gain_bound = 1e-3,
//!    lambda = 1e-3`: delta = 8e40 in `f64`): `inf/inf` in the core, every
//!    step faults (`finding_3_fixed_f32_delta_overflow_is_rejected_naming_ts`). Findings 2 and 3
//!    need `kappa <~ 0.12` and extreme `Ts alpha / b`; the generators reach
//!    them with probability ~1e-7 per case, so they are not excluded.
//! 4. (Precision, no failure.) `Planar2Dof::inertia_lower_bound` computes
//!    `det H = h11 h22 - h12^2` with cancellation (the exact value is
//!    `m1 m2 l1^2 l2^2`): in `f32` mu is off by up to 1.3e-3 relative
//!    (2.2e4 u, light short first link, heavy long second one), above the
//!    true minimum eigenvalue in that case, and the Digital caps inherit it
//!    (accounted for in property 6).
//!
//! Not a defect, but worth knowing: the ESO's super-twisting terms do not
//! only speed its convergence up; step by step they can slow it (see
//! [`check_eso_converges`] and `eso_super_twisting_can_slow_a_step`). The
//! convergence is checked within two steps of the linear part's count.
//!
//! The wide box of states (one per joint):
//!
//! ```text
//! |q|, |qd| <= 10 rad       reference (40) stays in [0.5, 1.5] rad: ~7x wider, several turns
//! |q'|, |qd'| <= 50 rad/s   reference speeds <= 1 rad/s: 50x, far beyond the arm's reach
//! |qd''| <= 100 rad/s^2     reference accelerations <= 1 rad/s^2: 100x
//! t in [0, 100] s           10x the paper's 10 s run; samples in non-decreasing order
//! ```
//!
//! It is "wide" in that it holds every state the closed loop visits in the
//! paper scenario and in the fault scenarios by a large margin, yet keeps the
//! torque far below overflow (a finite-but-absurd state may legitimately give
//! `NONFINITE_OUTPUT`; inside the box none must). Every component is drawn from
//! the whole interval, with extra weight on 0, on both ends, and on tiny values
//! (|x| <= 1e-6), and some samples have `qd = q` or `qd' = q'` exactly (e1 = 0
//! or e2 = 0, where `sig^p` and `Psi` are singular or clamped).
//!
//! Time is drawn in non-decreasing order because the controllers are stepped
//! at increasing sample times; property 1 also runs unsorted times, with the
//! same check (finite torque, no fault): AGITSMC measures its global term
//! `exp(-beta (t - t0))` from the first valid sample with `t - t0` clamped
//! at zero, so a clock stepping back cannot overflow it (before that clamp,
//! a step ~88.7/beta s (`f32`) before t0 returned `NONFINITE_OUTPUT`, and
//! this property had to allow the fault flag).
//!
//! Failure persistence is off so that a failing run writes no file next to
//! this one; a failure prints its minimal case instead.

use controller_core::eso::{implicit_correction, update, EsoParams, EsoState};
use controller_core::ofastsmc::Design;
use controller_core::real::abs_pow_rho;
use controller_core::{
    Agitsmc, AgitsmcParams, ControlLaw, Controller, Manipulator, ObserverKind, Ofastsmc,
    OfastsmcParams, ParamError, Planar2Dof, Real, Status, StepInput, StepOutput,
};
use nalgebra::Vector2;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

type Ofa<T> = Ofastsmc<T, Planar2Dof<T>, 2>;
type Agi<T> = Agitsmc<T, Planar2Dof<T>, 2>;
type V2 = Vector2<f64>;

// ---------------------------------------------------------------------------
// The box and the generators
// ---------------------------------------------------------------------------

/// Bound of `|q|` and `|qd|` (rad).
const Q_MAX: f64 = 10.0;
/// Bound of `|q'|` and `|qd'|` (rad/s).
const DQ_MAX: f64 = 50.0;
/// Bound of `|qd''|` (rad/s^2).
const DDQ_MAX: f64 = 100.0;
/// Upper end of the sample times (s).
const T_MAX: f64 = 100.0;
/// Samples per sequence.
const STEPS: usize = 20;

/// Cases per property: the whole file runs in well under a second in
/// `--release` (each case is at most a few hundred controller steps).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// One component in `[-bound, bound]`, with extra weight on 0, on both ends
/// and on tiny values.
fn component(bound: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -bound..=bound,
        1 => Just(0.0),
        1 => Just(bound),
        1 => Just(-bound),
        1 => -1e-6..=1e-6_f64,
    ]
}

fn vec2(bound: f64) -> impl Strategy<Value = V2> {
    (component(bound), component(bound)).prop_map(|(a, b)| V2::new(a, b))
}

/// One sample of the box (time set later by [`sequence`]).
fn sample() -> impl Strategy<Value = StepInput<f64, 2>> {
    (
        vec2(Q_MAX),
        vec2(DQ_MAX),
        vec2(Q_MAX),
        vec2(DQ_MAX),
        vec2(DDQ_MAX),
        0u8..10,
    )
        .prop_map(|(q, dq, mut qd, mut dqd, ddqd, tie)| {
            match tie {
                0 => qd = q,     // e1 = 0 on both joints
                1 => qd.x = q.x, // e1 = 0 on joint 1 only
                2 => dqd = dq,   // e2 = 0
                3 => {
                    qd = q;
                    dqd = dq;
                }
                _ => {}
            }
            StepInput {
                t: 0.0,
                q,
                dq,
                qd,
                dqd,
                ddqd,
                tau_applied: None,
            }
        })
}

/// A sequence of `n` samples at non-decreasing times in `[0, T_MAX]` (gaps
/// from zero to the whole range: the controllers do not require `t_k = k Ts`).
fn sequence(n: usize) -> impl Strategy<Value = Vec<StepInput<f64, 2>>> {
    (
        vec(sample(), n),
        vec(prop_oneof![8 => 0.0..=T_MAX, 1 => Just(0.0)], n),
    )
        .prop_map(|(mut s, mut t)| {
            t.sort_by(f64::total_cmp);
            for (x, t) in s.iter_mut().zip(t) {
                x.t = t;
            }
            s
        })
}

/// Log-uniform in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..=hi.ln()).prop_map(move |x| x.exp().clamp(lo, hi))
}

/// A gain in `[0.1, 50]`.
fn gain() -> impl Strategy<Value = f64> {
    0.1..=50.0_f64
}

/// A fraction in `[0, 1]`, with the ends weighted (for `K(0)` in `[0.1, k_max]`).
fn fraction() -> impl Strategy<Value = f64> {
    prop_oneof![4 => 0.0..=1.0_f64, 1 => Just(0.0), 1 => Just(1.0)]
}

fn torque_limit() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![Just(None), log_uniform(0.1, 1e6).prop_map(Some)]
}

/// Sample times from 0.1 ms to 50 ms: the large end lets the adaptive gains
/// reach `K_max` within [`STEPS`] samples.
fn sample_time() -> impl Strategy<Value = f64> {
    log_uniform(1e-4, 5e-2)
}

/// Valid OFASTSMC parameters, drawn from the valid ranges (bounded away from
/// the open ends): gains in [0.1, 50], rho in [0.05, 0.95], kappa in
/// [0.1, 10], phi in [1e-3, 1], k_max in [1, 1000], K(0) in [0.1, k_max],
/// lambda0 in [1e-3, 0.5], eps in [1e-4, 0.1], psi_max in [1, 1000],
/// dead-zone 0 or in [0, 0.5], ESO omega log-uniform in [10, 5000] rad/s and
/// rate bound log-uniform in [0.1, 1000] N m/s, loop-gain bound 1 or
/// log-uniform in [0.01, 1], all three laws, all three observers, with and
/// without a torque limit.
///
/// The Digital law adds a constraint that couples the parameters with the
/// model (`loop_gain_bound mu / ts > lambda`), so these are not all valid
/// for every model: [`ofa_case`] draws a model with them and skips the
/// combinations that constraint rejects.
fn ofastsmc_params() -> impl Strategy<Value = OfastsmcParams<f64>> {
    let gains = (gain(), gain(), gain(), gain(), gain());
    let shape = (
        0.05..=0.95_f64,
        0.1..=10.0_f64,
        0.1..=10.0_f64,
        log_uniform(1e-3, 1.0),
    );
    let adapt = (
        log_uniform(1.0, 1000.0),
        fraction(),
        fraction(),
        prop_oneof![Just(0.0), 0.0..=0.5_f64],
    );
    let law = prop_oneof![
        Just(ControlLaw::Paper),
        Just(ControlLaw::Corrected),
        Just(ControlLaw::Digital),
    ];
    let observer = prop_oneof![
        Just(ObserverKind::Paper),
        Just(ObserverKind::Eso),
        Just(ObserverKind::None),
    ];
    let misc = (
        sample_time(),
        law,
        observer,
        log_uniform(1e-3, 0.5),
        log_uniform(1e-4, 0.1),
        log_uniform(1.0, 1000.0),
        torque_limit(),
    );
    let new = (
        log_uniform(10.0, 5000.0),
        log_uniform(0.1, 1000.0),
        prop_oneof![1 => Just(1.0), 3 => log_uniform(0.01, 1.0)],
    );
    (gains, shape, adapt, misc, new).prop_map(
        |(
            (lambda, alpha1, alpha2, gamma1, gamma2),
            (rho, kappa1, kappa2, phi),
            (k_max, f1, f2, dead_zone),
            (ts, law, observer, lambda0, eps, psi_max, torque_limit),
            (eso_omega, eso_rate_bound, loop_gain_bound),
        )| {
            let k0 = |f: f64| (0.1 + f * (k_max - 0.1)).min(k_max);
            OfastsmcParams {
                ts,
                law,
                observer,
                lambda,
                alpha1,
                alpha2,
                rho,
                gamma1,
                gamma2,
                kappa1,
                kappa2,
                phi,
                k1_0: k0(f1),
                k2_0: k0(f2),
                k_max,
                lambda0,
                dead_zone,
                eps,
                psi_max,
                eso_omega,
                eso_rate_bound,
                loop_gain_bound,
                torque_limit,
                // The design formulas below are those of `u = 0`; the
                // uncertainty's effect is the doctest of `Design::new`.
                inertia_uncertainty: 0.0,
                ..OfastsmcParams::default()
            }
        },
    )
}

/// `true` when `err` is one of the constraints that couple the parameters
/// with the model: the Digital law's sampled-loop bound on `lambda`
/// (`loop_gain_bound mu / ts - lambda <= 0`) and on `ts`, and the printed
/// observer's `lambda0 < mu`.
fn is_lambda_bound(err: &ParamError) -> bool {
    // The Digital design's two sampled-loop bounds: `lambda` (reaching-law
    // budget) and `ts` (a surface too stiff for the sample time), and
    // `lambda0` against the smallest inertia. A valid `ts` or `lambda0`
    // otherwise never fails with `OutOfRange`.
    matches!(
        err,
        ParamError::OutOfRange {
            field: "lambda" | "ts" | "lambda0",
            ..
        }
    )
}

/// `p` on `m` passes the Digital law's `lambda` bound in both precisions
/// (near the bound the two precisions may disagree; such cases are skipped
/// too). Every other error is kept, so that [`new_ofa`] reports it.
fn passes_lambda_bound(p: &OfastsmcParams<f64>, m: &Planar2Dof<f64>) -> bool {
    let ok64 = Ofa::<f64>::new(*p, *m)
        .err()
        .is_none_or(|e| !is_lambda_bound(&e));
    let ok32 = Ofa::<f32>::new(p.cast(), m.cast())
        .err()
        .is_none_or(|e| !is_lambda_bound(&e));
    ok64 && ok32
}

/// OFASTSMC parameters with a nominal model, skipping the Digital-law cases
/// that `Ofastsmc::new` rejects with the `lambda` bound (~60% of the Digital
/// draws, ~20% of all; local rejections, far below proptest's limit). The
/// rejection itself is property 7's `digital_lambda_bound_exact`.
fn ofa_case() -> impl Strategy<Value = (OfastsmcParams<f64>, Planar2Dof<f64>)> {
    (ofastsmc_params(), model()).prop_filter(
        "Digital law: lambda >= loop_gain_bound mu / ts",
        |(p, m)| passes_lambda_bound(p, m),
    )
}

/// Valid AGITSMC parameters: beta in [0.1, 10], k1, k2, k3, gamma_k in
/// [0.1, 50], gamma3 in [1.05, 3], gamma4 in [0.05, 0.95], phi in [1e-3, 1],
/// k_max in [1, 1000], with and without a torque limit.
fn agitsmc_params() -> impl Strategy<Value = AgitsmcParams<f64>> {
    (
        (sample_time(), 0.1..=10.0_f64, gain(), gain(), gain()),
        (1.05..=3.0_f64, 0.05..=0.95_f64, log_uniform(1e-3, 1.0)),
        (gain(), log_uniform(1.0, 1000.0), torque_limit()),
    )
        .prop_map(
            |((ts, beta, k1, k2, k3), (gamma3, gamma4, phi), (gamma_k, k_max, torque_limit))| {
                AgitsmcParams {
                    ts,
                    beta,
                    k1,
                    k2,
                    k3,
                    gamma3,
                    gamma4,
                    phi,
                    gamma_k,
                    k_max,
                    torque_limit,
                }
            },
        )
}

/// The paper's arm, or a random valid one (masses 0.1-5 kg, lengths
/// 0.1-2 m, g 0-20 m/s^2, friction 0-2 N m s/rad).
fn model() -> impl Strategy<Value = Planar2Dof<f64>> {
    prop_oneof![
        Just(Planar2Dof::default()),
        (
            0.1..=5.0_f64,
            0.1..=5.0_f64,
            0.1..=2.0_f64,
            0.1..=2.0_f64,
            0.0..=20.0_f64,
            0.0..=2.0_f64,
            0.0..=2.0_f64,
        )
            .prop_map(|(m1, m2, l1, l2, g, f1, f2)| Planar2Dof {
                m1,
                m2,
                l1,
                l2,
                g,
                fv: [f1, f2],
            }),
    ]
}

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// The sample in another scalar type (rounded to nearest).
fn cast_input<U: Real>(i: &StepInput<f64, 2>) -> StepInput<U, 2> {
    i.map_scalar(U::c)
}

/// A sample widened to `f64` (exact).
fn widen<T: Real>(i: &StepInput<T, 2>) -> StepInput<f64, 2> {
    i.map_scalar(|x| x.to_f64())
}

fn all_finite<T: Real>(v: &Vector2<T>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn new_ofa<T: Real>(p: &OfastsmcParams<f64>, m: &Planar2Dof<f64>) -> Result<Ofa<T>, TestCaseError> {
    Ofa::<T>::new(p.cast(), m.cast())
        .map_err(|e| TestCaseError::fail(format!("valid OFASTSMC parameters rejected: {e}")))
}

fn new_agi<T: Real>(p: &AgitsmcParams<f64>, m: &Planar2Dof<f64>) -> Result<Agi<T>, TestCaseError> {
    Agi::<T>::new(p.cast(), m.cast())
        .map_err(|e| TestCaseError::fail(format!("valid AGITSMC parameters rejected: {e}")))
}

// ---------------------------------------------------------------------------
// 1. Finite torque
// ---------------------------------------------------------------------------

/// Property 1 on one sequence: finite torque and no fault at every step.
fn check_finite_run<T: Real>(
    po: &OfastsmcParams<f64>,
    pa: &AgitsmcParams<f64>,
    m: &Planar2Dof<f64>,
    seq: &[StepInput<f64, 2>],
) -> Result<(), TestCaseError> {
    let mut o = new_ofa::<T>(po, m)?;
    let mut a = new_agi::<T>(pa, m)?;
    for (k, inp) in seq.iter().enumerate() {
        let inp = cast_input::<T>(inp);
        for (name, out) in [("OFASTSMC", o.step(&inp)), ("AGITSMC", a.step(&inp))] {
            prop_assert!(
                all_finite(&out.torque) && !out.status.is_fault(),
                "{name} step {k}: torque {:?}, status {:?}, input {:?}",
                out.torque,
                out.status,
                inp
            );
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// 2. OFASTSMC exponents
// ---------------------------------------------------------------------------

/// `p = 1/(1 + kappa exp(-|x|))` must lie in `[1/(1+kappa), 1)` (SPEC 4.2).
///
/// Lower end: checked exactly against `1/(1+kappa)` evaluated in the same
/// precision. `exp(-|x|) <= 1` and every operation of the formula is monotone
/// under round-to-nearest, so no rounding can take `p` below it.
///
/// Upper end: closed, `p <= 1`, on purpose. Once `kappa exp(-|x|)` is below
/// half an ulp of 1 (`2^-53` in `f64`, `2^-24` in `f32`), `1 + kappa
/// exp(-|x|)` rounds to exactly 1 and so does `p`: the nearest float to the
/// true value *is* 1.0. With `kappa <= 10` this happens for `|x| >~ 39` in
/// `f64` and `|x| >~ 19` in `f32`, i.e. inside the box (`|q'| = 50`,
/// `|qd''| = 100`): the implementation returns `p = 1.0` there (reported as
/// a finding; harmless, since `p = 1` only makes `sig^p` linear and
/// `|e1|^(p-1) = 1`). Strictness is still checked where rounding cannot reach
/// 1: whenever `kappa exp(-|x|) >= 4 eps` (eps = machine epsilon), `1 + d`
/// rounds to at least `1 + 2 eps` and `p` to at most `1 - eps`.
fn check_exponents<T: Real>(
    p: &OfastsmcParams<T>,
    inp: &StepInput<T, 2>,
    out: &StepOutput<T, 2>,
    machine_eps: f64,
) -> Result<(), TestCaseError> {
    let one = T::one();
    for (pv, xv, kappa, name) in [
        (&out.p1, &inp.dq, p.kappa1, "p1"),
        (&out.p2, &inp.ddqd, p.kappa2, "p2"),
    ] {
        let lo = one / (one + kappa);
        for (&pi, &xi) in pv.iter().zip(xv.iter()) {
            prop_assert!(
                pi >= lo && pi <= one,
                "{name} = {pi:?} outside [1/(1+kappa) = {lo:?}, 1] for x = {xi:?}, kappa = {kappa:?}"
            );
            let d = kappa.to_f64() * (-xi.to_f64().abs()).exp();
            if d >= 4.0 * machine_eps {
                prop_assert!(
                    pi < one,
                    "{name} = 1 although kappa exp(-|x|) = {d:e} is representable (x = {xi:?})"
                );
            }
        }
    }
    Ok(())
}

fn run_exponents<T: Real>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    seq: &[StepInput<f64, 2>],
    machine_eps: f64,
) -> Result<(), TestCaseError> {
    let mut c = new_ofa::<T>(p, m)?;
    let pt = *c.params();
    for inp in seq {
        let inp = cast_input::<T>(inp);
        let out = c.step(&inp);
        check_exponents(&pt, &inp, &out, machine_eps)?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// 3. Adaptive gains; 4. torque limit
// ---------------------------------------------------------------------------

/// The gain ranges and dead-zone of property 3, from [`Ofastsmc::design`]:
/// exactly `[K(0), K_max]`, the parameters' dead-zone and no smoothed core
/// for the Paper and Corrected laws; for the Digital law (documented on
/// [`Design::new`]) `lo = min(K(0), hi)` with `0 < hi <= K_max` (the cap
/// held when it is below `K(0)`), dead-zone `max(dead_zone, phi)` and a
/// core half-width `0 < delta < inf`.
fn check_design_ranges<T: Real>(p: &OfastsmcParams<T>, d: &Design<T>) -> Result<(), TestCaseError> {
    match p.law {
        ControlLaw::Paper | ControlLaw::Corrected => {
            prop_assert_eq!(d.k1_range, (p.k1_0, p.k_max), "K1 range");
            prop_assert_eq!(d.k2_range, (p.k2_0, p.k_max), "K2 range");
            prop_assert_eq!(d.dead_zone, p.dead_zone, "dead-zone");
            prop_assert_eq!(d.delta, T::zero(), "delta without the Digital law");
        }
        ControlLaw::Digital => {
            for (r, k0, name) in [(d.k1_range, p.k1_0, "K1"), (d.k2_range, p.k2_0, "K2")] {
                prop_assert!(
                    r.1 > T::zero() && r.1 <= p.k_max,
                    "{name} cap {:?} outside (0, K_max = {:?}]",
                    r.1,
                    p.k_max
                );
                prop_assert_eq!(r.0, k0.min(r.1), "{} range {:?} vs K(0) {:?}", name, r, k0);
            }
            prop_assert_eq!(d.dead_zone, p.dead_zone.max(p.phi), "Digital dead-zone");
            prop_assert!(
                d.delta > T::zero() && d.delta.is_finite(),
                "delta = {:?}",
                d.delta
            );
        }
    }
    Ok(())
}

/// Steps OFASTSMC through `seq` checking properties 3 and 4 at every step.
fn check_ofa_gains_and_limit<T: Real>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    seq: &[StepInput<f64, 2>],
) -> Result<(), TestCaseError> {
    let mut c = new_ofa::<T>(p, m)?;
    let p = *c.params();
    let d = *c.design();
    check_design_ranges(&p, &d)?;
    for (k, inp) in seq.iter().enumerate() {
        let before = *c.state();
        let out = c.step(&cast_input::<T>(inp));
        let after = *c.state();
        prop_assert!(!out.status.is_fault(), "step {k}: fault {:?}", out.status);
        // 3. The gains used are those before the update (SPEC 4.5).
        prop_assert_eq!(
            out.gain1,
            before.k1,
            "step {}: gain1 is not K1 before the step",
            k
        );
        prop_assert_eq!(
            out.gain2,
            before.k2,
            "step {}: gain2 is not K2 before the step",
            k
        );
        for j in 0..2 {
            for (kb, ka, (lo, hi), name) in [
                (before.k1[j], after.k1[j], d.k1_range, "K1"),
                (before.k2[j], after.k2[j], d.k2_range, "K2"),
            ] {
                prop_assert!(ka >= kb, "step {k}: {name}[{j}] decreased {kb:?} -> {ka:?}");
                prop_assert!(
                    ka >= lo && ka <= hi,
                    "step {k}: {name}[{j}] = {ka:?} outside [{lo:?}, {hi:?}]"
                );
            }
        }
        // GAIN_LIMIT: some gain at the upper end of its range (K_max, or the
        // Digital law's cap).
        let at_limit = after.k1.iter().any(|&g| g >= d.k1_range.1)
            || after.k2.iter().any(|&g| g >= d.k2_range.1);
        prop_assert_eq!(
            out.status.contains(Status::GAIN_LIMIT),
            at_limit,
            "step {}",
            k
        );
        // ... and they follow (8) exactly (the same operations as SPEC 4.5,
        // so the comparison is bit-exact), clamped to the design ranges and
        // with the design dead-zone: without this, a law that never adapts
        // would pass the monotonicity check above.
        let clipped = check_limit(p.torque_limit, &out, k)?;
        for (j, &clip) in clipped.iter().enumerate() {
            let a = out.s[j].abs();
            let (r1, r2) = (d.k1_range, d.k2_range);
            let k1 = (before.k1[j] + p.ts * p.gamma1 * a).clamp(r1.0, r1.1);
            let k2 = (before.k2[j] + p.ts * p.gamma2 * abs_pow_rho(a, p.rho)).clamp(r2.0, r2.1);
            let expected = if a > d.dead_zone && !clip {
                (k1, k2)
            } else {
                (before.k1[j], before.k2[j])
            };
            prop_assert_eq!(
                (after.k1[j], after.k2[j]),
                expected,
                "step {}: joint {} gains vs (8)",
                k,
                j
            );
        }
        // 4. Torque limit (checked by `check_limit` above): a clipped joint
        // did not adapt.
        for (j, &clip) in clipped.iter().enumerate() {
            if clip {
                prop_assert_eq!(
                    after.k1[j],
                    before.k1[j],
                    "step {}: clipped joint {} adapted K1",
                    k,
                    j
                );
                prop_assert_eq!(
                    after.k2[j],
                    before.k2[j],
                    "step {}: clipped joint {} adapted K2",
                    k,
                    j
                );
            }
        }
    }
    Ok(())
}

/// Steps AGITSMC through `seq` checking properties 3 and 4 at every step.
fn check_agi_gains_and_limit<T: Real>(
    p: &AgitsmcParams<f64>,
    m: &Planar2Dof<f64>,
    seq: &[StepInput<f64, 2>],
) -> Result<(), TestCaseError> {
    let mut c = new_agi::<T>(p, m)?;
    let p = *c.params();
    for (k, inp) in seq.iter().enumerate() {
        let before = *c.state();
        let out = c.step(&cast_input::<T>(inp));
        let after = *c.state();
        prop_assert!(!out.status.is_fault(), "step {k}: fault {:?}", out.status);
        prop_assert_eq!(
            out.gain1,
            before.k_hat,
            "step {}: gain1 is not K_hat before the step",
            k
        );
        prop_assert_eq!(
            out.gain2,
            Vector2::zeros(),
            "step {}: AGITSMC gain2 must be 0",
            k
        );
        for j in 0..2 {
            let (kb, ka) = (before.k_hat[j], after.k_hat[j]);
            prop_assert!(ka >= kb, "step {k}: K_hat[{j}] decreased {kb:?} -> {ka:?}");
            prop_assert!(
                ka >= T::zero() && ka <= p.k_max,
                "step {k}: K_hat[{j}] = {ka:?} outside [0, {:?}]",
                p.k_max
            );
        }
        let at_limit = after.k_hat.iter().any(|&g| g >= p.k_max);
        prop_assert_eq!(
            out.status.contains(Status::GAIN_LIMIT),
            at_limit,
            "step {}",
            k
        );
        let clipped = check_limit(p.torque_limit, &out, k)?;
        // K_hat follows SPEC 5 exactly (bit-exact: the same operations).
        for (j, &clip) in clipped.iter().enumerate() {
            let kh =
                (before.k_hat[j] + p.ts * p.gamma_k * out.s[j].abs()).clamp(T::zero(), p.k_max);
            let expected = if clip { before.k_hat[j] } else { kh };
            prop_assert_eq!(
                after.k_hat[j],
                expected,
                "step {}: joint {} K_hat vs SPEC 5",
                k,
                j
            );
        }
        for (j, &clip) in clipped.iter().enumerate() {
            if clip {
                prop_assert_eq!(
                    after.k_hat[j],
                    before.k_hat[j],
                    "step {}: clipped joint {} adapted",
                    k,
                    j
                );
                prop_assert_eq!(
                    after.integral[j],
                    before.integral[j],
                    "step {}: clipped joint {} integrated",
                    k,
                    j
                );
            }
        }
    }
    Ok(())
}

/// Property 4 on one output: returns which joints were clipped. The torque
/// before the limit is `terms.sum()` (documented on [`controller_core::Terms`]),
/// recomputed here by the same function, so bit-identical.
fn check_limit<T: Real>(
    limit: Option<T>,
    out: &StepOutput<T, 2>,
    k: usize,
) -> Result<[bool; 2], TestCaseError> {
    let raw = out.terms.sum();
    let mut clipped = [false; 2];
    match limit {
        None => {
            prop_assert_eq!(
                out.torque,
                raw,
                "step {}: torque != sum of terms without a limit",
                k
            );
        }
        Some(lim) => {
            for j in 0..2 {
                let u = out.torque[j];
                prop_assert!(
                    u.abs() <= lim,
                    "step {k}: |torque[{j}]| = {u:?} > limit {lim:?}"
                );
                clipped[j] = raw[j].abs() > lim;
                if clipped[j] {
                    let expected = if raw[j] > T::zero() { lim } else { -lim };
                    prop_assert_eq!(u, expected, "step {}: joint {} clipped wrongly", k, j);
                } else {
                    prop_assert_eq!(u, raw[j], "step {}: joint {} altered below the limit", k, j);
                }
            }
        }
    }
    prop_assert_eq!(
        out.status.contains(Status::SATURATED),
        clipped.iter().any(|&c| c),
        "step {}: SATURATED flag vs clipped joints {:?}",
        k,
        clipped
    );
    Ok(clipped)
}

// ---------------------------------------------------------------------------
// 5. Non-finite inputs
// ---------------------------------------------------------------------------

/// Number of scalar fields of a 2-joint [`StepInput`]: t and 5 vectors of 2.
const FIELDS: usize = 11;

/// `inp` with field number `field` (0 = t, then q, dq, qd, dqd, ddqd, joint by
/// joint) replaced by NaN, +inf or -inf (`kind` 0, 1, 2).
fn poison<T: Real>(inp: &StepInput<T, 2>, field: usize, kind: usize) -> StepInput<T, 2> {
    let bad = T::c([f64::NAN, f64::INFINITY, f64::NEG_INFINITY][kind]);
    let mut b = *inp;
    let j = (field + 1) % 2;
    match field {
        0 => b.t = bad,
        1 | 2 => b.q[j] = bad,
        3 | 4 => b.dq[j] = bad,
        5 | 6 => b.qd[j] = bad,
        7 | 8 => b.dqd[j] = bad,
        _ => b.ddqd[j] = bad,
    }
    b
}

/// A bad sample `(before valid sample number, field, kind)`.
type Injection = (usize, usize, usize);

fn injections(n: usize) -> impl Strategy<Value = Vec<Injection>> {
    vec((0..=n, 0..FIELDS, 0..3usize), 1..=6)
}

/// Runs `faulty` on `seq` with the bad samples of `inj` interleaved, and
/// `clean` on `seq` alone; checks the fault contract at every bad sample and
/// that both give identical outputs and states at every valid one.
fn check_transparent<T, C, S>(
    mut faulty: C,
    mut clean: C,
    state: impl Fn(&C) -> S,
    seq: &[StepInput<T, 2>],
    inj: &[Injection],
) -> Result<(), TestCaseError>
where
    T: Real,
    C: Controller<T, 2>,
    S: PartialEq + core::fmt::Debug,
{
    for k in 0..=seq.len() {
        for &(_, field, kind) in inj.iter().filter(|i| i.0 == k) {
            let bad = poison(&seq[k.min(seq.len() - 1)], field, kind);
            prop_assert!(!bad.is_finite());
            let before = state(&faulty);
            let out = faulty.step(&bad);
            prop_assert_eq!(
                out.torque,
                Vector2::zeros(),
                "bad field {} kind {}",
                field,
                kind
            );
            prop_assert!(
                out.status.is_fault() && out.status.contains(Status::NONFINITE_INPUT),
                "bad field {field} kind {kind}: status {:?}",
                out.status
            );
            prop_assert_eq!(
                state(&faulty),
                before,
                "bad field {} kind {} changed the state",
                field,
                kind
            );
        }
        if let Some(inp) = seq.get(k) {
            let a = faulty.step(inp);
            let b = clean.step(inp);
            prop_assert_eq!(a, b, "valid sample {} after bad samples differs", k);
            prop_assert_eq!(state(&faulty), state(&clean));
        }
    }
    Ok(())
}

fn run_transparent<T: Real>(
    po: &OfastsmcParams<f64>,
    pa: &AgitsmcParams<f64>,
    m: &Planar2Dof<f64>,
    seq: &[StepInput<f64, 2>],
    inj: &[Injection],
) -> Result<(), TestCaseError> {
    let seq: Vec<StepInput<T, 2>> = seq.iter().map(cast_input::<T>).collect();
    check_transparent(
        new_ofa::<T>(po, m)?,
        new_ofa::<T>(po, m)?,
        |c| *c.state(),
        &seq,
        inj,
    )?;
    check_transparent(
        new_agi::<T>(pa, m)?,
        new_agi::<T>(pa, m)?,
        |c| *c.state(),
        &seq,
        inj,
    )
}

// ---------------------------------------------------------------------------
// 6. f32 against f64
// ---------------------------------------------------------------------------
//
// Setting. Parameters, model and samples are all `f32` values; the `f64`
// controller gets them widened (exactly), so the two controllers compute the
// same real function of the same data and differ only by rounding. The `f64`
// rounding (2^-53) is ~5e-10 of the `f32` one and is neglected. Write
// u = 2^-24, the unit roundoff of `f32` (half its machine epsilon 2^-23).
//
// Only a single step from a fresh controller is compared for OFASTSMC: from
// the second step on, the paper observer (7) adds `lambda0 (s - s_prev) / Ts`,
// whose rounding error `lambda0 (|s| + |s_prev|) u / Ts` is amplified by
// 1/Ts (up to 1e4 here), and the adaptive gains carry the previous steps'
// errors forward; a bound over many steps would be dominated by those
// amplifications and say little. On the first step `tau_hat = 0` exactly
// (for all three observers) and the gains are exactly K(0) (or the Digital
// law's cap).
//
// AGITSMC's first step has `s = 0` exactly in both precisions (sigma(0) = e2,
// exp(-beta 0) = 1, so `s = e2 - e2 = 0`) and K_hat = 0, so it only tests the
// equivalent control; a second step (`s != 0`, still K_hat = 0 exactly, no
// division by Ts anywhere) is compared too, to cover the integral and the
// global term. The torque limit is off for AGITSMC: near the limit one
// precision may clip and freeze the integral while the other does not, a
// discontinuity no rounding bound can cover. For OFASTSMC's single step the
// limit stays: the clip is 1-Lipschitz.
//
// Bound. First-order error analysis, per joint i:
//
//     |u32_i - u64_i| <= C_FP u E_i + TOL_ABS,
//
// where the envelope E_i (computed in f64 from the f64 run) is a sum of
// magnitudes, each multiplied by the relative sensitivity of the torque to
// the rounding of that quantity (see the envelope functions). Each quantity
// passes through at most ~10 roundings. The arithmetic and `sqrt` are
// correctly rounded (u each); the transcendental functions count with the
// bounds of what `f32` runs (an ulp is at most 2u of the value): the
// project's kernels `f32_math::exp2` <= 2 ulp = 4u and `f32_math::sin_cos`
// <= 4.5 ulp = 9u for `sin`, 3 ulp = 6u for `cos`, libm's `log2f` <= 1 ulp =
// 2u. The longest chain is the Coriolis term, `sin(q2)` (9u) through ~6
// products and sums; the powers `exp2(p log2|x|)` (4u + 2u, the rest of
// their error is the (1 + |ln|e1||) factors below). So the relative error of
// each quantity is at most ~16u; C_FP = 32 leaves a factor 2 for the
// first-order approximation and the summation order of the matrix products.
// (The largest ratio observed over 100 000 cases, |u32 - u64| / (u E),
// printed by the ignored test `f32_f64_observed_ratio`, re-measured with the
// f32 kernels on 2026-12-16, is 5.4 (OFASTSMC by law: Paper 4.7, Corrected
// 3.9, Digital 3.3; AGITSMC 5.4), consistent with the operation count;
// C_FP was fixed from that count, not tuned to the data, and sits 5.9x above
// the worst case seen. As a fraction of the f64 torque's sum of |terms|, the
// tolerance C_FP u E is ~1e-5 at the median and ~2e-3 at the 99th
// percentile (Digital law alone: 1.8e-5 and 9.5e-4; measured before the
// f32 kernels); it is larger only where s cancels, e.g. 0.12 at worst.
// Without the Digital law's capped-gain terms, (c) below, its ratio
// reached 244 (before the kernels): they are needed, not padding.)
//
// Why the sig^p(e1) singularity at e1 = 0 needs no exclusion: the samples are
// exact `f32` values, so e1 = q - qd is one correctly rounded subtraction, with
// a *relative* error <= u (and e1 = 0 exactly in both precisions iff q = qd).
// The relative condition number of |e1|^p with respect to e1 is p <= 1, so the
// unbounded slope p |e1|^(p-1) never meets an absolute error. What is left is
// the rounding of p itself (relative ~5u: exp, mul, add, div), which |e1|^p
// amplifies by |p ln|e1|| <= |ln|e1||, hence the (1 + |ln|e1||) factors. The
// genuinely absolute error is in s, which cancels (e2 against the sig terms):
// delta_s <= ~u S with S = |e2| + alpha1 |e1|^p1 (1 + |ln|e1||) + alpha2 ...;
// the switching term K2 |s|^rho sat(s/phi), whose |s|^rho alone has an
// unbounded slope at s = 0, is globally Lipschitz thanks to the boundary
// layer: for |s| <= phi it is K2 |s|^(1+rho) sign(s) / phi, slope
// <= (1+rho) phi^(rho-1), and beyond phi the slope rho |s|^(rho-1) is smaller.
// So it contributes K2 (1+rho) phi^(rho-1) S. The linear term contributes
// (lambda + K1) S.

/// Unit roundoff of `f32`.
const U32: f64 = 1.0 / (1u64 << 24) as f64;
/// Multiplier of the envelope (see the derivation above).
const C_FP: f64 = 32.0;
/// Absolute slack for `f32` underflow: a value that underflows in `f32` has an
/// absolute error below 2^-126 ~ 1.2e-38 (e.g. `exp(-beta (t - t0))` or
/// `|e1|^gamma3` for tiny arguments), times factors of at most ~1e6 in the
/// box: far below 1e-30, itself far below any torque resolution.
const TOL_ABS: f64 = 1e-30;

/// `|ln |x||`, 0 at 0 (where the power it multiplies is 0 anyway).
fn ln_abs(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.abs().ln().abs()
    }
}

/// Envelope of the equivalent control `C q' + G + Fv q' + H a`, given a
/// per-joint envelope `a_env` of the magnitude-times-sensitivity of `a`.
///
/// Every entry of `H`, `C q'` and `G` is bounded by the sum of the
/// magnitudes of its parts (no credit for cancellation, e.g. `H12 = m2 l2
/// (l2 + l1 cos q2)` vanishes at `cos q2 = -l2/l1`). `sin` and `cos` of an
/// exact `q_i` have relative error ~1 ulp; `sin(q1 + q2)` in addition sees the
/// rounding of `q1 + q2`, an *absolute* error <= u |q1 + q2|, hence the extra
/// `|q1 + q2|` in the gravity envelope.
fn equivalent_envelope(m: &Planar2Dof<f64>, inp: &StepInput<f64, 2>, a_env: &V2) -> V2 {
    let (q, dq) = (inp.q, inp.dq);
    let Planar2Dof {
        m1,
        m2,
        l1,
        l2,
        g,
        fv,
    } = *m;
    let c2 = q.y.cos().abs();
    let hs = m2 * l1 * l2 * q.y.sin().abs();
    let h11 = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2);
    let h12 = m2 * (l2 * l2 + l1 * l2 * c2);
    let h22 = m2 * l2 * l2;
    let q12 = q.x + q.y;
    let g2 = m2 * g * l2 * (q12.sin().abs() + q12.abs());
    let g1 = (m1 + m2) * g * l1 * q.x.sin().abs() + g2;
    let cdq1 = hs * (dq.y.abs() * dq.x.abs() + (dq.x.abs() + dq.y.abs()) * dq.y.abs());
    let cdq2 = hs * dq.x * dq.x;
    V2::new(
        h11 * a_env.x + h12 * a_env.y + cdq1 + g1 + fv[0] * dq.x.abs(),
        h12 * a_env.x + h22 * a_env.y + cdq2 + g2 + fv[1] * dq.y.abs(),
    )
}

// The Digital law and the ESO in the single fresh step.
//
// ESO: the first update only initialises the observer (p_hat = p, d_hat = 0
// exactly, in both precisions), so tau_hat = 0 and the observer contributes
// nothing on step one, exactly as for the other two observers (checked:
// both runs report tau_hat = 0). Its rounding (the momentum H q', beta, the
// 1/Ts-scaled corrections) only enters from step two on, with the same 1/Ts
// amplification that excludes later steps of the paper observer above.
//
// Digital law. Three quantities differ from the other laws.
//
// (a) The core half-width delta = base^E, base = Ts (alpha1 + alpha2)
//     (3 - p_min) / (2 b), E = 1/(1 - p_min), is computed in each precision
//     from the parameters. Counting roundings: p_min 2u; 1 - p_min has the
//     relative error (2 p_min/(1 - p_min) + 1) u, so E has (2E) u; base ~6u;
//     delta = exp2(E log2 base) has the relative error
//        (6E + 2 + |ln delta| (2E + 3)) u  <=  3 (E + 1)(2 + |ln delta|) u,
//     i.e. at most 16u F_delta with F_delta = (E + 1)(1 + |ln delta|), the
//     form the envelope uses (each envelope term is a magnitude times a
//     sensitivity, for quantities with relative error <= 16u; C_FP = 32).
//     E <= 11 here; |ln delta| <= ~120, so 16u F_delta <= 2e-3 << 1.
// (b) The smoothed core g(e) = delta^(p-1) e ((3 - p) - (1 - p) (e/delta)^2)/2
//     is better conditioned than sig^p: its slope is bounded (the point of
//     the law), the bracket lies in [2, 3 - p] (no cancellation), and its
//     sensitivity to delta is |d ln g / d ln delta| = (1 - p) |1 - 2 r^2 /
//     bracket| <= 1 - p, r = e/delta; the envelope uses 3 (covering the
//     bracket's own few roundings, first order). The
//     rounding of p enters through delta^p = exp2(p log2 delta), amplified by
//     |ln delta|, as |ln |e1|| amplifies it in sig^p. So in the core
//        s_env = |e2| + sum_i alpha_i |g_i| (1 + |ln delta| + 3 F_delta).
//     Its slope g'(e) = delta^(p-1) ((3 - p) - 3 (1 - p) r^2)/2 has a bracket
//     >= 2p > 0 that cancels by at most 3/p, and d ln g'/d ln delta <= 3/p,
//     so Psi gets the factor 1 + |ln delta| + (3/p_min)(1 + F_delta).
//     Outside the core g = sig^p and g' = p |e1|^(p-1): the terms of the
//     other laws (with no eps floor: the core bounds the slope instead).
//     Across the core's edge: delta differs between the precisions, so near
//     |e1| = delta one run may take the cubic while the other takes sig^p.
//     No extra term is needed, because g and g' are continuous in e (value
//     and slope match at |e| = delta) and, for fixed e, continuous in delta
//     (for delta <= |e| they do not depend on delta; above they are the cubic
//     with the bounded sensitivity just derived): evaluating "the other
//     branch" is evaluating the same function with the other precision's
//     delta, which the delta term already covers. The core terms are applied
//     wherever either run may be in the core, |e1| < 2 delta (delta32 is
//     within a factor 1 +- 2e-3 of delta64).
// (c) The gains of step one are K(0) = min(K(0), cap) with the caps
//     budget / 2 and budget / (2 (1 + rho) phi^(rho - 1)), budget = b mu / Ts
//     - lambda. min is 1-Lipschitz, so the gain error is at most the cap's,
//     and zero when both precisions keep K(0). mu = det H / (mean + dev) at
//     q = 0 cancels in det = h11 h22 - h12^2 (= m1 m2 l1^2 l2^2): relative
//     error <= (21 c_mu + 8) u <= 16u F_mu with c_mu = h11 h22 / det and
//     F_mu = 2 c_mu (F_mu reaches ~2.3e4 for a light, short first link and
//     a heavy, long second one; measured f32 error of mu up to 2.2e4 u, see
//     finding 4). budget cancels too: F_cap1 = (x (F_mu + 1) + lambda)
//     / budget with x = b mu / Ts, and F_cap2 = F_cap1 + 1 + (1 - rho)
//     |ln phi| for the power of phi. The torque sees |s| dK1 + |s|^rho dK2.

/// `(|g(e)|, |g'(e)|)` of the Digital law's smoothed signed power
/// (`controller_core::ofastsmc`, documented formula) in `f64`.
fn smoothed_abs(e: f64, p: f64, delta: f64) -> (f64, f64) {
    let a = e.abs();
    if a >= delta {
        let m = a.powf(p);
        (m, p * m / a)
    } else {
        let k = delta.powf(p - 1.0);
        let r2 = (a / delta) * (a / delta);
        (
            k * a * ((3.0 - p) - (1.0 - p) * r2) / 2.0,
            k * ((3.0 - p) - 3.0 * (1.0 - p) * r2) / 2.0,
        )
    }
}

/// `F_mu = 2 h11 h22 / det H` at `q = 0` (derivation (c) above).
fn mu_sensitivity(m: &Planar2Dof<f64>) -> f64 {
    let h = m.dynamics(&V2::zeros(), &V2::zeros()).h;
    let det = m.m1 * m.m2 * (m.l1 * m.l2).powi(2);
    2.0 * h.m11 * h.m22 / det
}

/// Error envelope of one fresh OFASTSMC step (so `tau_hat = 0`, gains K(0)
/// or the Digital law's cap), `d` the `f64` design.
fn ofastsmc_envelope(
    p: &OfastsmcParams<f64>,
    d: &Design<f64>,
    m: &Planar2Dof<f64>,
    inp: &StepInput<f64, 2>,
    out: &StepOutput<f64, 2>,
) -> V2 {
    let digital = p.law == ControlLaw::Digital;
    let delta = d.delta;
    let p_min = 1.0 / (1.0 + p.kappa1.max(p.kappa2));
    let f_delta = (1.0 / (1.0 - p_min) + 1.0) * (1.0 + ln_abs(delta));
    // (c): gain errors of the capped gains, in envelope units (zero when both
    // precisions surely keep K(0): cap (1 - 16u F_cap) >= K(0)).
    let (dk1, dk2) = if digital {
        let x = p.loop_gain_bound * d.mu / p.ts;
        let budget = x - p.lambda;
        let f1 = (x * (mu_sensitivity(m) + 1.0) + p.lambda) / budget;
        let f2 = f1 + 1.0 + (1.0 - p.rho) * ln_abs(p.phi);
        let cap1 = budget / 2.0;
        let cap2 = budget / (2.0 * (1.0 + p.rho) * p.phi.powf(p.rho - 1.0));
        let err = |cap: f64, f: f64, k0: f64| {
            if cap * (1.0 - 16.0 * U32 * f) < k0 {
                cap * f
            } else {
                0.0
            }
        };
        (err(cap1, f1, p.k1_0), err(cap2, f2, p.k2_0))
    } else {
        (0.0, 0.0)
    };
    // Lipschitz constant of |s|^rho sat(s/phi) (derivation above).
    let l_sw = (1.0 + p.rho) * p.phi.powf(p.rho - 1.0);
    let reach = V2::from_fn(|j, _| {
        let ae = out.e1[j].abs();
        let le = ln_abs(ae);
        let (p1, p2) = (out.p1[j], out.p2[j]);
        // Sensitivity envelope of s: e2 plus the sig terms with the ln factor
        // from the rounding of p1, p2; for the Digital law (b) above.
        let sig_terms = if digital {
            let (g1, g2) = (smoothed_abs(ae, p1, delta).0, smoothed_abs(ae, p2, delta).0);
            let core = if ae < 2.0 * delta { 3.0 * f_delta } else { 0.0 };
            (p.alpha1 * g1 + p.alpha2 * g2) * (1.0 + ln_abs(ae.max(delta)) + core)
        } else {
            (p.alpha1 * ae.powf(p1) + p.alpha2 * ae.powf(p2)) * (1.0 + le)
        };
        let s_env = out.e2[j].abs() + sig_terms;
        let s = out.s[j].abs();
        (p.lambda + out.gain1[j]) * (s + s_env)
            + out.gain2[j] * (s.powf(p.rho) + l_sw * s_env)
            + s * dk1
            + s.powf(p.rho) * dk2
    });
    let accel = V2::from_fn(|j, _| {
        let (p1, p2) = (out.p1[j], out.p2[j]);
        let psi = match p.law {
            ControlLaw::Paper => 0.0,
            ControlLaw::Corrected => {
                // Psi = slope e2, slope = sum alpha p a^(p-1), a = max(|e1|, eps):
                // a sum of positive terms; the rounding of (p - 1) (absolute,
                // ~5u, since p may be close to 1) is amplified by |ln a|. The
                // clamp to psi_max is 1-Lipschitz, and when the clamp is
                // active in both precisions the error vanishes: min(.., psi_max).
                let a = out.e1[j].abs().max(p.eps);
                let slope = p.alpha1 * p1 * a.powf(p1 - 1.0) + p.alpha2 * p2 * a.powf(p2 - 1.0);
                (slope * out.e2[j].abs()).min(p.psi_max) * (1.0 + ln_abs(a))
            }
            ControlLaw::Digital => {
                // Psi = slope e2 on the smoothed surface, (b) above.
                let ae = out.e1[j].abs();
                let slope = p.alpha1 * smoothed_abs(ae, p1, delta).1
                    + p.alpha2 * smoothed_abs(ae, p2, delta).1;
                let core = if ae < 2.0 * delta {
                    3.0 / p_min * (1.0 + f_delta)
                } else {
                    0.0
                };
                (slope * out.e2[j].abs()).min(p.psi_max) * (1.0 + ln_abs(ae.max(delta)) + core)
            }
        };
        inp.ddqd[j].abs() + psi
    });
    equivalent_envelope(m, inp, &accel) + reach
}

/// Envelope of AGITSMC's `w = k2 (sig^g3(e1) + sig^g4(e1)) + k3 sig^gv(e2)`:
/// gamma3 and gamma4 are exact, so only the base's relative error (times the
/// exponent) counts for them; gv = 2 gamma4 / (1 + gamma4) is rounded, hence
/// the ln factor for the e2 term.
fn w_envelope(p: &AgitsmcParams<f64>, e1: f64, e2: f64) -> f64 {
    let gv = 2.0 * p.gamma4 / (1.0 + p.gamma4);
    let (a1, a2) = (e1.abs(), e2.abs());
    p.k2 * (a1.powf(p.gamma3) * (1.0 + p.gamma3) + a1.powf(p.gamma4) * (1.0 + p.gamma4))
        + p.k3 * a2.powf(gv) * (1.0 + gv + ln_abs(a2))
}

/// Error envelopes of AGITSMC's first two steps from a fresh controller.
///
/// Step A: `u = bias + H (qd'' - w - beta e2)` (s = 0, K_hat = 0).
/// Step B: `s = e2_B + Ts w_A - e2_A d`, `d = exp(-beta (t_B - t_A))`, whose
/// relative error is ~u (2 + 2 beta (t_B - t_A)) (the rounding of the exponent
/// is amplified by its size), and `u = bias + H (qd'' - w - beta e2_A d) - k1 s`
/// (K_hat is still exactly 0: it grew by `Ts gamma_k |s_A| = 0`).
fn agitsmc_envelope(
    p: &AgitsmcParams<f64>,
    m: &Planar2Dof<f64>,
    a: (&StepInput<f64, 2>, &StepOutput<f64, 2>),
    b: (&StepInput<f64, 2>, &StepOutput<f64, 2>),
) -> (V2, V2) {
    let (ia, oa) = a;
    let (ib, ob) = b;
    let w_a = V2::from_fn(|j, _| w_envelope(p, oa.e1[j], oa.e2[j]));
    let w_b = V2::from_fn(|j, _| w_envelope(p, ob.e1[j], ob.e2[j]));
    let acc_a = V2::from_fn(|j, _| ia.ddqd[j].abs() + w_a[j] + p.beta * oa.e2[j].abs());
    let env_a = equivalent_envelope(m, ia, &acc_a);
    let dt = ib.t - ia.t;
    let decay = (-p.beta * dt).exp() * (1.0 + p.beta * dt);
    let glob = V2::from_fn(|j, _| oa.e2[j].abs() * decay);
    let acc_b = V2::from_fn(|j, _| ib.ddqd[j].abs() + w_b[j] + p.beta * glob[j]);
    let s_env = V2::from_fn(|j, _| ob.e2[j].abs() + p.ts * w_a[j] + glob[j] + ob.s[j].abs());
    let env_b = equivalent_envelope(m, ib, &acc_b) + s_env * p.k1;
    (env_a, env_b)
}

/// `max_i |u32_i - u64_i| / (u E_i)` (0 when both are equal).
fn ratio(u32_: &Vector2<f32>, u64_: &V2, env: &V2) -> f64 {
    (0..2)
        .map(|j| {
            let d = (f64::from(u32_[j]) - u64_[j]).abs();
            if d == 0.0 {
                0.0
            } else {
                d / (U32 * env[j] + TOL_ABS)
            }
        })
        .fold(0.0, f64::max)
}

/// Casts parameters to `f32`-representable values (in f64).
fn f32_exact_ofa(p: &OfastsmcParams<f64>) -> OfastsmcParams<f64> {
    p.cast::<f32>().cast::<f64>()
}

/// [`new_ofa`], but a Digital-law `lambda` bound rejection skips the case.
fn new_ofa_or_skip<T: Real>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
) -> Result<Ofa<T>, TestCaseError> {
    match Ofa::<T>::new(p.cast(), m.cast()) {
        Err(e) if is_lambda_bound(&e) => Err(TestCaseError::reject("lambda bound after rounding")),
        _ => new_ofa::<T>(p, m),
    }
}

/// Runs the comparison of property 6 on one case and returns the largest
/// ratio `|u32 - u64| / (u E)` of the steps compared.
fn f32_f64_ratio(
    po: &OfastsmcParams<f64>,
    pa: &AgitsmcParams<f64>,
    m: &Planar2Dof<f64>,
    x: &StepInput<f64, 2>,
    y: &StepInput<f64, 2>,
) -> Result<(f64, f64), TestCaseError> {
    let m = m.cast::<f32>().cast::<f64>();
    let po = f32_exact_ofa(po);
    let pa = AgitsmcParams {
        torque_limit: None,
        ..pa.cast::<f32>().cast::<f64>()
    };
    let (x32, y32) = (cast_input::<f32>(x), cast_input::<f32>(y));
    let x64 = widen(&x32);

    // OFASTSMC, one step. Rounding the parameters and the model to f32 moves
    // b mu / Ts: a Digital case next to its lambda bound may now be rejected
    // in either precision; it is skipped (rare: ~1e-7 relative of the bound).
    let c64 = new_ofa_or_skip::<f64>(&po, &m)?;
    let o32 = new_ofa_or_skip::<f32>(&po, &m)?.step(&x32);
    let o64 = c64.clone().step(&x64);
    prop_assert!(!o32.status.is_fault() && !o64.status.is_fault());
    prop_assert!(
        o32.tau_hat == Vector2::zeros() && o64.tau_hat == Vector2::zeros(),
        "first step: tau_hat must be 0 for every observer"
    );
    let env = ofastsmc_envelope(&po, c64.design(), &m, &x64, &o64);
    let r_o = ratio(&o32.torque, &o64.torque, &env);

    // AGITSMC, two steps (y after x in time).
    let (xa, ya) = if x32.t <= y32.t {
        (x32, y32)
    } else {
        (y32, x32)
    };
    let mut a32 = new_agi::<f32>(&pa, &m)?;
    let mut a64 = new_agi::<f64>(&pa, &m)?;
    let (xw, yw) = (widen(&xa), widen(&ya));
    let (a32_1, a64_1) = (a32.step(&xa), a64.step(&xw));
    let (a32_2, a64_2) = (a32.step(&ya), a64.step(&yw));
    for o in [&a32_1, &a32_2] {
        prop_assert!(!o.status.is_fault() && o.gain1 == Vector2::zeros());
    }
    for o in [&a64_1, &a64_2] {
        prop_assert!(!o.status.is_fault() && o.gain1 == Vector2::zeros());
    }
    prop_assert_eq!(a64_1.s, V2::zeros(), "AGITSMC first step must have s = 0");
    let (env_1, env_2) = agitsmc_envelope(&pa, &m, (&xw, &a64_1), (&yw, &a64_2));
    let r_a = ratio(&a32_1.torque, &a64_1.torque, &env_1).max(ratio(
        &a32_2.torque,
        &a64_2.torque,
        &env_2,
    ));
    Ok((r_o, r_a))
}

// ---------------------------------------------------------------------------
// 7. Parameter validation
// ---------------------------------------------------------------------------

/// Names of the `f64` fields of [`OfastsmcParams`], in declaration order.
const OFA_FIELDS: [&str; 21] = [
    "ts",
    "lambda",
    "alpha1",
    "alpha2",
    "rho",
    "gamma1",
    "gamma2",
    "kappa1",
    "kappa2",
    "phi",
    "k1_0",
    "k2_0",
    "k_max",
    "lambda0",
    "dead_zone",
    "eps",
    "psi_max",
    "eso_omega",
    "eso_rate_bound",
    "loop_gain_bound",
    "torque_limit",
];

/// Default OFASTSMC parameters with field `name` set to `v`.
fn ofa_with<T: Real>(name: &str, v: T) -> OfastsmcParams<T> {
    let mut p = OfastsmcParams::<T>::default();
    let f = match name {
        "ts" => &mut p.ts,
        "lambda" => &mut p.lambda,
        "alpha1" => &mut p.alpha1,
        "alpha2" => &mut p.alpha2,
        "rho" => &mut p.rho,
        "gamma1" => &mut p.gamma1,
        "gamma2" => &mut p.gamma2,
        "kappa1" => &mut p.kappa1,
        "kappa2" => &mut p.kappa2,
        "phi" => &mut p.phi,
        "k1_0" => &mut p.k1_0,
        "k2_0" => &mut p.k2_0,
        "k_max" => &mut p.k_max,
        "lambda0" => &mut p.lambda0,
        "dead_zone" => &mut p.dead_zone,
        "eps" => &mut p.eps,
        "psi_max" => &mut p.psi_max,
        "eso_omega" => &mut p.eso_omega,
        "eso_rate_bound" => &mut p.eso_rate_bound,
        "loop_gain_bound" => &mut p.loop_gain_bound,
        "torque_limit" => {
            p.torque_limit = Some(v);
            return p;
        }
        _ => unreachable!("unknown OFASTSMC field {name}"),
    };
    *f = v;
    p
}

/// Names of the `f64` fields of [`AgitsmcParams`], in declaration order.
const AGI_FIELDS: [&str; 11] = [
    "ts",
    "beta",
    "k1",
    "k2",
    "k3",
    "gamma3",
    "gamma4",
    "phi",
    "gamma_k",
    "k_max",
    "torque_limit",
];

/// Default AGITSMC parameters with field `name` set to `v`.
fn agi_with<T: Real>(name: &str, v: T) -> AgitsmcParams<T> {
    let mut p = AgitsmcParams::<T>::default();
    let f = match name {
        "ts" => &mut p.ts,
        "beta" => &mut p.beta,
        "k1" => &mut p.k1,
        "k2" => &mut p.k2,
        "k3" => &mut p.k3,
        "gamma3" => &mut p.gamma3,
        "gamma4" => &mut p.gamma4,
        "phi" => &mut p.phi,
        "gamma_k" => &mut p.gamma_k,
        "k_max" => &mut p.k_max,
        "torque_limit" => {
            p.torque_limit = Some(v);
            return p;
        }
        _ => unreachable!("unknown AGITSMC field {name}"),
    };
    *f = v;
    p
}

/// Names of the fields of [`Planar2Dof`], as the errors spell them.
const MODEL_FIELDS: [&str; 7] = [
    "model.m1",
    "model.m2",
    "model.l1",
    "model.l2",
    "model.g",
    "model.fv[0]",
    "model.fv[1]",
];

/// The paper's arm with field `name` set to `v`.
fn model_with<T: Real>(name: &str, v: T) -> Planar2Dof<T> {
    let mut m = Planar2Dof::<T>::default();
    match name {
        "model.m1" => m.m1 = v,
        "model.m2" => m.m2 = v,
        "model.l1" => m.l1 = v,
        "model.l2" => m.l2 = v,
        "model.g" => m.g = v,
        "model.fv[0]" => m.fv[0] = v,
        "model.fv[1]" => m.fv[1] = v,
        _ => unreachable!("unknown model field {name}"),
    }
    m
}

fn ofa_err<T: Real>(p: OfastsmcParams<T>, m: Planar2Dof<T>) -> Option<ParamError> {
    Ofa::<T>::new(p, m).err()
}

fn agi_err<T: Real>(p: AgitsmcParams<T>, m: Planar2Dof<T>) -> Option<ParamError> {
    Agi::<T>::new(p, m).err()
}

/// The error is `NonFinite` naming `field`, and its message names it too.
fn expect_non_finite(err: Option<ParamError>, field: &str) -> Result<(), TestCaseError> {
    let Some(err) = err else {
        return Err(TestCaseError::fail(format!(
            "non-finite `{field}` accepted"
        )));
    };
    prop_assert!(
        matches!(err, ParamError::NonFinite { field: f, .. } if f == field),
        "expected NonFinite {{ {field} }}, got {err:?}"
    );
    let msg = err.to_string();
    prop_assert!(
        msg.contains(&format!("`{field}`")) && msg.contains("finite"),
        "message: {msg}"
    );
    Ok(())
}

/// The error names `field`, and its message names the field and `range`.
fn expect_range(err: Option<ParamError>, field: &str, range: &str) -> Result<(), TestCaseError> {
    let Some(err) = err else {
        return Err(TestCaseError::fail(format!("invalid `{field}` accepted")));
    };
    prop_assert_eq!(err.field(), field, "{:?}", err);
    prop_assert!(!matches!(err, ParamError::NonFinite { .. }), "{err:?}");
    let msg = err.to_string();
    prop_assert!(
        msg.contains(&format!("`{field}`")) && msg.contains(range),
        "message {msg:?} should name `{field}` and the range {range}"
    );
    Ok(())
}

// ---------------------------------------------------------------------------
// 8. The ESO
// ---------------------------------------------------------------------------

/// Unit roundoff of `f64`.
const U64: f64 = f64::EPSILON / 2.0;

/// OFASTSMC cases with the ESO observer.
fn eso_case() -> impl Strategy<Value = (OfastsmcParams<f64>, Planar2Dof<f64>)> {
    ofa_case().prop_map(|(p, m)| {
        let p = OfastsmcParams {
            observer: ObserverKind::Eso,
            ..p
        };
        (p, m)
    })
}

/// Property 8 on one sequence with the ESO: no fault, finite torque and
/// `tau_hat`; the first estimate is exactly 0 (the first update only sets
/// `p_hat = p`); `tau_hat` is the observer's `d_hat` and enters the torque as
/// `-tau_hat`; the command is remembered as `u_prev` for the next update.
fn check_eso_run<T: Real>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    seq: &[StepInput<f64, 2>],
) -> Result<(), TestCaseError> {
    let mut c = new_ofa::<T>(p, m)?;
    for (k, inp) in seq.iter().enumerate() {
        let out = c.step(&cast_input::<T>(inp));
        prop_assert!(
            !out.status.is_fault() && all_finite(&out.torque) && all_finite(&out.tau_hat),
            "step {k}: torque {:?}, tau_hat {:?}, status {:?}",
            out.torque,
            out.tau_hat,
            out.status
        );
        if k == 0 {
            prop_assert_eq!(out.tau_hat, Vector2::zeros(), "first ESO estimate");
        }
        let st = c.state();
        prop_assert!(st.eso.started);
        prop_assert_eq!(out.tau_hat, st.eso.d_hat, "step {}: tau_hat vs d_hat", k);
        // The digital law compensates the estimate filtered by the stated
        // inertia uncertainty (its state's `compensation`); the others whole.
        prop_assert_eq!(out.terms.observer, -st.compensation, "step {}", k);
        if p.law != ControlLaw::Digital {
            prop_assert_eq!(st.compensation, out.tau_hat, "step {}", k);
        }
        prop_assert_eq!(st.u_prev, out.torque, "step {}: u_prev vs torque", k);
    }
    Ok(())
}

/// `(w, a, b, c)` for [`implicit_correction`]: `a` in [1e-3, 1e6], `b` in
/// [1e-6, 1e3], `c` in [1e-10, 1e4] (log-uniform; the observer's own
/// `a = (1 + omega Ts)^2`, `b = Ts k1`, `c = Ts^2 k2` lie inside), and `w` of
/// either sign: log-uniform in [1e-12, 1e8], 0, exactly `c`, or within 1e-6
/// relative of `c` (both sides of the zone's edge).
fn correction_inputs() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (
        log_uniform(1e-3, 1e6),
        log_uniform(1e-6, 1e3),
        log_uniform(1e-10, 1e4),
        0..5u8,
        log_uniform(1e-12, 1e8),
        -1e-6..=1e-6_f64,
        any::<bool>(),
    )
        .prop_map(|(a, b, c, kind, mag, f, neg)| {
            let w = match kind {
                0 | 1 => mag,
                2 => 0.0,
                3 => c,
                _ => c * (1.0 + f),
            };
            (if neg { -w } else { w }, a, b, c)
        })
}

/// Property 8: `(e, sigma) = implicit_correction(w, a, b, c)` in `T` (the
/// inputs rounded to `T`; `u` its unit roundoff).
///
/// Tolerance of the residual `a e + (b sqrt|e| + c) sigma - w`. Outside the
/// zone, `r = sqrt|e|` is computed as `2m / (b + sqrt(b^2 + 4 a m))`,
/// `m = |w| - c`: m 1u, the radicand 3u (a sum of positives), sqrt halves it
/// and adds 1u, then 1u for the sum and 1u for the division, so
/// `r = r* (1 + theta)` with `|theta| <= ~6.5u`, and `e = r^2` has ~14u. With
/// `F(r) = a r^2 + b r + c - |w|`, `F(r*) = 0`, to first order
/// `|F(r)| = |theta| (2 a r*^2 + b r*) <= 2 |theta| (|w| - c) <= 13u |w|`, plus
/// 1u of `a e` for the rounding of `e` itself and ~4u of S for evaluating the
/// residual here (in `f64`: exact widening; for `f32` this part is 2^-29
/// smaller). Inside the zone `c fl(w/c) - w` is within 1u |w|. So
/// `|residual| <= 18u S`, `S = a|e| + b sqrt|e| + c + |w|`; 32u S is used.
/// Underflow: with these ranges `m >= ~ulp(c)/2`, so `r^2 >= ~1e-41`
/// (`f32`, subnormal but not 0) and `e != 0` whenever `|w| > c`; the
/// absolute errors of a subnormal `e` (<= 2^-150 a) are ~1e-23 of 32u S.
fn check_implicit<T: Real>(w: f64, a: f64, b: f64, c: f64, u: f64) -> Result<(), TestCaseError> {
    let (wt, at, bt, ct) = (T::c(w), T::c(a), T::c(b), T::c(c));
    let (et, st) = implicit_correction(wt, at, bt, ct);
    let inside = wt.abs() <= ct;
    if inside {
        prop_assert_eq!(st, wt / ct, "sigma inside the zone");
    }
    let [w, a, b, c, e, sigma] = [wt, at, bt, ct, et, st].map(|x| x.to_f64());
    let case = format!("w {w:e}, a {a:e}, b {b:e}, c {c:e}: e {e:e}, sigma {sigma:e}");
    prop_assert!(sigma.abs() <= 1.0, "|sigma| > 1: {case}");
    prop_assert!(
        e == 0.0 || e.signum() == w.signum(),
        "sign(e) != sign(w): {case}"
    );
    prop_assert_eq!(e == 0.0, inside, "e == 0 iff |w| <= c: {}", case);
    if !inside {
        prop_assert_eq!(sigma, w.signum(), "sigma outside the zone: {}", case);
    }
    let r = e.abs().sqrt();
    let res = a * e + (b * r + c) * sigma - w;
    let scale = a * e.abs() + b * r + c + w.abs();
    prop_assert!(
        res.abs() <= 32.0 * u * scale,
        "residual {res:e} > 32u S = {:e}: {case}",
        32.0 * u * scale
    );
    Ok(())
}

/// Largest absolute component.
fn amax(v: &V2) -> f64 {
    v.x.abs().max(v.y.abs())
}

/// Property 8: [`update`] on an exactly integrated momentum model with a
/// constant true disturbance `d`, `p_k = p_{k-1} + Ts (u + beta + d)` with
/// constant `u` and `beta`, drives `d_hat` to `d`.
///
/// Derivation. With `e = p - p_hat` and `eps = d - d_hat`, an update (after
/// the first, which sets `e = 0`, `eps = d`) is, per joint,
///
/// ```text
/// w = e_{k-1} + Ts eps_{k-1}
/// a e_k + (b |e_k|^(1/2) + c) sigma_k = w,    a = 1 + Ts l1 + Ts^2 l2
/// eps_k = eps_{k-1} - Ts (k2 sigma_k + l2 e_k)
/// ```
///
/// (`beta_prev = beta`, so the trapezoidal mean is exact). Without the
/// super-twisting terms (b = c = 0) this is `x_k = M x_{k-1}` with
/// `M = [[1, Ts], [-Ts l2, a - Ts^2 l2]] / a`; `l1 = 2 omega`,
/// `l2 = omega^2` give trace `2/(1 + omega Ts)` and determinant
/// `1/(1 + omega Ts)^2`: the double eigenvalue `lam = 1/(1 + omega Ts)`, and
/// `M = lam I + N` with `N^2 = 0`, `N = [[-x, Ts], [-Ts omega^2, x]] / a`,
/// `x = omega Ts`. So `M^n = lam^n I + n lam^(n-1) N`, and from
/// `(e, eps) = (0, d)`:
///
/// ```text
/// eps_n = d lam^n (1 + n x / (1 + x)) = d lam^n (1 + n (1 - lam))
/// ```
///
/// which decreases in n (successive ratio <= 1 - (1 - lam)^2). Let n be the
/// smallest with `|d| lam^n (1 + n (1 - lam)) <= tol = 1e-9 (1 + |d|)`
/// (n <= ~3e4 for omega Ts = 1e-3).
///
/// The super-twisting terms do *not* only speed it up, step by step: outside
/// the zone, against the linear step they change `eps_k` by
/// `+(Ts l2 b / a) |e_k|^(1/2) - Ts k2 (1 + 2x)/(1 + x)^2` (times sign e):
/// the `k1 |e|^(1/2)` term shrinks `e_k`, hence the `l2 e_k` correction of
/// d_hat, and can outweigh the `k2` term. E.g. Ts = 4.84e-3,
/// omega = 2779, L = 1, d = 7.53: `eps_1` = 1.022 against the linear 1.006
/// ([`eso_super_twisting_can_slow_a_step`]); over 3e5 random cases of this
/// test `|eps_k|` reached 5.6x the linear bound at intermediate steps. What
/// they do add is the implicit zone: once `|w| <= c`, `e_k = 0` and
/// `sigma = w/c`, so `eps_k = -e_{k-1}/Ts`, and one more zone step (exact
/// when `e_{k-1} = 0`, [`check_eso_exact_in_zone`]) makes the estimate
/// exact. The zone, `|eps| <~ Ts k2 = 1.1 L Ts >= 1.1e-5` N m here, is over
/// 100x wider than tol <= 1e-7, so a trajectory slowed by less than that
/// factor (5.6x measured) is in the zone before the linear bound reaches
/// tol. That is an argument, not a proof (after the entry step, `w` may
/// leave the zone once more if `|e_{k-1}| > c`), so the assertion is made
/// after n + 2 steps, the two zone steps as margin. Measured over the same
/// 3e5 cases: n steps always sufficed, with no margin in the worst case
/// (n = 5); the extra two steps cost nothing.
///
/// First correction, rigorously: from `(e, eps) = (0, d)`, `w = Ts d`, the
/// linear step gives `eps_1 = d (1 - (x/(1 + x))^2)`, and since the implicit
/// `e_1` has the sign of w with `|e_1| <= |w|/a = Ts |d| / (1 + x)^2`, the
/// super-twisting terms move it by exactly
/// `sigma ((x/(1 + x))^2 (k1 |e_1|^(1/2) + Ts k2) - Ts k2)`, at most
/// `max((x/(1 + x))^2 (k1 (Ts |d|)^(1/2)/(1 + x) + Ts k2), Ts k2)` in size
/// (`k1 = 1.5 L^(1/2)`, `k2 = 1.1 L`, documented in `controller_core::eso`).
/// This pins the linear gains `l1 = 2 omega`, `l2 = omega^2`, which the
/// convergence alone does not (the zone rescues a mistuned linear part).
///
/// Rounding floor. The model's own rounding makes the increment of p differ
/// from `Ts (u + beta + d)` by ~u |p|, and `w` is a difference of momenta of
/// size |p|: each update injects an error of ~8u (|p| + Ts |u + beta + d|)
/// in w, i.e. ~8u (|p|/Ts + |u| + |beta| + |d|) in eps (the correction of
/// d_hat is w/Ts in the zone, and at most that outside it), which the stable
/// dynamics sums over ~2 steps in the zone (deadbeat) or with the gain
/// `sum_n ||M^n|| ~ 2/(1 - lam)` times the injection's own `~(1 - lam)`
/// share outside it: `floor = 64u (max|p|/Ts + |u| + |beta| + |d|)` (a factor
/// 2 for the first-order analysis). In `f32` this floor is ~4e-6 |p|/Ts,
/// N m for N m s of momentum over Ts, so the check is made in `f64` only.
fn check_eso_converges(
    (ts, omega, l): (f64, f64, f64),
    d: V2,
    u_cmd: V2,
    beta: V2,
    p0: V2,
) -> Result<(), TestCaseError> {
    let par = EsoParams {
        ts,
        omega,
        rate_bound: l,
    };
    let lam = 1.0 / (1.0 + omega * ts);
    let bound = |d: f64, lam_n: f64, n: usize| d.abs() * lam_n * (1.0 + n as f64 * (1.0 - lam));
    let tol = 1e-9 * (1.0 + amax(&d));
    let (mut n, mut lam_n) = (0, 1.0);
    while bound(amax(&d), lam_n, n) > tol {
        n += 1;
        lam_n *= lam;
    }
    let mut st = update(&par, &EsoState::new(), &p0, &beta, &u_cmd);
    prop_assert_eq!(st.d_hat, V2::zeros(), "first update");
    let (mut p, mut p_max) = (p0, amax(&p0));
    let floor = |p_max: f64| 64.0 * U64 * (p_max / ts + amax(&u_cmd) + amax(&beta) + amax(&d));
    for k in 1..=n + 2 {
        p += (u_cmd + beta + d) * ts;
        st = update(&par, &st, &p, &beta, &u_cmd);
        p_max = p_max.max(amax(&p));
        if k == 1 {
            let (x, k1, k2) = (omega * ts, 1.5 * l.sqrt(), 1.1 * l);
            let q = (x / (1.0 + x)).powi(2);
            for j in 0..2 {
                let eps = d[j] - st.d_hat[j];
                let linear = d[j] * (1.0 - q);
                let st_max =
                    (q * (k1 * (ts * d[j].abs()).sqrt() / (1.0 + x) + ts * k2)).max(ts * k2);
                prop_assert!(
                    (eps - linear).abs() <= st_max + floor(p_max),
                    "joint {j}: eps_1 = {eps:e}, linear step {linear:e}, super-twisting <= {st_max:e}"
                );
            }
        }
    }
    let floor = floor(p_max);
    let err = amax(&(st.d_hat - d));
    prop_assert!(
        err <= tol + floor,
        "after n + 2 = {} steps |d_hat - d| = {err:e} > {tol:e} + floor {floor:e}",
        n + 2
    );
    Ok(())
}

/// Property 8: inside the implicit zone the next estimate is exact. From
/// `e = 0` (`p_hat = p_{k-1}`) and `|d - d_hat| = |eps| <= 0.9 Ts k2`
/// (`k2 = 1.1 L`, the gain documented in `controller_core::eso`), the update
/// sees `w = Ts eps` (up to rounding), `|w| <= c = Ts^2 k2`, so `e_k = 0`,
/// `p_hat = p` exactly, and `d_hat_k = d_hat + Ts k2 (w/c) = d_hat + eps = d`.
///
/// Rounding: w carries ~`dw = 2u (|p| + 4 Ts (|u| + |beta| + |d| + |eps|))`
/// (the model's increment and the drift), which the division by Ts turns
/// into `dw/Ts` in d_hat, plus ~5u (|d| + |eps|) for the last additions; the
/// bound is twice that. `dw` stays below 5% of c (checked: with the ranges
/// here `dw <= ~4e-14` and `c >= 1.1e-9`), so the 10% margin of the zone is
/// never crossed by rounding.
fn check_eso_exact_in_zone(
    (ts, omega, l): (f64, f64, f64),
    d: V2,
    u_cmd: V2,
    beta: V2,
    (p_prev, f): (V2, V2),
) -> Result<(), TestCaseError> {
    let par = EsoParams {
        ts,
        omega,
        rate_bound: l,
    };
    let k2 = 1.1 * l;
    let eps = f * (ts * k2);
    let p = p_prev + (u_cmd + beta + d) * ts;
    let st = EsoState {
        p_hat: p_prev,
        d_hat: d - eps,
        beta_prev: beta,
        started: true,
    };
    let new = update(&par, &st, &p, &beta, &u_cmd);
    prop_assert_eq!(new.p_hat, p, "e must be 0 inside the zone");
    for j in 0..2 {
        let drift = u_cmd[j].abs() + beta[j].abs() + d[j].abs() + eps[j].abs();
        let dw = 2.0 * U64 * (p[j].abs() + 4.0 * ts * drift);
        prop_assert!(dw < 0.05 * ts * ts * k2, "test precondition: dw {dw:e}");
        let err = (new.d_hat[j] - d[j]).abs();
        let b = 2.0 * (dw / ts + 5.0 * U64 * (d[j].abs() + eps[j].abs()));
        prop_assert!(err <= b, "joint {j}: |d_hat - d| = {err:e} > {b:e}");
    }
    Ok(())
}

/// Observer parameters `(Ts, omega, L)` over the ranges of [`ofastsmc_params`].
fn eso_gains() -> impl Strategy<Value = (f64, f64, f64)> {
    (
        sample_time(),
        log_uniform(10.0, 5000.0),
        log_uniform(0.1, 1000.0),
    )
}

// ---------------------------------------------------------------------------
// 9. The Digital law
// ---------------------------------------------------------------------------

/// OFASTSMC cases with the Digital law (those the `lambda` bound rejects are
/// skipped, ~60%).
fn digital_case() -> impl Strategy<Value = (OfastsmcParams<f64>, Planar2Dof<f64>)> {
    let p = ofastsmc_params().prop_map(|p| OfastsmcParams {
        law: ControlLaw::Digital,
        ..p
    });
    (p, model()).prop_filter(
        "Digital law: lambda >= loop_gain_bound mu / ts",
        |(p, m)| passes_lambda_bound(p, m),
    )
}

/// Property 9: the design meets the two sampled-loop bounds it documents
/// ([`Design::new`]), in precision `T` (unit roundoff `u`), besides the
/// ranges of [`check_design_ranges`]:
///
/// - reaching law: `Ts (lambda + K1_hi + K2_hi (1 + rho) phi^(rho-1)) / mu <=
///   b`, the largest slope of `-(lambda + K1) s - K2 |s|^rho sat(s/phi)`
///   (the sat branch has slope `(1 + rho) |s|^rho / phi <= (1 + rho)
///   phi^(rho-1)` inside the layer). Rounding: `b mu / Ts` 2u, the budget's
///   subtraction 1u of `x = b mu / Ts` plus 1u of lambda, the power of phi
///   `~(2 + 2 |ln phi|) u` (exp2 of a rounded `(rho - 1) log2 phi`), so
///   `tol = (16 + 4 |ln phi|) u` relative to x;
/// - surface at `p_min`: `Ts (alpha1 + alpha2) (3 - p_min)/2
///   delta^(p_min - 1) = b` (the cubic's slope at 0; equality by the choice
///   of delta, since `delta^(p_min - 1) = 1/base`). Rounding: delta's
///   relative error `3 (E + 1)(2 + |ln delta|) u` (derivation (a) above
///   `smoothed_abs`) enters divided by E, plus ~8u for the rest:
///   `tol = (3 (E + 1)(2 + |ln delta|)/E + 16) u`.
fn check_digital_design<T: Real>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    u: f64,
) -> Result<(), TestCaseError> {
    let c = new_ofa::<T>(p, m)?;
    check_design_ranges(c.params(), c.design())?;
    let p = c.params().cast::<f64>();
    let d = c.design();
    let (mu, delta) = (d.mu.to_f64(), d.delta.to_f64());
    let (k1_hi, k2_hi) = (d.k1_range.1.to_f64(), d.k2_range.1.to_f64());
    let x = p.loop_gain_bound * mu / p.ts;
    let slope2 = (1.0 + p.rho) * p.phi.powf(p.rho - 1.0);
    let used = p.lambda + k1_hi + k2_hi * slope2;
    let tol = (16.0 + 4.0 * ln_abs(p.phi)) * u;
    prop_assert!(
        used <= x * (1.0 + tol),
        "lambda + K1_hi + K2_hi slope2 = {used:e} > b mu / Ts = {x:e}"
    );
    let p_min = 1.0 / (1.0 + p.kappa1.max(p.kappa2));
    let e = 1.0 / (1.0 - p_min);
    let g0 = p.ts * (p.alpha1 + p.alpha2) * (3.0 - p_min) / 2.0 * delta.powf(p_min - 1.0);
    let tol = (3.0 * (e + 1.0) * (2.0 + ln_abs(delta)) / e + 16.0) * u;
    prop_assert!(
        (g0 / p.loop_gain_bound - 1.0).abs() <= tol,
        "Ts alpha g'(0; p_min) = {g0:e} vs b = {:e} (delta {delta:e}, tol {tol:e})",
        p.loop_gain_bound
    );
    Ok(())
}

/// One step of a copy of the fresh controller `c` at `e1 = e` (`q = e`,
/// `qd = 0`, so `e1 = e` exactly), the other inputs from `x`; with `e2 = 0`
/// (`qd' = q'`) when `e2_zero`.
fn step_at<T: Real>(
    c: &Ofa<T>,
    e: Vector2<T>,
    x: &StepInput<T, 2>,
    e2_zero: bool,
) -> StepOutput<T, 2> {
    let inp = StepInput {
        q: e,
        qd: Vector2::zeros(),
        dqd: if e2_zero { x.dq } else { x.dqd },
        ..*x
    };
    c.clone().step(&inp)
}

/// Property 9 on the smoothed surface, from single fresh steps in `T` (unit
/// roundoff `u`; `eta` the relative offset from the core's edge: 1e-9 in
/// `f64`, 2^-16 in `f32`, where 1e-9 is below an ulp).
///
/// Continuity at `|e1| = delta`: s at `e1 = +-delta (1 + eta)` (the sig^p
/// branch) and `+-delta (1 - eta)` (the cubic), same other inputs. The
/// slope of g on `[delta (1 - eta), delta (1 + eta)]` is at most
/// `(p + 3 eta) delta^(p-1)` (cubic: `delta^(p-1) (p + 3 (1 - p) eta)` at
/// `r = 1 - eta`; sig^p: `p e^(p-1) <= p delta^(p-1)`), so
/// `|ds| <= sum_i alpha_i (p_i + 3 eta) delta^(p_i - 1) |de|` exactly, plus
/// the rounding of the two evaluations: `g` has `~(2 p |log2 delta| + 20) u`
/// (exp2 of a rounded `p log2 delta`, the cubic's ~10 operations without
/// cancellation) and the two additions of s `2u (|e2| + sum alpha |g|)`;
/// twice that per evaluation, two evaluations. A jump (a wrong coefficient
/// of the cubic) would be of order `alpha delta^p`.
///
/// Slope near 0, with `e2 = 0` (no cancellation in s) and `h = delta 2^-20`:
/// s is odd in e1 (bit-exact: the cubic only sees `e` linearly and through
/// `e^2`), and `(s(h) - s(-h)) / (2h) = sum_i alpha_i g_i(h)/h` with
/// `g(h)/h = delta^(p-1) ((3 - p) - (1 - p) (h/delta)^2) / 2`: it must match
/// `S = sum_i alpha_i (3 - p_i)/2 delta^(p_i - 1)` within `(h/delta)^2 +
/// 2u (2 p_max |log2 delta| + 24)` relative. The design's bound
/// `S <= (alpha1 + alpha2)(3 - p_min)/2 delta^(p_min - 1)` is then checked
/// where it follows from `p_i >= p_min`: `f(p) = (3 - p)/2 delta^(p-1)`
/// decreases on `[p_min, 1]` iff `ln delta <= 1/(3 - p)` there, i.e. for
/// `delta <= e^(1/(3 - p_min))` (~1.4 to 1.6 rad). Beyond that the bound
/// fails for `p_i > p_min`: see finding 1 in the module docs.
fn check_digital_surface<T: Real>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    x: &StepInput<f64, 2>,
    neg: [bool; 2],
    eta: f64,
    u: f64,
) -> Result<(), TestCaseError> {
    let c = new_ofa::<T>(p, m)?;
    let x = cast_input::<T>(x);
    let pf = c.params().cast::<f64>();
    let delta_t = c.design().delta;
    let delta = delta_t.to_f64();
    let al = [pf.alpha1, pf.alpha2];
    let sg = Vector2::new(neg[0], neg[1]).map(|n| if n { -T::one() } else { T::one() });
    let at = |f: f64| sg * (delta_t * T::c(f));
    let (oh, ol) = (
        step_at(&c, at(1.0 + eta), &x, false),
        step_at(&c, at(1.0 - eta), &x, false),
    );
    for o in [&oh, &ol] {
        prop_assert!(
            !o.status.is_fault() && all_finite(&o.s),
            "s {:?}, status {:?}",
            o.s,
            o.status
        );
    }
    let l2d = delta.log2().abs();
    for j in 0..2 {
        let (eh, el) = (oh.e1[j].to_f64(), ol.e1[j].to_f64());
        prop_assert!(
            eh.abs() >= delta && el.abs() < delta,
            "not on both sides of delta = {delta:e}: {eh:e}, {el:e}"
        );
        let ps = [oh.p1[j].to_f64(), oh.p2[j].to_f64()];
        let g: Vec<f64> = (0..2).map(|i| al[i] * eh.abs().powf(ps[i])).collect();
        let slope: f64 = (0..2)
            .map(|i| al[i] * (ps[i] + 3.0 * eta) * delta.powf(ps[i] - 1.0))
            .sum();
        let e2 = oh.e2[j].to_f64().abs();
        let rnd = u
            * (2.0 * (e2 + g[0] + g[1])
                + (0..2)
                    .map(|i| g[i] * (2.0 * ps[i] * l2d + 21.0))
                    .sum::<f64>());
        let bound = slope * (eh - el).abs() * (1.0 + 1e-6) + 4.0 * rnd;
        let ds = (oh.s[j] - ol.s[j]).to_f64().abs();
        prop_assert!(
            ds <= bound,
            "joint {j}: s jumps by {ds:e} > {bound:e} across |e1| = delta = {delta:e}"
        );
    }
    // Slope near 0 (skipped if h would be subnormal: not reached by the
    // generators, whose smallest delta is ~1e-15).
    let h = delta_t * T::c(1.0 / f64::from(1u32 << 20));
    if h.to_f64() < 1e-30 {
        return Ok(());
    }
    let (op, om) = (
        step_at(&c, sg * h, &x, true),
        step_at(&c, -(sg * h), &x, true),
    );
    prop_assert_eq!(om.s, -op.s, "s is not odd in e1 at e2 = 0");
    let p_min = 1.0 / (1.0 + pf.kappa1.max(pf.kappa2));
    let hd = h.to_f64() / delta;
    for j in 0..2 {
        let ps = [op.p1[j].to_f64(), op.p2[j].to_f64()];
        let measured = op.s[j].to_f64() / op.e1[j].to_f64();
        let s_act: f64 = (0..2)
            .map(|i| al[i] * (3.0 - ps[i]) / 2.0 * delta.powf(ps[i] - 1.0))
            .sum();
        let rel = hd * hd + 2.0 * u * (2.0 * ps[0].max(ps[1]) * l2d + 24.0);
        prop_assert!(
            (measured - s_act).abs() <= s_act * rel,
            "joint {j}: slope at 0 {measured:e} vs the cubic's {s_act:e}"
        );
        if delta.ln() <= 1.0 / (3.0 - p_min) {
            let s_doc = (al[0] + al[1]) * (3.0 - p_min) / 2.0 * delta.powf(p_min - 1.0);
            prop_assert!(
                measured <= s_doc * (1.0 + rel),
                "joint {j}: slope at 0 {measured:e} > design bound {s_doc:e} (delta {delta:e})"
            );
        }
    }
    Ok(())
}

/// Position of `e1` relative to the core, `e1 = r delta`: inside it, exactly
/// 0, at its edge, or outside it up to 100 delta; either sign.
fn core_ratio() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1.0..=1.0_f64,
        1 => Just(0.0),
        1 => (0.999..=1.001_f64, any::<bool>()).prop_map(|(r, n)| if n { -r } else { r }),
        2 => (log_uniform(1.0, 100.0), any::<bool>()).prop_map(|(r, n)| if n { -r } else { r }),
    ]
}

/// Property 9 (`f64`): the equivalent control is the one *on* the smoothed
/// surface, `Psi = clamp((ds/de1) e2, +-psi_max)`, with ds/de1 the slope of
/// the controller's own s in e1 at fixed e2, from a central difference.
///
/// Psi is read back from the torque's terms: `equivalent = bias + H (qd'' -
/// Psi)`, so `Psi = qd'' - H^-1 (equivalent - bias)` with the model's H and
/// bias at the same state; the controller's and this solve's rounding give
/// `ext = 64u (||H^-1|| (||bias|| + ||H|| ||a||) + |qd''|)` (a the
/// acceleration, max-norms with a factor 2 for the 2x2 products; cond H
/// reaches ~4e4 here, harmless in `f64`).
///
/// The slope: s at `e1 +- h` (e2 = 0, so no cancellation), `h = 1e-4
/// max(|e1|, delta)`. The central difference of g is exact up to
/// `h^2 max|g'''| / 6`: in the core `g''' = -3 (1 - p) delta^(p-3)`, relative
/// to `g' >= p delta^(p-1)` that is `(h/delta)^2 (1 - p)/(2p) < 6e-8`; on
/// sig^p `|g'''| / g' <= 2/e^2`, `< 1e-8`. Where `[e1 - h, e1 + h]` contains
/// `|e1| = delta`, g'' jumps by `(1 - p)(3 - p) delta^(p-2)` (g is only C^1
/// there) and the error is up to `(h/delta)(1 - p)(3 - p)/(2p) <= 16.5
/// h/delta` relative (p >= 1/11). Rounding of the difference: `~100u |s| /
/// h <= ~1e-10` relative. So `|Psi - slope e2| <= (1e-6 + [edge] 20 h/delta)
/// |slope e2| + ext`; where `|slope e2|` is within that of psi_max or above,
/// only `|Psi| <= psi_max` is checked (the clamp).
fn check_digital_psi(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    x: &StepInput<f64, 2>,
    r: [f64; 2],
    e2: [f64; 2],
) -> Result<(), TestCaseError> {
    let c = new_ofa::<f64>(p, m)?;
    let delta = c.design().delta;
    let e2v = V2::new(e2[0], e2[1]);
    let inp = StepInput {
        q: V2::new(r[0], r[1]) * delta,
        qd: V2::zeros(),
        dqd: x.dq - e2v,
        ..*x
    };
    let out = c.clone().step(&inp);
    prop_assert!(!out.status.is_fault(), "{:?}", out.status);
    let dy = m.dynamics(&inp.q, &inp.dq);
    let h_inv = dy.h.try_inverse().expect("H is positive definite");
    let bias = dy.bias(&inp.dq);
    let accel = h_inv * (out.terms.equivalent - bias);
    let psi = inp.ddqd - accel;
    let ext = 64.0
        * U64
        * (h_inv.abs().max() * 2.0 * (amax(&bias) + dy.h.abs().max() * 2.0 * amax(&accel))
            + amax(&inp.ddqd));
    for j in 0..2 {
        let e1 = out.e1[j];
        let h = 1e-4 * e1.abs().max(delta);
        let s_at = |e: f64| {
            let mut q = inp.q;
            q[j] = e;
            let at = StepInput {
                q,
                dqd: inp.dq,
                ..inp
            };
            c.clone().step(&at).s[j]
        };
        let slope = (s_at(e1 + h) - s_at(e1 - h)) / (2.0 * h);
        let want = slope * e2[j];
        let edge = (e1.abs() - delta).abs() <= h;
        let rel = 1e-6 + if edge { 20.0 * h / delta } else { 0.0 };
        let tol = rel * want.abs() + ext;
        if want.abs() + tol >= p.psi_max {
            prop_assert!(
                psi[j].abs() <= p.psi_max + ext,
                "joint {j}: |Psi| > psi_max"
            );
        } else {
            prop_assert!(
                (psi[j] - want).abs() <= tol,
                "joint {j}: Psi = {:e}, slope of s x e2 = {want:e} (e1 = {e1:e}, delta = {delta:e})",
                psi[j]
            );
        }
    }
    Ok(())
}

/// Property 9 over a sequence: s (and the torque) finite, no fault.
fn check_digital_run<T: Real>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    seq: &[StepInput<f64, 2>],
) -> Result<(), TestCaseError> {
    let mut c = new_ofa::<T>(p, m)?;
    for (k, inp) in seq.iter().enumerate() {
        let out = c.step(&cast_input::<T>(inp));
        prop_assert!(
            !out.status.is_fault() && all_finite(&out.s) && all_finite(&out.torque),
            "step {k}: s {:?}, torque {:?}, status {:?}",
            out.s,
            out.torque,
            out.status
        );
    }
    Ok(())
}

/// `x` moved by `n` ulps (positive finite `x`).
trait Ulps: Real {
    fn ulps(self, n: i32) -> Self;
}

impl Ulps for f32 {
    fn ulps(self, n: i32) -> Self {
        f32::from_bits(self.to_bits().wrapping_add_signed(n))
    }
}

impl Ulps for f64 {
    fn ulps(self, n: i32) -> Self {
        f64::from_bits(self.to_bits().wrapping_add_signed(i64::from(n)))
    }
}

/// Property 7 for the Digital law's `lambda` bound, in precision `T`:
/// `Ofastsmc::new` fails with `OutOfRange { field: "lambda" }` exactly when
/// `loop_gain_bound * mu / ts <= lambda`, evaluated in `T` with the same
/// operations (then `x - lambda <= 0` iff `x <= lambda`, exactly: a
/// floating-point subtraction of finite values is 0 only for equal values
/// and keeps the sign otherwise), with `lambda` at the bound, one ulp on
/// either side, or a random factor in [0.1, 10] of it. The other laws
/// accept the same parameters.
fn check_lambda_bound<T: Ulps>(
    p: &OfastsmcParams<f64>,
    m: &Planar2Dof<f64>,
    choice: u8,
    f: f64,
) -> Result<(), TestCaseError> {
    let mut pt = OfastsmcParams {
        law: ControlLaw::Digital,
        ..p.cast::<T>()
    };
    let mt = m.cast::<T>();
    // The printed observer's bound lambda0 < mu (checked before the law's
    // bounds) is not the subject here: keep lambda0 within it.
    pt.lambda0 = pt.lambda0.min(T::c(0.5) * mt.inertia_lower_bound());
    // The design's other bound, checked first: a surface too stiff for the
    // sample time is rejected naming `ts` (tested on its own elsewhere).
    let p_min = T::one() / (T::one() + pt.kappa1.max(pt.kappa2));
    let base =
        pt.ts * (pt.alpha1 + pt.alpha2) * (T::c(3.0) - p_min) / (T::c(2.0) * pt.loop_gain_bound);
    if base >= T::one() {
        return Err(TestCaseError::reject("surface too stiff for ts"));
    }
    let x = pt.loop_gain_bound * mt.inertia_lower_bound() / pt.ts;
    pt.lambda = match choice {
        0 => x,
        1 => x.ulps(-1),
        2 => x.ulps(1),
        _ => x * T::c(f),
    };
    prop_assert!(pt.lambda > T::zero() && pt.lambda.is_finite());
    let err = Ofa::<T>::new(pt, mt).err();
    if x <= pt.lambda {
        expect_range(err, "lambda", "(0, loop_gain_bound * mu / ts)")?;
        let lambda = pt.lambda.to_f64();
        prop_assert!(
            matches!(err, Some(ParamError::OutOfRange { value, .. }) if value == lambda),
            "{err:?}"
        );
    } else {
        prop_assert!(
            err.is_none(),
            "lambda = {:?} < {x:?} rejected: {err:?}",
            pt.lambda
        );
    }
    for law in [ControlLaw::Paper, ControlLaw::Corrected] {
        let e = Ofa::<T>::new(OfastsmcParams { law, ..pt }, mt).err();
        prop_assert!(e.is_none(), "{law:?} rejected: {e:?}");
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// The properties
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(256))]

    /// Property 1: finite torque and no fault, both controllers, both
    /// precisions, over STEPS samples in a row.
    #[test]
    fn finite_torque(
        (po, m) in ofa_case(),
        pa in agitsmc_params(),
        seq in sequence(STEPS),
    ) {
        check_finite_run::<f64>(&po, &pa, &m, &seq)?;
        check_finite_run::<f32>(&po, &pa, &m, &seq)?;
    }

    /// Property 1 with times in any order: still finite torque and no fault
    /// (see the module docs: AGITSMC clamps its elapsed time at zero).
    #[test]
    fn finite_torque_any_time_order(
        (po, m) in ofa_case(),
        pa in agitsmc_params(),
        seq in vec(sample(), STEPS),
        times in vec(0.0..=T_MAX, STEPS),
    ) {
        let seq: Vec<_> = seq.into_iter().zip(times).map(|(x, t)| StepInput { t, ..x }).collect();
        check_finite_run::<f64>(&po, &pa, &m, &seq)?;
        check_finite_run::<f32>(&po, &pa, &m, &seq)?;
    }

    /// Property 2: p1, p2 in [1/(1+kappa), 1], strictly below 1 where
    /// representable (see `check_exponents`).
    #[test]
    fn exponents_in_range((p, m) in ofa_case(), seq in sequence(STEPS)) {
        run_exponents::<f64>(&p, &m, &seq, f64::EPSILON)?;
        run_exponents::<f32>(&p, &m, &seq, f64::from(f32::EPSILON))?;
    }

    /// Properties 3 and 4 (gains monotone and bounded; torque limit), with
    /// and without a torque limit.
    #[test]
    fn gains_monotone_bounded(
        (po, m) in ofa_case(),
        pa in agitsmc_params(),
        seq in sequence(STEPS),
    ) {
        check_ofa_gains_and_limit::<f64>(&po, &m, &seq)?;
        check_ofa_gains_and_limit::<f32>(&po, &m, &seq)?;
        check_agi_gains_and_limit::<f64>(&pa, &m, &seq)?;
        check_agi_gains_and_limit::<f32>(&pa, &m, &seq)?;
    }

    /// Property 4 with a torque limit always set, log-uniform in
    /// [0.1, 1e6] N m: torques in the box range from ~0 to ~1e6 N m, so both
    /// branches are well covered (measured: ~70% of OFASTSMC steps and ~63%
    /// of AGITSMC steps clip at least one joint).
    #[test]
    fn torque_limit_respected(
        (po, m) in ofa_case(),
        pa in agitsmc_params(),
        lim in log_uniform(0.1, 1e6),
        seq in sequence(STEPS),
    ) {
        let po = OfastsmcParams { torque_limit: Some(lim), ..po };
        let pa = AgitsmcParams { torque_limit: Some(lim), ..pa };
        check_ofa_gains_and_limit::<f64>(&po, &m, &seq)?;
        check_ofa_gains_and_limit::<f32>(&po, &m, &seq)?;
        check_agi_gains_and_limit::<f64>(&pa, &m, &seq)?;
        check_agi_gains_and_limit::<f32>(&pa, &m, &seq)?;
    }

    /// Property 5: a non-finite value in any single field is rejected with
    /// zero torque and NONFINITE_INPUT, leaves the state untouched, and is
    /// transparent to the following valid samples (also as the very first
    /// sample, before AGITSMC has fixed sigma(0) and t0).
    #[test]
    fn nonfinite_input_is_transparent(
        (po, m) in ofa_case(),
        pa in agitsmc_params(),
        seq in sequence(10),
        inj in injections(10),
    ) {
        run_transparent::<f64>(&po, &pa, &m, &seq, &inj)?;
        run_transparent::<f32>(&po, &pa, &m, &seq, &inj)?;
    }

    /// Property 6: f32 and f64 agree on the same f32 data within
    /// C_FP u E + TOL_ABS (derivation above `U32`).
    #[test]
    fn f32_agrees_with_f64(
        (po, m) in ofa_case(),
        pa in agitsmc_params(),
        x in sample(),
        y in sample(),
        tx in 0.0..=T_MAX,
        ty in 0.0..=T_MAX,
    ) {
        let x = StepInput { t: tx, ..x };
        let y = StepInput { t: ty, ..y };
        let (r_o, r_a) = f32_f64_ratio(&po, &pa, &m, &x, &y)?;
        prop_assert!(r_o <= C_FP, "OFASTSMC |u32 - u64| = {r_o:.1} u E > {C_FP} u E");
        prop_assert!(r_a <= C_FP, "AGITSMC |u32 - u64| = {r_a:.1} u E > {C_FP} u E");
    }

    /// Property 8: with the ESO, no fault and finite torque and tau_hat over
    /// STEPS samples, tau_hat = 0 on the first step and = d_hat after each.
    #[test]
    fn eso_finite_and_consistent((po, m) in eso_case(), seq in sequence(STEPS)) {
        check_eso_run::<f64>(&po, &m, &seq)?;
        check_eso_run::<f32>(&po, &m, &seq)?;
    }

    /// Properties 5 and 8: with the ESO, a non-finite sample leaves the whole
    /// state unchanged (`OfastsmcState` compares `eso` and `u_prev` too) and
    /// is transparent to the following samples.
    #[test]
    fn eso_nonfinite_input_is_transparent(
        (po, m) in eso_case(),
        seq in sequence(10),
        inj in injections(10),
    ) {
        let state = |c: &Ofa<f64>| *c.state();
        check_transparent(new_ofa(&po, &m)?, new_ofa(&po, &m)?, state, &seq, &inj)?;
        let s32: Vec<StepInput<f32, 2>> = seq.iter().map(cast_input::<f32>).collect();
        let state = |c: &Ofa<f32>| *c.state();
        check_transparent(new_ofa(&po, &m)?, new_ofa(&po, &m)?, state, &s32, &inj)?;
    }

    /// Property 8: the implicit super-twisting correction solves its
    /// equation (tolerance derived in `check_implicit`).
    #[test]
    fn implicit_correction_solves((w, a, b, c) in correction_inputs()) {
        check_implicit::<f64>(w, a, b, c, U64)?;
        check_implicit::<f32>(w, a, b, c, U32)?;
    }

    /// Property 8: inside the implicit zone the next estimate is exact.
    #[test]
    fn eso_exact_in_zone(
        g in eso_gains(),
        d in vec2(100.0),
        u_cmd in vec2(100.0),
        beta in vec2(100.0),
        p_prev in vec2(100.0),
        f in (-0.9..=0.9_f64, -0.9..=0.9_f64),
    ) {
        check_eso_exact_in_zone(g, d, u_cmd, beta, (p_prev, V2::new(f.0, f.1)))?;
    }

    /// Property 9: the Digital design meets its documented bounds.
    #[test]
    fn digital_design_bounds((p, m) in digital_case()) {
        check_digital_design::<f64>(&p, &m, U64)?;
        check_digital_design::<f32>(&p, &m, U32)?;
    }

    /// Property 9: the smoothed surface is finite, continuous across
    /// |e1| = delta, odd, and has the cubic's bounded slope at 0.
    #[test]
    fn digital_surface(
        (p, m) in digital_case(),
        x in sample(),
        neg in any::<[bool; 2]>(),
        seq in sequence(STEPS),
    ) {
        check_digital_run::<f64>(&p, &m, &seq)?;
        check_digital_run::<f32>(&p, &m, &seq)?;
        check_digital_surface::<f64>(&p, &m, &x, neg, 1e-9, U64)?;
        check_digital_surface::<f32>(&p, &m, &x, neg, 1.0 / f64::from(1u32 << 16), U32)?;
    }

    /// Property 9: the Digital law's equivalent control is on its surface,
    /// Psi = (ds/de1) e2 (clamped), in f64.
    #[test]
    fn digital_equivalent_control_on_surface(
        (p, m) in digital_case(),
        x in sample(),
        r in (core_ratio(), core_ratio()),
        e2 in ((log_uniform(1e-6, 1.0), any::<bool>()), (log_uniform(1e-6, 1.0), any::<bool>())),
    ) {
        let sgn = |(v, n): (f64, bool)| if n { -v } else { v };
        check_digital_psi(&p, &m, &x, [r.0, r.1], [sgn(e2.0), sgn(e2.1)])?;
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// Property 8: the ESO drives d_hat to a constant disturbance within the
    /// number of steps its linear part needs, plus the two of the implicit
    /// zone (derivation in `check_eso_converges`).
    #[test]
    fn eso_converges(
        g in eso_gains(),
        d in vec2(100.0),
        u_cmd in vec2(100.0),
        beta in vec2(100.0),
        p0 in vec2(100.0),
    ) {
        check_eso_converges(g, d, u_cmd, beta, p0)?;
    }

    /// Property 7: the Digital law's lambda bound, exactly at its edge.
    #[test]
    fn digital_lambda_bound_exact(
        p in ofastsmc_params(),
        m in model(),
        choice in 0..6u8,
        f in log_uniform(0.1, 10.0),
    ) {
        check_lambda_bound::<f64>(&p, &m, choice, f)?;
        check_lambda_bound::<f32>(&p, &m, choice, f)?;
    }

    /// Property 7: NaN, +inf or -inf in any single field of the OFASTSMC or
    /// AGITSMC parameters or of the model gives NonFinite naming that field.
    #[test]
    fn nonfinite_param_names_field(
        i in 0..OFA_FIELDS.len(),
        j in 0..AGI_FIELDS.len(),
        l in 0..MODEL_FIELDS.len(),
        kind in 0..3usize,
    ) {
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][kind];
        let (fo, fa, fm) = (OFA_FIELDS[i], AGI_FIELDS[j], MODEL_FIELDS[l]);
        expect_non_finite(ofa_err(ofa_with(fo, bad), Planar2Dof::default()), fo)?;
        expect_non_finite(ofa_err(ofa_with(fo, bad as f32), Planar2Dof::default()), fo)?;
        expect_non_finite(agi_err(agi_with(fa, bad), Planar2Dof::default()), fa)?;
        expect_non_finite(agi_err(agi_with(fa, bad as f32), Planar2Dof::default()), fa)?;
        expect_non_finite(ofa_err(OfastsmcParams::default(), model_with(fm, bad)), fm)?;
        expect_non_finite(agi_err(AgitsmcParams::default(), model_with(fm, bad as f32)), fm)?;
    }

    /// Property 7: random values outside each range are rejected naming the
    /// field and the range (boundaries included by the weighted `Just`s).
    #[test]
    fn out_of_range_param_names_field(
        nonpos in prop_oneof![Just(0.0), Just(-0.0), -1e3..0.0_f64],
        neg in prop_oneof![Just(-f64::MIN_POSITIVE), -1e3..0.0_f64],
        rho_bad in prop_oneof![Just(0.0), Just(1.0), -10.0..=0.0_f64, 1.0..=10.0_f64],
        g3_bad in prop_oneof![Just(1.0), -10.0..=1.0_f64],
        g4_bad in prop_oneof![Just(0.0), Just(1.0), -10.0..=0.0_f64, 1.0..=10.0_f64],
        above in prop_oneof![Just(1e-9), 1e-9..1e3_f64],
        k_max in 1.0..=1000.0_f64,
        b_bad in prop_oneof![Just(0.0), Just(1.0 + f64::EPSILON), -10.0..=0.0_f64, 1.0..=10.0_f64],
    ) {
        let m = Planar2Dof::<f64>::default();
        let positive = ["ts", "lambda", "alpha1", "alpha2", "kappa1", "kappa2", "phi",
                        "k_max", "lambda0", "eps", "psi_max", "eso_omega", "eso_rate_bound",
                        "torque_limit"];
        for f in positive {
            expect_range(ofa_err(ofa_with(f, nonpos), m), f, "(0, inf)")?;
        }
        for f in ["gamma1", "gamma2", "dead_zone"] {
            expect_range(ofa_err(ofa_with(f, neg), m), f, "[0, inf)")?;
        }
        expect_range(ofa_err(ofa_with("rho", rho_bad), m), "rho", "(0, 1)")?;
        // 1.0 itself is valid: shift the closed end's draws just above it.
        let b_bad = if b_bad == 1.0 { 1.0 + f64::EPSILON } else { b_bad };
        expect_range(ofa_err(ofa_with("loop_gain_bound", b_bad), m), "loop_gain_bound", "(0, 1]")?;
        for f in ["k1_0", "k2_0"] {
            // The other initial gain at k_max (valid), this one just above it.
            let mut p = OfastsmcParams { k_max, k1_0: k_max, k2_0: k_max, ..Default::default() };
            *(if f == "k1_0" { &mut p.k1_0 } else { &mut p.k2_0 }) = k_max + above;
            expect_range(ofa_err(p, m), f, "(0, k_max]")?;
            expect_range(ofa_err(ofa_with(f, nonpos), m), f, "(0, k_max]")?;
        }
        for f in ["ts", "beta", "k1", "k2", "k3", "phi", "k_max", "torque_limit"] {
            expect_range(agi_err(agi_with(f, nonpos), m), f, "(0, inf)")?;
        }
        expect_range(agi_err(agi_with("gamma_k", neg), m), "gamma_k", "[0, inf)")?;
        expect_range(agi_err(agi_with("gamma3", g3_bad), m), "gamma3", "(1, inf)")?;
        expect_range(agi_err(agi_with("gamma4", g4_bad), m), "gamma4", "(0, 1)")?;
        for f in ["model.m1", "model.m2", "model.l1", "model.l2"] {
            expect_range(ofa_err(OfastsmcParams::default(), model_with(f, nonpos)), f, "(0, inf)")?;
            expect_range(agi_err(AgitsmcParams::default(), model_with(f, nonpos)), f, "(0, inf)")?;
        }
        for f in ["model.g", "model.fv[0]", "model.fv[1]"] {
            expect_range(ofa_err(OfastsmcParams::default(), model_with(f, neg)), f, "[0, inf)")?;
        }
    }

    /// The generators only produce valid parameters (in both precisions), so
    /// that the properties above are about valid controllers.
    #[test]
    fn generated_params_are_valid((po, m) in ofa_case(), pa in agitsmc_params()) {
        new_ofa::<f64>(&po, &m)?;
        new_ofa::<f32>(&po, &m)?;
        new_agi::<f64>(&pa, &m)?;
        new_agi::<f32>(&pa, &m)?;
    }
}

/// Property 7, the specific invalid values of the brief, one by one.
#[test]
fn specific_invalid_params() {
    let m = Planar2Dof::<f64>::default();
    let check = |err: Option<ParamError>, field: &str, range: &str| {
        expect_range(err, field, range).unwrap_or_else(|e| panic!("{e}"));
    };
    check(ofa_err(ofa_with("rho", 0.0), m), "rho", "(0, 1)");
    check(ofa_err(ofa_with("rho", 1.0), m), "rho", "(0, 1)");
    check(ofa_err(ofa_with("phi", 0.0), m), "phi", "(0, inf)");
    check(ofa_err(ofa_with("ts", 0.0), m), "ts", "(0, inf)");
    check(ofa_err(ofa_with("ts", -1e-3), m), "ts", "(0, inf)");
    check(ofa_err(ofa_with("lambda", 0.0), m), "lambda", "(0, inf)");
    check(ofa_err(ofa_with("k1_0", 100.5), m), "k1_0", "(0, k_max]");
    check(ofa_err(ofa_with("k2_0", 100.5), m), "k2_0", "(0, k_max]");
    check(ofa_err(ofa_with("gamma1", -1.0), m), "gamma1", "[0, inf)");
    check(
        ofa_err(ofa_with("torque_limit", 0.0), m),
        "torque_limit",
        "(0, inf)",
    );
    check(agi_err(agi_with("gamma3", 1.0), m), "gamma3", "(1, inf)");
    check(agi_err(agi_with("gamma3", 0.5), m), "gamma3", "(1, inf)");
    check(agi_err(agi_with("gamma4", 1.0), m), "gamma4", "(0, 1)");
    check(agi_err(agi_with("ts", 0.0), m), "ts", "(0, inf)");
    check(agi_err(agi_with("ts", -1.0), m), "ts", "(0, inf)");
    check(agi_err(agi_with("phi", 0.0), m), "phi", "(0, inf)");
    check(
        agi_err(agi_with("torque_limit", 0.0), m),
        "torque_limit",
        "(0, inf)",
    );
    check(
        ofa_err(OfastsmcParams::default(), model_with("model.m1", 0.0)),
        "model.m1",
        "(0, inf)",
    );
    check(
        agi_err(AgitsmcParams::default(), model_with("model.m1", 0.0)),
        "model.m1",
        "(0, inf)",
    );
    check(
        ofa_err(ofa_with("eso_omega", 0.0), m),
        "eso_omega",
        "(0, inf)",
    );
    check(
        ofa_err(ofa_with("eso_rate_bound", -1.0), m),
        "eso_rate_bound",
        "(0, inf)",
    );
    for b in [0.0, 1.5] {
        check(
            ofa_err(ofa_with("loop_gain_bound", b), m),
            "loop_gain_bound",
            "(0, 1]",
        );
    }
    // The Digital law's lambda bound: b mu / Ts = 81.7 for the paper's arm
    // at Ts = 1 ms, b = 1.
    let digital = |lambda: f64| OfastsmcParams {
        law: ControlLaw::Digital,
        lambda,
        ..Default::default()
    };
    check(
        ofa_err(digital(100.0), m),
        "lambda",
        "loop_gain_bound * mu / ts",
    );
    assert!(ofa_err(digital(10.0), m).is_none());
    // K(0) = K_max is allowed (closed end), loop_gain_bound = 1 too, and the
    // defaults are valid.
    assert!(ofa_err(ofa_with("loop_gain_bound", 1.0), m).is_none());
    assert!(ofa_err(ofa_with("k1_0", 100.0), m).is_none());
    assert!(ofa_err(OfastsmcParams::default(), m).is_none());
    assert!(agi_err(AgitsmcParams::default(), m).is_none());
    // NaN names exactly its field, for every field (deterministic sweep).
    for f in OFA_FIELDS {
        expect_non_finite(ofa_err(ofa_with(f, f64::NAN), m), f).unwrap_or_else(|e| panic!("{e}"));
    }
    for f in AGI_FIELDS {
        expect_non_finite(agi_err(agi_with(f, f64::NAN), m), f).unwrap_or_else(|e| panic!("{e}"));
    }
    for f in MODEL_FIELDS {
        expect_non_finite(
            ofa_err(OfastsmcParams::default(), model_with(f, f64::NAN)),
            f,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    }
}

/// Documents the rounding of property 2: at |q'| = 50 (inside the box) the
/// exponent is exactly 1.0 in both precisions, the correctly rounded value of
/// 1/(1 + kappa e^-50), not an implementation error.
#[test]
fn exponent_rounds_to_one_at_the_box_edge() {
    let z = Vector2::zeros();
    let inp = StepInput {
        t: 0.0,
        q: z,
        dq: Vector2::new(50.0, 0.0),
        qd: Vector2::new(0.1, 0.1),
        dqd: z,
        ddqd: Vector2::new(100.0, 0.0),
        tau_applied: None,
    };
    let mut c = Ofa::<f64>::new(OfastsmcParams::default(), Planar2Dof::default()).unwrap();
    let out = c.step(&inp);
    assert_eq!(1.0 / (1.0 + 2.0 * (-50.0_f64).exp()), 1.0);
    assert_eq!((out.p1.x, out.p2.x), (1.0, 1.0));
    assert!(out.p1.y < 1.0 && out.p2.y < 1.0); // x = 0: p = 1/3
    let mut c = Ofa::<f32>::new(OfastsmcParams::default(), Planar2Dof::default()).unwrap();
    let out = c.step(&cast_input::<f32>(&inp));
    assert_eq!((out.p1.x, out.p2.x), (1.0, 1.0));
}

/// Prints the largest ratio |u32 - u64| / (u E) over many cases, the
/// evidence for C_FP: `cargo test --release --test properties -- --ignored
/// --nocapture`.
#[test]
#[ignore = "measurement, not a check"]
fn f32_f64_observed_ratio() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strat = (
        ofa_case(),
        agitsmc_params(),
        sample(),
        sample(),
        0.0..=T_MAX,
        0.0..=T_MAX,
    );
    // OFASTSMC by law (Paper, Corrected, Digital), then AGITSMC.
    let mut worst = [0.0_f64; 4];
    for _ in 0..100_000 {
        let ((po, m), pa, x, y, tx, ty) = strat.new_tree(&mut runner).unwrap().current();
        let x = StepInput { t: tx, ..x };
        let y = StepInput { t: ty, ..y };
        let r = match f32_f64_ratio(&po, &pa, &m, &x, &y) {
            Ok(r) => r,
            Err(TestCaseError::Reject(_)) => continue,
            Err(e) => panic!("{e}"),
        };
        let law = po.law as usize;
        worst[law] = worst[law].max(r.0);
        worst[3] = worst[3].max(r.1);
    }
    println!(
        "largest |u32 - u64| / (u E) over 100000 cases: OFASTSMC Paper {:.3}, Corrected {:.3}, \
         Digital {:.3}; AGITSMC {:.3}",
        worst[0], worst[1], worst[2], worst[3]
    );
}

/// A sample with `q` and `q' = qd'` per joint, everything else zero (so
/// `e1 = q`, `e2 = 0`).
fn input_at<T: Real>(q: [f64; 2], dq: [f64; 2]) -> StepInput<T, 2> {
    let z = Vector2::zeros();
    StepInput {
        t: T::zero(),
        q: Vector2::new(T::c(q[0]), T::c(q[1])),
        dq: Vector2::new(T::c(dq[0]), T::c(dq[1])),
        qd: z,
        dqd: Vector2::new(T::c(dq[0]), T::c(dq[1])),
        ddqd: z,
        tau_applied: None,
    }
}

/// Finding 1 (module docs), fixed; the test checks the fix. It was: for a
/// wide core the Digital surface's slope at `e1 = 0` exceeded the
/// sampled-loop bound its design documents,
/// `Ts alpha g'(0) <= b`. Here `Ts (alpha1 + alpha2) = 5 > b = 1`, which no
/// `delta` can satisfy at `p1 = 1` (`|q'| = 50`, `p1` rounds to 1): measured
/// `Ts slope = 3`, design bound 1 (delta = 17.2 rad).
#[test]
fn finding_1_fixed_unboundable_slope_is_rejected_naming_ts() {
    // Fixed: parameters for which no width can bound the slope (here
    // base = 0.05 * 100 * (3 - 1/3) / 2 = 6.7 >= 1) are rejected naming `ts`;
    // just inside the limit the bound holds.
    let p = OfastsmcParams::<f64> {
        law: ControlLaw::Digital,
        ts: 0.05,
        alpha1: 50.0,
        alpha2: 50.0,
        lambda: 1.0,
        inertia_uncertainty: 0.0,
        ..Default::default()
    };
    let err = Ofa::<f64>::new(p, Planar2Dof::default()).unwrap_err();
    assert_eq!(err.field(), "ts", "{err}");
    // base = ts * 100 * (8/3) / 2 = 0.9 at ts = 6.75e-3.
    let p = OfastsmcParams::<f64> { ts: 6.75e-3, ..p };
    let c = Ofa::<f64>::new(p, Planar2Dof::default()).unwrap();
    let h = c.design().delta * 1e-6;
    let out = c.clone().step(&input_at([h, h], [50.0, 50.0]));
    let slope = out.s.x / h;
    assert!(
        p.ts * slope <= p.loop_gain_bound * (1.0 + 1e-9),
        "Ts slope at e1 = 0 is {} > b = {} (delta = {})",
        p.ts * slope,
        p.loop_gain_bound,
        c.design().delta
    );
}

/// Finding 2 (module docs), fixed; the test checks the fix. It was: in
/// `f32` the Digital core's half-width underflowed to 0 for small
/// `Ts alpha` and small `kappa` (here `delta = 3.3e-52` in `f64`), and then
/// `e1 = 0` gave `g'(0) = 0/0`: a NaN `Psi` and a `NONFINITE_OUTPUT` fault
/// for a valid controller and an in-box sample (`q = qd = 0`).
#[test]
fn finding_2_fixed_f32_delta_is_floored_and_e1_zero_does_not_fault() {
    // Fixed: delta is floored at DELTA_FLOOR = 1e-15 rad.
    let p = OfastsmcParams::<f64> {
        law: ControlLaw::Digital,
        ts: 1e-4,
        alpha1: 0.1,
        alpha2: 0.1,
        kappa1: 0.1,
        kappa2: 0.1,
        ..Default::default()
    };
    let mut c = Ofa::<f32>::new(p.cast(), Planar2Dof::default()).unwrap();
    let delta = c.design().delta;
    let out = c.step(&input_at([0.0, 0.0], [0.0, 0.0]));
    assert!(
        !out.status.is_fault(),
        "delta = {delta:e} in f32: status {:?}",
        out.status
    );
}

/// Finding 3 (module docs), fixed; the test checks the fix. It was the
/// same in the other direction: for a small loop-gain bound and large
/// `Ts alpha` delta overflowed `f32` (here `delta = 8e40` in `f64`),
/// `g = inf / inf`, and every step faulted.
#[test]
fn finding_3_fixed_f32_delta_overflow_is_rejected_naming_ts() {
    // Fixed: such parameters (base >= 1, delta would exceed 1 rad) are
    // rejected at construction, naming `ts`.
    let p = OfastsmcParams::<f64> {
        law: ControlLaw::Digital,
        ts: 0.05,
        alpha1: 50.0,
        alpha2: 50.0,
        kappa1: 0.1,
        kappa2: 0.1,
        loop_gain_bound: 1e-3,
        lambda: 1e-3,
        ..Default::default()
    };
    let err = Ofa::<f32>::new(p.cast(), Planar2Dof::default()).unwrap_err();
    assert_eq!(err.field(), "ts", "{err}");
}

/// The counterexample of `check_eso_converges` to "the super-twisting terms
/// only speed the ESO up": on its first correction the implicit
/// super-twisting update leaves a larger error than the linear part alone,
/// `eps_1 = d (1 - x^2/(1 + x)^2)`, x = omega Ts (not a defect: it still
/// converges, and exactly, once in the zone).
#[test]
fn eso_super_twisting_can_slow_a_step() {
    let (ts, omega) = (0.004841801213829867, 2779.466300275622);
    let par = EsoParams {
        ts,
        omega,
        rate_bound: 1.0,
    };
    let (z, d) = (V2::zeros(), V2::repeat(7.529096565054074));
    let st = update(&par, &EsoState::new(), &z, &z, &z);
    let st = update(&par, &st, &(d * ts), &z, &z);
    let x = omega * ts;
    let linear = d.x * (1.0 - (x / (1.0 + x)).powi(2));
    let eps = d.x - st.d_hat.x;
    assert!(eps > 1.01 * linear, "eps_1 = {eps}, linear {linear}");
}
