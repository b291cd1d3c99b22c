//! The four textbook baselines ([`Pid`], [`ComputedTorque`], [`BoundarySmc`],
//! [`SuperTwisting`]) against their documented laws and the [`Controller`]
//! contract.
//!
//! 1. Each law, checked through the exact model: the torque, fed back through
//!    `Planar2Dof::acceleration` (the same model as the controller's), gives
//!    the closed-loop acceleration each module documents (CTC:
//!    `qd'' - kd e2 - kp e1`; SMC: `qd'' - lambda e2 - k sat(s/phi)`; STA:
//!    `qd'' - lambda e2 - k1 |s|^(1/2) sign s + z`), and PID's torque is
//!    `G - m (kp e1 + ki I + kd e2)`, over random states (proptest).
//! 2. The integral states (PID's `I`, STA's `z`) follow their Euler updates,
//!    PID's is clamped to `integral_limit`, and `reset` clears them.
//! 3. A non-finite input gives zero torque, `NONFINITE_INPUT` and an
//!    untouched state; a torque limit bounds `|u|`, sets `SATURATED` and
//!    freezes the integral of the clipped joint.
//! 4. Validation names the field and its range.
//!
//! Tolerance of property 1: the law computes `H a + b` and the check solves
//! `H x = H a + b - b` in closed form; the rounding is bounded by
//! `cond(H) eps` times the largest term. Over the paper arm `cond(H) < 100`
//! (largest eigenvalue about 6 kg m^2, smallest 0.0817) and the terms stay
//! below `1e5` in the box below (`|H a| <= 6 (100 + 20 * 50 + 100 * 10)`,
//! the bias `<= 3e4`), so the error is below `100 * 1e5 * 2.2e-16 * 10`
//! (ten roundings) `= 2.2e-8`; the tests allow `1e-7`.

use controller_core::{
    BoundarySmc, BoundarySmcParams, ComputedTorque, ComputedTorqueParams, Controller, Manipulator,
    ParamError, Pid, PidParams, Planar2Dof, Status, StepInput, SuperTwisting, SuperTwistingParams,
};
use nalgebra::Vector2;
use proptest::prelude::*;

/// Closed-loop acceleration tolerance (rad/s^2), derived in the module docs.
const TOL: f64 = 1e-7;

fn arm() -> Planar2Dof<f64> {
    Planar2Dof::default()
}

fn input(v: [f64; 10]) -> StepInput<f64, 2> {
    StepInput {
        t: 0.0,
        q: Vector2::new(v[0], v[1]),
        dq: Vector2::new(v[2], v[3]),
        qd: Vector2::new(v[4], v[5]),
        dqd: Vector2::new(v[6], v[7]),
        ddqd: Vector2::new(v[8], v[9]),
    }
}

/// `|q|, |qd| <= 10 rad`, `|q'|, |qd'| <= 50 rad/s`, `|qd''| <= 100 rad/s^2`:
/// the wide box of `tests/properties.rs`.
fn state() -> impl Strategy<Value = StepInput<f64, 2>> {
    (
        prop::array::uniform4(-10.0f64..10.0),
        prop::array::uniform4(-50.0f64..50.0),
        prop::array::uniform2(-100.0f64..100.0),
    )
        .prop_map(|(p, v, a)| input([p[0], p[1], v[0], v[1], p[2], p[3], v[2], v[3], a[0], a[1]]))
}

fn accel(inp: &StepInput<f64, 2>, u: &Vector2<f64>) -> Vector2<f64> {
    arm().acceleration(&inp.q, &inp.dq, u).expect("valid arm")
}

fn close(got: &Vector2<f64>, want: &Vector2<f64>) -> bool {
    (got - want).amax() <= TOL
}

fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

fn sign(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

proptest! {
    #[test]
    fn computed_torque_gives_the_linear_error_dynamics(inp in state()) {
        let p = ComputedTorqueParams::<f64>::default();
        let mut c = ComputedTorque::new(p, arm()).unwrap();
        let out = c.step(&inp);
        prop_assert_eq!(out.status, Status::OK);
        let (e1, e2) = (inp.q - inp.qd, inp.dq - inp.dqd);
        let want = inp.ddqd - e2 * p.kd - e1 * p.kp;
        let got = accel(&inp, &out.torque);
        prop_assert!(close(&got, &want), "{got} vs {want}");
        prop_assert_eq!(out.s, e2 + e1 * (p.kp / p.kd));
    }

    #[test]
    fn boundary_smc_gives_its_reaching_law(inp in state()) {
        let p = BoundarySmcParams::<f64>::default();
        let mut c = BoundarySmc::new(p, arm()).unwrap();
        let out = c.step(&inp);
        let (e1, e2) = (inp.q - inp.qd, inp.dq - inp.dqd);
        let s = e2 + e1 * p.lambda;
        prop_assert_eq!(out.s, s);
        let want = inp.ddqd - e2 * p.lambda - s.map(|x| p.k * sat(x / p.phi));
        let got = accel(&inp, &out.torque);
        prop_assert!(close(&got, &want), "{got} vs {want}");
    }

    #[test]
    fn super_twisting_gives_its_law_and_integrates_sign_s(a in state(), b in state()) {
        let p = SuperTwistingParams::<f64>::default();
        let mut c = SuperTwisting::new(p, arm()).unwrap();
        let _ = c.step(&a);
        let s_a = a.dq - a.dqd + (a.q - a.qd) * p.lambda;
        let z = c.state().z;
        prop_assert_eq!(z, -s_a.map(sign) * (p.ts * p.k2));
        // The second step uses z from the first.
        let out = c.step(&b);
        let (e1, e2) = (b.q - b.qd, b.dq - b.dqd);
        let s = e2 + e1 * p.lambda;
        let v = -s.map(|x| p.k1 * x.abs().sqrt() * sign(x)) + z;
        let want = b.ddqd - e2 * p.lambda + v;
        let got = accel(&b, &out.torque);
        prop_assert!(close(&got, &want), "{got} vs {want}");
        // tau_hat = -H z, the disturbance the integral compensates.
        let h = arm().dynamics(&b.q, &b.dq).h;
        prop_assert!((out.tau_hat + h * z).amax() <= TOL);
    }

    #[test]
    fn pid_is_gravity_minus_scaled_pid(a in state(), b in state()) {
        let p = PidParams::<f64> { integral_limit: 1e3, ..Default::default() };
        let mut c = Pid::new(p, arm()).unwrap();
        let _ = c.step(&a);
        let i = c.state().integral;
        prop_assert_eq!(i, (a.q - a.qd) * p.ts);
        let out = c.step(&b);
        let d = arm().dynamics(&b.q, &b.dq);
        let (e1, e2) = (b.q - b.qd, b.dq - b.dqd);
        let want = d.g - d.h.diagonal().component_mul(&(e1 * p.kp + i * p.ki + e2 * p.kd));
        prop_assert!((out.torque - want).amax() <= TOL * want.amax().max(1.0), "{} vs {want}", out.torque);
    }
}

#[test]
fn pid_integral_is_clamped_and_reset() {
    let p = PidParams::<f64>::default();
    let mut c = Pid::new(p, arm()).unwrap();
    // e1 = [1, -1] rad: 0.1 rad s is reached after 100 steps of 1 ms.
    let inp = input([1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    for _ in 0..150 {
        let _ = c.step(&inp);
    }
    assert_eq!(
        c.state().integral,
        Vector2::new(p.integral_limit, -p.integral_limit)
    );
    c.reset();
    assert_eq!(c.state().integral, Vector2::zeros());
}

/// A non-finite field: zero torque, the flag, the state untouched, and the
/// next valid step as if the bad one had not happened.
#[test]
fn non_finite_input_is_refused_by_every_baseline() {
    let good = input([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]);
    let mut bad = good;
    bad.dqd.y = f64::NAN;
    let mut inf = good;
    inf.t = f64::INFINITY;
    fn check<C: Controller<f64, 2> + Clone>(
        mut c: C,
        good: &StepInput<f64, 2>,
        bads: &[StepInput<f64, 2>],
    ) {
        let _ = c.step(good);
        let mut twin = c.clone();
        for bad in bads {
            let out = c.step(bad);
            assert_eq!(out.torque, Vector2::zeros());
            assert!(out.status.contains(Status::NONFINITE_INPUT));
        }
        assert_eq!(c.step(good), twin.step(good));
    }
    let bads = [bad, inf];
    check(Pid::new(PidParams::default(), arm()).unwrap(), &good, &bads);
    check(
        ComputedTorque::new(ComputedTorqueParams::default(), arm()).unwrap(),
        &good,
        &bads,
    );
    check(
        BoundarySmc::new(BoundarySmcParams::default(), arm()).unwrap(),
        &good,
        &bads,
    );
    check(
        SuperTwisting::new(SuperTwistingParams::default(), arm()).unwrap(),
        &good,
        &bads,
    );
}

/// With a torque limit: `|u| <= limit`, `SATURATED`, and the clipped joint's
/// integral frozen. Joint 1 is 2 rad off, joint 2 on its reference, at rest:
/// PID asks about -3360 N m of joint 1 (`G1 - H11 kp 2`) and 11 N m (`G2`)
/// of joint 2, STA about -580 N m and -240 N m (`H v`, `v1 = -k1 sqrt(20)`);
/// a limit of 400 N m clips joint 1 only.
#[test]
fn torque_limit_clips_and_freezes_the_integrals() {
    let far = input([2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let lim = 400.0;
    let mut pid = Pid::new(
        PidParams {
            torque_limit: Some(lim),
            ..Default::default()
        },
        arm(),
    )
    .unwrap();
    let out = pid.step(&far);
    assert!(out.status.contains(Status::SATURATED));
    assert_eq!(out.torque.x, -lim);
    assert!(out.torque.y.abs() < lim);
    // Joint 1 frozen, joint 2 integrates its (zero) error.
    assert_eq!(pid.state().integral, Vector2::zeros());
    let near = input([0.0, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let _ = pid.step(&near);
    assert_eq!(pid.state().integral, Vector2::new(0.0, 0.01 * 1e-3));

    let mut sta = SuperTwisting::new(
        SuperTwistingParams {
            torque_limit: Some(lim),
            ..Default::default()
        },
        arm(),
    )
    .unwrap();
    let out = sta.step(&far);
    assert!(out.status.contains(Status::SATURATED));
    assert_eq!(out.torque.x, -lim);
    assert!(out.torque.y.abs() < lim);
    // Joint 1 clipped: z frozen; joint 2 (s = 0, sign(0) = 1) integrates.
    let k2 = sta.params().k2;
    assert_eq!(sta.state().z, Vector2::new(0.0, -1e-3 * k2));

    // The stateless ones: the clip only (SMC asks about -130 N m here).
    let lim = 5.0;
    for out in [
        ComputedTorque::new(
            ComputedTorqueParams {
                torque_limit: Some(lim),
                ..Default::default()
            },
            arm(),
        )
        .unwrap()
        .step(&far),
        BoundarySmc::new(
            BoundarySmcParams {
                torque_limit: Some(lim),
                ..Default::default()
            },
            arm(),
        )
        .unwrap()
        .step(&far),
    ] {
        assert!(out.status.contains(Status::SATURATED));
        assert!(out.torque.iter().all(|u| u.abs() <= lim));
    }
}

#[test]
fn validation_names_the_field_and_range() {
    let e = PidParams::<f64> {
        integral_limit: 0.0,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(
        e,
        ParamError::NonPositive {
            field: "integral_limit",
            value: 0.0
        }
    );
    let e = BoundarySmcParams::<f32> {
        k: -1.0,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "`k` = -1 is not allowed: must be in [0, inf)"
    );
    let e = SuperTwistingParams::<f64> {
        lambda: f64::INFINITY,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(
        e,
        ParamError::NonFinite {
            field: "lambda",
            range: "(0, inf)"
        }
    );
    let e = ComputedTorqueParams::<f64> {
        torque_limit: Some(0.0),
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.field(), "torque_limit");
    // An invalid nominal model is refused too, naming the model field.
    let bad_arm = Planar2Dof::<f64> {
        l2: 0.0,
        ..Default::default()
    };
    let e = ComputedTorque::new(ComputedTorqueParams::default(), bad_arm).unwrap_err();
    assert_eq!(e.field(), "model.l2");
}

/// One code path for both scalars: the f32 controller agrees with the f64
/// one on an f32-representable sample to f32 rounding. Bound: the torque is
/// a sum of terms up to ~1e3 N m here with cond(H) < 100, so about
/// `100 * 1e3 * 6e-8 * 10 = 6e-2` N m in the worst case; 0.1 N m allowed.
#[test]
fn f32_and_f64_agree() {
    let v = [0.5, 1.0, 0.25, -0.5, 0.75, 0.5, 0.125, 0.0, -1.0, 0.5];
    let inp64 = input(v);
    let inp32 = StepInput {
        t: 0.0f32,
        q: inp64.q.map(|x| x as f32),
        dq: inp64.dq.map(|x| x as f32),
        qd: inp64.qd.map(|x| x as f32),
        dqd: inp64.dqd.map(|x| x as f32),
        ddqd: inp64.ddqd.map(|x| x as f32),
    };
    let a32 = Planar2Dof::<f32>::default();
    let pairs: [(Vector2<f64>, Vector2<f32>); 4] = [
        (
            Pid::new(PidParams::default(), arm())
                .unwrap()
                .step(&inp64)
                .torque,
            Pid::new(PidParams::default(), a32)
                .unwrap()
                .step(&inp32)
                .torque,
        ),
        (
            ComputedTorque::new(ComputedTorqueParams::default(), arm())
                .unwrap()
                .step(&inp64)
                .torque,
            ComputedTorque::new(ComputedTorqueParams::default(), a32)
                .unwrap()
                .step(&inp32)
                .torque,
        ),
        (
            BoundarySmc::new(BoundarySmcParams::default(), arm())
                .unwrap()
                .step(&inp64)
                .torque,
            BoundarySmc::new(BoundarySmcParams::default(), a32)
                .unwrap()
                .step(&inp32)
                .torque,
        ),
        (
            SuperTwisting::new(SuperTwistingParams::default(), arm())
                .unwrap()
                .step(&inp64)
                .torque,
            SuperTwisting::new(SuperTwistingParams::default(), a32)
                .unwrap()
                .step(&inp32)
                .torque,
        ),
    ];
    for (u64_, u32_) in pairs {
        let d = (u64_ - u32_.map(f64::from)).amax();
        assert!(d < 0.1, "{u64_} vs {u32_}");
    }
}
