//! Properties of the fixed-point scalar `Q32` (Q32.32, saturating) over the
//! ranges of docs/fixed-point.md: arithmetic saturates instead of wrapping
//! at the edges of the format, conversions round to nearest, and the
//! OFASTSMC digital law and AGITSMC in `Q32` give the `f64` controllers'
//! torque on the same sample, over the stated ranges of the states.

use controller_core::real::Q32;
use controller_core::{
    Agitsmc, AgitsmcParams, ControlLaw, Controller, ObserverKind, Ofastsmc, OfastsmcParams,
    Planar2Dof, Real, StepInput,
};
use nalgebra::{ComplexField, Vector2};
use proptest::prelude::*;

/// One LSB, `2^-32`.
const LSB: f64 = 1.0 / 4_294_967_296.0;

fn exact(x: i128) -> Q32 {
    Q32::from_bits(x.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64)
}

fn input<T: Real>(
    q: [f64; 2],
    dq: [f64; 2],
    qd: [f64; 2],
    dqd: [f64; 2],
    ddqd: [f64; 2],
) -> StepInput<T, 2> {
    let v = |x: [f64; 2]| Vector2::new(T::c(x[0]), T::c(x[1]));
    StepInput {
        t: T::c(0.0),
        q: v(q),
        dq: v(dq),
        qd: v(qd),
        dqd: v(dqd),
        ddqd: v(ddqd),
        tau_applied: None,
    }
}

fn digital<T: Real>() -> Ofastsmc<T, Planar2Dof<T>, 2> {
    let p = OfastsmcParams::<T> {
        law: ControlLaw::Digital,
        observer: ObserverKind::Eso,
        ..Default::default()
    };
    Ofastsmc::new(p, Planar2Dof::default()).expect("paper parameters")
}

fn agitsmc<T: Real>() -> Agitsmc<T, Planar2Dof<T>, 2> {
    Agitsmc::new(AgitsmcParams::default(), Planar2Dof::default()).expect("paper parameters")
}

/// See `digital_law_in_q32_gives_the_f64_torque`. The model's terms that a
/// sine or cosine scales: the Coriolis and centripetal terms
/// `m2 l1 l2 s2 (|dq1| + |dq2|)^2`, the gravity `(m1 + m2) g l1 + m2 g l2`
/// and `H`'s `cos q2` term times the largest acceleration (`psi_max` + 10),
/// each with the `sin_cos` bound of 2.5e-9, twice (the addition theorem of
/// `sin(q1 + q2)` adds two such errors). `u` is the largest torque of the
/// two joints, not the joint's own: the inertia's coupling `H12` carries
/// each joint's acceleration command, with its relative rounding, into the
/// other joint's torque (found by this property test: joint 1 off by
/// 1.48e-5 N m at a torque of 0.45 N m while joint 2's was -273 N m, at
/// `e1` = 1e-5 rad).
fn tolerance(u: f64, dq: &[f64; 2]) -> f64 {
    let m = Planar2Dof::<f64>::default();
    let v = dq[0].abs() + dq[1].abs();
    let terms =
        m.m2 * m.l1 * m.l2 * (v * v + 60.0) + (m.m1 + m.m2) * m.g * m.l1 + m.m2 * m.g * m.l2;
    1e-5 + 1e-7 * u.abs() + 2.0 * 2.5e-9 * terms
}

#[test]
fn f32_conversions_at_the_edges() {
    for x in [
        0.0f32,
        -0.0,
        1.0,
        -1.5,
        2.3e-10,
        1.1e-10,
        2.0e9,
        2.2e9,
        -2.2e9,
        f32::MAX,
        f32::MIN_POSITIVE,
        1e-45,
    ] {
        assert_eq!(Q32::from_f32(x), Q32::c(f64::from(x)), "{x:e}");
    }
    for q in [Q32::MAX, Q32::MIN, Q32::DELTA, -Q32::DELTA, Q32::ONE] {
        assert_eq!(q.to_f32(), q.to_f64() as f32, "{q}");
    }
}

#[test]
fn overflow_values_are_not_finite_and_swap_under_negation() {
    assert!(!Q32::MAX.is_finite() && !Q32::MIN.is_finite());
    assert_eq!(-Q32::MAX, Q32::MIN);
    assert_eq!(-Q32::MIN, Q32::MAX);
    assert_eq!(Q32::MIN.abs(), Q32::MAX);
    assert!(!Q32::c(f64::NAN).is_finite());
    assert_eq!(Q32::c(f64::INFINITY), Q32::MAX);
    assert_eq!(Q32::c(-1e300), Q32::MIN);
    assert!(!(Q32::ONE / Q32::ZERO).is_finite());
    assert!(!(Q32::ZERO / Q32::ZERO).is_finite());
    assert!(!(Q32::c(-1.0)).sqrt_r().is_finite());
    assert!(!ComplexField::log2(Q32::ZERO).is_finite());
    assert_eq!(Q32::c(-40.0).exp2_r(), Q32::ZERO);
}

#[test]
fn a_non_finite_measurement_gives_the_safe_torque_in_q32() {
    let mut c = digital::<Q32>();
    let out = c.step(&input(
        [f64::NAN, 0.0],
        [0.0; 2],
        [0.5, 0.5],
        [0.0; 2],
        [0.0; 2],
    ));
    assert!(out.status.is_fault());
    assert_eq!(out.torque, Vector2::zeros());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(5_000))]

    /// The integer-only `f32` conversions equal the `f64` ones, for every
    /// `f32` bit pattern (NaN, infinities, subnormals and overflow included)
    /// and every Q32 below `2^53` LSB (where `to_f64` is exact, so
    /// `to_f64() as f32` rounds once).
    #[test]
    fn f32_conversions_equal_the_f64_ones(xb in any::<u32>(), qb in -(1i64 << 53)..(1i64 << 53)) {
        let x = f32::from_bits(xb);
        prop_assert_eq!(Q32::from_f32(x), Q32::c(f64::from(x)), "{:e}", x);
        let q = Q32::from_bits(qb);
        prop_assert_eq!(q.to_f32().to_bits(), (q.to_f64() as f32).to_bits(), "{}", q);
    }

    /// Saturation instead of wrap over the whole format.
    #[test]
    fn arithmetic_saturates_never_wraps(a in any::<i64>(), b in any::<i64>()) {
        let (x, y) = (Q32::from_bits(a), Q32::from_bits(b));
        let (wa, wb) = (i128::from(a), i128::from(b));
        prop_assert_eq!(x + y, exact(wa + wb));
        prop_assert_eq!(x - y, exact(wa - wb));
        prop_assert_eq!(x * y, exact((wa * wb + (1 << 31)) >> 32));
        if b != 0 {
            prop_assert_eq!(x / y, exact((wa << 32) / wb));
        }
    }

    /// Conversions round to nearest (half an LSB) within the range of every
    /// quantity (docs/fixed-point.md: below 1e6 in magnitude).
    #[test]
    fn conversion_rounds_to_nearest(x in -1e6f64..1e6) {
        prop_assert!((Q32::c(x).to_f64() - x).abs() <= 0.5 * LSB + x.abs() * 1e-16);
    }

    /// The digital law's first step (model, ESO start, smoothed surface,
    /// `|s|^rho`, exponents (6)) in Q32 against f64 on the same sample,
    /// over the state ranges of docs/fixed-point.md (positions within
    /// 30 rad, velocities within 500 rad/s, errors from 1e-6 rad). Tolerance
    /// ([`tolerance`]): the kernels' relative errors (below 1e-8) of the
    /// larger joint torque, 1e-7 max |u|, plus 1e-5 N m for the roundings of the surface, plus
    /// `sin_cos`'s absolute error (2.5e-9) times the model terms it scales.
    #[test]
    fn digital_law_in_q32_gives_the_f64_torque(
        q in prop::array::uniform2(-30.0f64..30.0),
        dq in prop::array::uniform2(-500.0f64..500.0),
        e_exp in prop::array::uniform2(-6.0f64..0.0),
        e_neg in prop::array::uniform2(any::<bool>()),
        dqd in prop::array::uniform2(-5.0f64..5.0),
        ddqd in prop::array::uniform2(-10.0f64..10.0),
    ) {
        let e = [0, 1].map(|j| 10f64.powf(e_exp[j]) * if e_neg[j] { -1.0 } else { 1.0 });
        let qd = [q[0] - e[0], q[1] - e[1]];
        let rounded = |x: [f64; 2]| x.map(|v| Q32::c(v).to_f64());
        let (q, dq, qd, dqd, ddqd) = (rounded(q), rounded(dq), rounded(qd), rounded(dqd), rounded(ddqd));
        let fx = digital::<Q32>().step(&input(q, dq, qd, dqd, ddqd));
        let fl = digital::<f64>().step(&input(q, dq, qd, dqd, ddqd));
        prop_assert!(!fx.status.is_fault() && !fl.status.is_fault());
        for j in 0..2 {
            let (a, b) = (fx.torque[j].to_f64(), fl.torque[j]);
            prop_assert!((a - b).abs() <= tolerance(fl.torque.amax(), &dq), "joint {}: {} vs {}", j + 1, a, b);
        }
    }

    /// The same for AGITSMC.
    #[test]
    fn agitsmc_in_q32_gives_the_f64_torque(
        q in prop::array::uniform2(-30.0f64..30.0),
        dq in prop::array::uniform2(-500.0f64..500.0),
        e in prop::array::uniform2(-1.0f64..1.0),
        dqd in prop::array::uniform2(-5.0f64..5.0),
        ddqd in prop::array::uniform2(-10.0f64..10.0),
    ) {
        let qd = [q[0] - e[0], q[1] - e[1]];
        let rounded = |x: [f64; 2]| x.map(|v| Q32::c(v).to_f64());
        let (q, dq, qd, dqd, ddqd) = (rounded(q), rounded(dq), rounded(qd), rounded(dqd), rounded(ddqd));
        let fx = agitsmc::<Q32>().step(&input(q, dq, qd, dqd, ddqd));
        let fl = agitsmc::<f64>().step(&input(q, dq, qd, dqd, ddqd));
        prop_assert!(!fx.status.is_fault() && !fl.status.is_fault());
        for j in 0..2 {
            let (a, b) = (fx.torque[j].to_f64(), fl.torque[j]);
            prop_assert!((a - b).abs() <= tolerance(fl.torque.amax(), &dq), "joint {}: {} vs {}", j + 1, a, b);
        }
    }
}
