//! The firmware user's API of the controllers: run-time parameter changes
//! (`set_params`), the bumpless takeover (`reset_with`), the recommended
//! configuration (`OfastsmcParams::sampled`), the `lambda0` bound, the
//! fault-fallback policy (`WithFallback`) and the telemetry description.

use controller_core::board::MAX_DELAY;
use controller_core::{
    Agitsmc, AgitsmcParams, Board, ControlLaw, Controller, FaultPolicy, Manipulator, ObserverKind,
    Ofastsmc, OfastsmcParams, ParamError, Pid, PidParams, Planar2Dof, Real, StepInput, Takeover,
    Telemetry, VelocitySource, WithFallback,
};
use nalgebra::Vector2;

type Ofa<T> = Ofastsmc<T, Planar2Dof<T>, 2>;

/// The one place a test input is written (the struct may grow fields).
fn input<T: Real>(t: f64, q: [f64; 2], dq: [f64; 2], qd: [f64; 2]) -> StepInput<T, 2> {
    let v = |x: [f64; 2]| Vector2::new(T::c(x[0]), T::c(x[1]));
    StepInput {
        t: T::c(t),
        q: v(q),
        dq: v(dq),
        qd: v(qd),
        dqd: Vector2::zeros(),
        ddqd: Vector2::zeros(),
        tau_applied: None,
    }
}

/// A sample of a tracking run at `t`: the arm lags a moving reference.
fn tracking(t: f64) -> StepInput<f64, 2> {
    let qd = [0.5 * (2.0 * t).sin(), 0.3 * t.cos()];
    let q = [qd[0] - 0.02 * (-t).exp(), qd[1] + 0.01];
    input(t, q, [0.1, -0.05], qd)
}

fn sampled<T: Real>() -> Ofa<T> {
    Ofastsmc::new(OfastsmcParams::sampled(), Planar2Dof::default()).unwrap()
}

#[test]
fn sampled_is_the_digital_law_with_the_eso_on_the_paper_values() {
    let p = OfastsmcParams::<f64>::sampled();
    assert_eq!(
        p,
        OfastsmcParams {
            law: ControlLaw::Digital,
            observer: ObserverKind::Eso,
            ..OfastsmcParams::default()
        }
    );
}

#[test]
fn set_params_with_the_same_values_changes_no_output() {
    let mut a = sampled::<f64>();
    let mut b = sampled::<f64>();
    for k in 0..600 {
        if k == 300 {
            b.set_params(*b.params()).unwrap();
        }
        let inp = tracking(k as f64 * 1e-3);
        assert_eq!(a.step(&inp), b.step(&inp), "step {k}");
    }
}

#[test]
fn set_params_keeps_the_state_and_clamps_the_gains_to_the_new_limit() {
    // The printed law adapts K1, K2 freely up to k_max: a large error winds
    // them up within 100 steps.
    let mut c = Ofa::<f64>::new(OfastsmcParams::default(), Planar2Dof::default()).unwrap();
    for k in 0..100 {
        let _ = c.step(&input(k as f64 * 1e-3, [0.0, 0.0], [0.0, 0.0], [1.0, -1.0]));
    }
    let before = *c.state();
    assert!(before.k1.min() > 6.0, "K1 did not adapt: {}", before.k1);
    let k_max = 6.0;
    let p = OfastsmcParams {
        k_max,
        lambda: 12.0,
        ..*c.params()
    };
    c.set_params(p).unwrap();
    let after = *c.state();
    assert_eq!(after.k1, before.k1.map(|k| k.min(k_max)));
    assert_eq!(after.k2, before.k2.map(|k| k.min(k_max)));
    // Everything else carries over unchanged.
    assert_eq!(
        (after.s_prev, after.u_prev, after.eso, after.started),
        (before.s_prev, before.u_prev, before.eso, before.started)
    );
    assert_eq!(c.params().lambda, 12.0);
}

#[test]
fn set_params_refuses_a_law_change_and_invalid_values_and_keeps_the_controller() {
    let mut c = sampled::<f64>();
    let _ = c.step(&tracking(0.0));
    let (params, state) = (*c.params(), *c.state());
    let law = OfastsmcParams {
        law: ControlLaw::Paper,
        ..params
    };
    assert_eq!(
        c.set_params(law),
        Err(ParamError::NotAdjustable { field: "law" })
    );
    let observer = OfastsmcParams {
        observer: ObserverKind::None,
        ..params
    };
    assert_eq!(c.set_params(observer).unwrap_err().field(), "observer");
    let bad = OfastsmcParams { rho: 1.5, ..params };
    let err = c.set_params(bad).unwrap_err();
    assert_eq!(
        err.to_string(),
        "`rho` = 1.5 is not allowed: must be in (0, 1)"
    );
    // The Digital design's bound is checked too.
    let stiff = OfastsmcParams {
        lambda: 1e4,
        ..params
    };
    assert_eq!(c.set_params(stiff).unwrap_err().field(), "lambda");
    assert_eq!((*c.params(), *c.state()), (params, state));
}

/// The first torque after `reset_with` minus the torque taken over, and
/// after a plain reset, at the takeover's input.
fn takeover_jumps<T: Real>(board: Board<T, 2>) -> (f64, f64) {
    let arm = Planar2Dof::<T>::default();
    let inp = input::<T>(2.0, [0.4, -0.3], [0.2, 0.1], [0.42, -0.28]);
    // The other controller held the arm with its gravity torque plus a
    // correction.
    let held = arm.dynamics(&inp.q, &Vector2::zeros()).g + Vector2::new(T::c(1.5), T::c(-0.7));
    let mut c = sampled::<T>().with_board(board).unwrap();
    let gains = Some((Vector2::repeat(T::c(8.0)), Vector2::repeat(T::c(4.0))));
    c.reset_with(&Takeover {
        input: inp,
        torque: held,
        gains,
    });
    let bumpless = (c.step(&inp).torque - held).amax().to_f64();
    c.reset();
    let plain = (c.step(&inp).torque - held).amax().to_f64();
    (bumpless, plain)
}

#[test]
fn reset_with_takes_over_without_a_torque_jump() {
    // The torque of the first step is X - fl(X - u) for the law's torque X
    // without compensation (|X| < 64 N m here): within one rounding of X,
    // 64 * 2^-52 = 1.4e-14 N m in f64 and 64 * 2^-23 = 7.6e-6 N m in f32.
    // The bounds below allow 4 such roundings.
    let (bumpless, plain) = takeover_jumps::<f64>(Board::ideal());
    assert!(bumpless <= 6e-14, "jump {bumpless} N m");
    // Without the preload the same takeover jumps (the check can fail).
    assert!(plain > 1.0, "plain reset jumps only {plain} N m");
    let (bumpless, plain) = takeover_jumps::<f32>(Board::ideal());
    assert!(bumpless <= 3.1e-5, "f32 jump {bumpless} N m");
    assert!(plain > 1.0);
}

/// Boards on which the digital law estimates its state: a differenced
/// velocity from a 16-bit encoder, with every delay from 0 to `MAX_DELAY`
/// samples (with a delay, the prediction over it depends on the preloaded
/// estimate).
fn estimating_boards<T: Real>() -> [Board<T, 2>; MAX_DELAY + 1] {
    std::array::from_fn(|delay| Board {
        q_resolution: Vector2::repeat(T::c(2.0 * std::f64::consts::PI / 65536.0)),
        delay,
        velocity: VelocitySource::Differenced,
        ..Board::ideal()
    })
}

#[test]
fn reset_with_takes_over_without_a_torque_jump_through_the_board_estimator() {
    // The same bounds as on the ideal board (4 roundings of |X| < 64 N m):
    // without a delay one probe gives the estimate; with one the iteration
    // stops at its rounding floor, where the residual X(d) - u - d is a
    // few roundings of X and the torque differs from u by about as much.
    for board in estimating_boards::<f64>() {
        assert!(board.needs_estimation());
        let (bumpless, plain) = takeover_jumps::<f64>(board);
        let delay = board.delay;
        assert!(bumpless <= 6e-14, "delay {delay}: jump {bumpless} N m");
        // The plain reset's first torque is the law's own (about 50 N m
        // from the torque taken over here).
        assert!(plain > 1.0, "delay {delay}: plain jumps {plain} N m");
    }
    for board in estimating_boards::<f32>() {
        let (bumpless, plain) = takeover_jumps::<f32>(board);
        let delay = board.delay;
        assert!(bumpless <= 3.1e-5, "f32 delay {delay}: jump {bumpless} N m");
        assert!(plain > 1.0);
    }
}

#[test]
fn reset_with_clamps_the_given_gains_to_their_ranges() {
    let mut c = sampled::<f64>();
    let inp = tracking(0.0);
    c.reset_with(&Takeover {
        input: inp,
        torque: Vector2::zeros(),
        gains: Some((Vector2::repeat(1e6), Vector2::repeat(-1.0))),
    });
    let d = *c.design();
    assert_eq!(c.state().k1, Vector2::repeat(d.k1_range.1));
    assert_eq!(c.state().k2, Vector2::repeat(d.k2_range.0));
}

#[test]
fn reset_with_a_non_finite_torque_or_gain_is_the_plain_reset() {
    let mut fresh = sampled::<f64>();
    fresh.reset();
    let inp = tracking(0.0);
    let mut c = sampled::<f64>();
    let _ = c.step(&inp);
    c.reset_with(&Takeover {
        input: inp,
        torque: Vector2::new(f64::NAN, 0.0),
        gains: None,
    });
    assert_eq!(c.state(), fresh.state());
    let _ = c.step(&inp);
    c.reset_with(&Takeover {
        input: inp,
        torque: Vector2::zeros(),
        gains: Some((Vector2::repeat(f64::INFINITY), Vector2::zeros())),
    });
    assert_eq!(c.state(), fresh.state());
}

#[test]
fn lambda0_above_the_smallest_inertia_is_refused_with_the_printed_observer() {
    let arm = Planar2Dof::<f64>::default();
    let mu = arm.inertia_lower_bound(); // 0.0817 kg m^2
    let p = |lambda0: f64, observer| OfastsmcParams {
        lambda0,
        observer,
        ..OfastsmcParams::default()
    };
    let err = Ofa::new(p(mu, ObserverKind::Paper), arm).unwrap_err();
    assert_eq!(err.field(), "lambda0");
    assert!(err.to_string().contains("(0, mu)"), "{err}");
    assert!(Ofa::new(p(0.99 * mu, ObserverKind::Paper), arm).is_ok());
    // The ESO does not use lambda0.
    assert!(Ofa::new(p(mu, ObserverKind::Eso), arm).is_ok());
}

#[test]
fn a_fault_step_commands_the_chosen_fallback() {
    let arm = Planar2Dof::<f64>::default();
    let good = tracking(0.0);
    let mut bad_dq = tracking(1e-3);
    bad_dq.dq.x = f64::NAN;
    let mut bad_q = bad_dq;
    bad_q.q.y = f64::INFINITY;
    let run = |policy| {
        let mut c = WithFallback::new(sampled::<f64>(), arm, policy);
        let last = c.step(&good).torque;
        (last, c.step(&bad_dq), c.step(&bad_q))
    };
    let (_, a, b) = run(FaultPolicy::default());
    assert_eq!(FaultPolicy::default(), FaultPolicy::Zero);
    assert!(a.status.is_fault() && a.torque == Vector2::zeros() && b.torque == a.torque);
    let (last, a, b) = run(FaultPolicy::HoldLast);
    assert!(a.status.is_fault() && a.torque == last && b.torque == last);
    let (_, a, b) = run(FaultPolicy::Gravity);
    // G at the measured q while it is finite, then at the last finite q.
    let g = arm.dynamics(&bad_dq.q, &Vector2::zeros()).g;
    assert!(g.amax() > 1.0);
    assert!(a.status.is_fault() && a.torque == g && b.torque == g);
}

#[test]
fn telemetry_says_which_outputs_are_filled_and_the_others_are_zero() {
    let arm = Planar2Dof::<f64>::default();
    let pid = Pid::new(PidParams::default(), arm).unwrap();
    let agi = Agitsmc::new(AgitsmcParams::default(), arm).unwrap();
    let none = Ofa::new(
        OfastsmcParams {
            observer: ObserverKind::None,
            ..OfastsmcParams::sampled()
        },
        arm,
    )
    .unwrap();
    let all = Telemetry {
        surface: true,
        gain1: true,
        gain2: true,
        tau_hat: true,
        exponents: true,
    };
    assert_eq!(sampled::<f64>().telemetry(), all);
    assert_eq!(
        none.telemetry(),
        Telemetry {
            tau_hat: false,
            ..all
        }
    );
    fn check<C: Controller<f64, 2>>(mut c: C) {
        let t = c.telemetry();
        for k in 0..50 {
            let out = c.step(&tracking(k as f64 * 1e-3));
            let zero = |v: &Vector2<f64>| *v == Vector2::zeros();
            assert!(t.gain1 || zero(&out.gain1));
            assert!(t.gain2 || zero(&out.gain2));
            assert!(t.tau_hat || zero(&out.tau_hat));
            assert!(t.exponents || (zero(&out.p1) && zero(&out.p2)));
        }
    }
    assert_eq!(
        pid.telemetry(),
        Telemetry {
            surface: true,
            ..Telemetry::BASIC
        }
    );
    assert_eq!(
        agi.telemetry(),
        Telemetry {
            surface: true,
            gain1: true,
            ..Telemetry::BASIC
        }
    );
    check(pid);
    check(agi);
    check(none);
}

#[test]
fn baselines_set_params_keep_their_state_within_the_new_limits() {
    let arm = Planar2Dof::<f64>::default();
    let mut pid = Pid::new(PidParams::default(), arm).unwrap();
    let mut agi = Agitsmc::new(AgitsmcParams::default(), arm).unwrap();
    for k in 0..200 {
        let inp = input(k as f64 * 1e-3, [0.0, 0.0], [0.0, 0.0], [0.5, -0.5]);
        let _ = (pid.step(&inp), agi.step(&inp));
    }
    let (integral, k_hat) = (pid.state().integral, agi.state().k_hat);
    assert!(
        integral.amax() > 0.05 && k_hat.min() > 0.0,
        "{integral} {k_hat}"
    );
    let integral_limit = 0.05;
    pid.set_params(PidParams {
        integral_limit,
        ..*pid.params()
    })
    .unwrap();
    assert_eq!(
        pid.state().integral,
        integral.map(|i| i.clamp(-integral_limit, integral_limit))
    );
    let before = *agi.state();
    let k_max = 0.5 * k_hat.min();
    agi.set_params(AgitsmcParams {
        k_max,
        ..*agi.params()
    })
    .unwrap();
    assert_eq!(agi.state().k_hat, Vector2::repeat(k_max));
    assert_eq!(
        (agi.state().integral, agi.state().sigma0, agi.state().t0),
        (before.integral, before.sigma0, before.t0)
    );
    let err = pid
        .set_params(PidParams {
            kd: 0.0,
            ..*pid.params()
        })
        .unwrap_err();
    assert_eq!(err.field(), "kd");
    assert_eq!(pid.params().integral_limit, integral_limit);
}
