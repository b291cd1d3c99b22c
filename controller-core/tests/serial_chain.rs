//! The serial-chain model (`SerialChain`) against the closed-form
//! `Planar2Dof`, and its physics on the PUMA 560: the composite `H q'' +
//! C q' + G + Fv q'` against the recursive Newton-Euler inverse dynamics,
//! `C` against the Christoffel symbols of finite-difference `dH/dq`, `G`
//! against the gradient of the potential energy, the recursive `C q'` and
//! `C^T q'` of `Manipulator::terms` against the products with `C`, the
//! inertia bound, `f32` against `f64`, and the validation errors; and every
//! controller built and stepped with the PUMA 560 (`N = 6`) as its nominal
//! model.
//!
//! States are quasi-random (a Weyl sequence per coordinate), so every run
//! checks the same states and the worst error found is printed.

use controller_core::{
    puma560, Agitsmc, BoundarySmc, ComputedTorque, ControlLaw, Controller, Manipulator,
    ObserverKind, Ofastsmc, OfastsmcParams, ParamError, Pid, Planar2Dof, SerialChain, StepInput,
    SuperTwisting,
};
use nalgebra::{SMatrix, SVector};

/// Coordinate `dim` of state `k`, uniform in `[lo, hi)`: `frac(k sqrt(p))`
/// for the `dim`-th prime `p` (a Weyl sequence, equidistributed).
fn weyl(k: usize, dim: usize, lo: f64, hi: f64) -> f64 {
    const PRIMES: [f64; 24] = [
        2., 3., 5., 7., 11., 13., 17., 19., 23., 29., 31., 37., 41., 43., 47., 53., 59., 61., 67.,
        71., 73., 79., 83., 89.,
    ];
    let x = (0.5 + k as f64 * PRIMES[dim % 24].sqrt()).fract();
    lo + (hi - lo) * x
}

/// State `k` of dimension `N`: `q` in [-pi, pi], `q'` in [-3, 3],
/// `q''` in [-10, 10].
fn state<const N: usize>(k: usize) -> [SVector<f64, N>; 3] {
    let pi = std::f64::consts::PI;
    [
        SVector::from_fn(|i, _| weyl(k, i, -pi, pi)),
        SVector::from_fn(|i, _| weyl(k, N + i, -3.0, 3.0)),
        SVector::from_fn(|i, _| weyl(k, 2 * N + i, -10.0, 10.0)),
    ]
}

/// `max|x - y| / max(1, max|y|)`: relative for quantities of size above 1
/// (in SI units), absolute below.
fn mixed<const R: usize, const C: usize>(x: &SMatrix<f64, R, C>, y: &SMatrix<f64, R, C>) -> f64 {
    (x - y).amax() / y.amax().max(1.0)
}

// Tolerance: 1e-12 in the mixed norm above. Both evaluate the same
// equations in f64 in different orders (closed form against world-frame
// composites), so they differ by a few ulp of the terms (|H| < 6,
// |C q'| < 60, |G| < 30 here); 1e-12 is ~1000 ulp of the largest.
const PLANAR_TOL: f64 = 1e-12;

#[test]
fn planar_chain_equals_planar2dof_at_5000_states() {
    let closed = Planar2Dof::<f64>::default();
    let chain = SerialChain::from_planar(&closed).expect("valid arm");
    let mut worst = [0.0_f64; 9];
    for k in 0..5000 {
        let [q, dq, tau] = state::<2>(k);
        let tau = tau * 5.0;
        let a = closed.dynamics(&q, &dq);
        let b = chain.dynamics(&q, &dq);
        let (ta, tb) = (closed.terms(&q, &dq), chain.terms(&q, &dq));
        let errors = [
            mixed(&b.h, &a.h),
            mixed(&b.c, &a.c),
            mixed(&(b.c * dq), &(a.c * dq)),
            mixed(&tb.c_dq, &ta.c_dq),
            mixed(&tb.ct_dq, &ta.ct_dq),
            mixed(&b.g, &a.g),
            mixed(&b.fv, &a.fv),
            mixed(
                &chain.acceleration(&q, &dq, &tau).expect("solvable"),
                &closed.acceleration(&q, &dq, &tau).expect("solvable"),
            ),
            // `tau` as an acceleration (the same range of sizes).
            mixed(
                &chain.inverse_dynamics(&q, &dq, &tau),
                &closed.inverse_dynamics(&q, &dq, &tau),
            ),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            assert!(e <= PLANAR_TOL, "state {k}: errors {errors:?}");
            *w = w.max(e);
        }
        let p = chain.potential_energy(&q) - closed.potential_energy(&q);
        assert!(p.abs() <= PLANAR_TOL * 30.0, "state {k}: potential {p:e}");
    }
    println!(
        "planar chain vs Planar2Dof, max error: H {:.1e}, C {:.1e}, C q' {:.1e}, \
         terms' C q' {:.1e}, terms' C^T q' {:.1e}, G {:.1e}, Fv {:.1e}, q'' {:.1e}, \
         inverse dynamics {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6], worst[7], worst[8]
    );
}

// Tolerance: 1e-12 mixed, as above: world-frame composites against the
// link-coordinate Newton-Euler pass, nothing shared but the link table;
// the PUMA's torques are below 300 N m here.
#[test]
fn puma560_composite_terms_equal_newton_euler_inverse_dynamics() {
    let arm = puma560::<f64>();
    for k in 0..1000 {
        let [q, dq, ddq] = state::<6>(k);
        let d = arm.dynamics(&q, &dq);
        let e = mixed(
            &(d.h * ddq + d.bias(&dq)),
            &arm.inverse_dynamics(&q, &dq, &ddq),
        );
        assert!(e <= 1e-12, "state {k}: {e:e}");
    }
}

// Tolerance: 1e-12 mixed: the recursive form and the matrix products are
// the same sums of f64 terms (|C q'| < 300 N m here) in different orders
// and groupings, a few hundred terms each.
#[test]
fn puma560_recursive_velocity_terms_equal_the_products_with_the_coriolis_matrix() {
    let arm = puma560::<f64>();
    let mut worst = [0.0_f64; 2];
    for k in 0..1000 {
        let [q, dq, _] = state::<6>(k);
        let d = arm.dynamics(&q, &dq);
        let t = arm.terms(&q, &dq);
        // H, G and Fv come from the same code in both.
        assert_eq!((t.h, t.g, t.fv), (d.h, d.g, d.fv), "state {k}");
        let errors = [
            mixed(&t.c_dq, &(d.c * dq)),
            mixed(&t.ct_dq, &d.c.tr_mul(&dq)),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            assert!(e <= 1e-12, "state {k}: C q', C^T q' errors {errors:?}");
            *w = w.max(e);
        }
    }
    println!(
        "PUMA 560 terms vs C products, max error: C q' {:.1e}, C^T q' {:.1e}",
        worst[0], worst[1]
    );
}

/// `dH/dq_l` by central differences.
fn dh_dq(
    arm: &SerialChain<f64, 6>,
    q: &SVector<f64, 6>,
    l: usize,
    step: f64,
) -> SMatrix<f64, 6, 6> {
    let mut up = *q;
    let mut down = *q;
    up[l] += step;
    down[l] -= step;
    let z = SVector::zeros();
    (arm.dynamics(&up, &z).h - arm.dynamics(&down, &z).h) / (2.0 * step)
}

// Tolerance: central differences with step 1e-5 have truncation error
// ~1e-10 |H'''| and rounding ~1e-16 |H| / 1e-5 ~ 1e-11; 1e-8 (mixed) is far
// above both and far below any wrong term (the entries are O(0.1 .. 10)).
#[test]
fn puma560_coriolis_matrix_is_the_christoffel_one_and_h_dot_minus_2c_is_skew() {
    let arm = puma560::<f64>();
    for k in 0..200 {
        let [q, dq, _] = state::<6>(k);
        let dh: [SMatrix<f64, 6, 6>; 6] = std::array::from_fn(|l| dh_dq(&arm, &q, l, 1e-5));
        let christoffel = SMatrix::<f64, 6, 6>::from_fn(|j, kk| {
            (0..6)
                .map(|l| 0.5 * (dh[l][(j, kk)] + dh[kk][(j, l)] - dh[j][(kk, l)]) * dq[l])
                .sum()
        });
        let h_dot: SMatrix<f64, 6, 6> = (0..6).map(|l| dh[l] * dq[l]).sum();
        let c = arm.dynamics(&q, &dq).c;
        let e = mixed(&c, &christoffel);
        assert!(e <= 1e-8, "state {k}: C vs Christoffel {e:e}");
        let n = h_dot - 2.0 * c;
        let skew = mixed(&(n + n.transpose()), &SMatrix::zeros());
        assert!(skew <= 1e-8, "state {k}: H' - 2C not skew ({skew:e})");
    }
}

// Tolerance: as above, for the gradient of P (|G| < 100 N m).
#[test]
fn puma560_gravity_is_the_gradient_of_the_potential_energy() {
    let arm = puma560::<f64>();
    for k in 0..200 {
        let [q, _, _] = state::<6>(k);
        let g = arm.dynamics(&q, &SVector::zeros()).g;
        let grad = SVector::<f64, 6>::from_fn(|l, _| {
            let mut up = q;
            let mut down = q;
            up[l] += 1e-5;
            down[l] -= 1e-5;
            (arm.potential_energy(&up) - arm.potential_energy(&down)) / 2e-5
        });
        let e = mixed(&g, &grad);
        assert!(e <= 1e-8, "state {k}: {e:e}");
    }
}

#[test]
fn puma560_inertia_never_below_its_stated_bound() {
    let arm = puma560::<f64>();
    let mu = arm.inertia_lower_bound();
    let mut smallest = f64::INFINITY;
    for k in 0..2000 {
        let [q, _, _] = state::<6>(k);
        let h = arm.dynamics(&q, &SVector::zeros()).h;
        smallest = smallest.min(h.symmetric_eigenvalues().min());
    }
    println!("min eigenvalue of H over 2000 states: {smallest} (bound {mu})");
    assert!(smallest >= mu, "{smallest} < {mu}");
}

// Tolerance: f32 evaluates the same equations with 6e-8 relative rounding
// per operation over a few hundred operations with cancellation (the
// world-frame parallel-axis terms are O(|p|^2 m) ~ 20 kg m^2 against
// entries as small as 0.2); 1e-4 mixed is a loose bound on that and far
// below any error of substance.
#[test]
fn puma560_f32_agrees_with_f64() {
    let a64 = puma560::<f64>();
    let a32 = puma560::<f32>();
    let to32 = |v: &SVector<f64, 6>| v.map(|x| x as f32);
    for k in 0..500 {
        let [q, dq, _] = state::<6>(k);
        let d64 = a64.dynamics(&q, &dq);
        let d32 = a32.dynamics(&to32(&q), &to32(&dq));
        let up = |m: &SMatrix<f32, 6, 6>| m.map(f64::from);
        assert!(mixed(&up(&d32.h), &d64.h) <= 1e-4, "state {k}: H");
        assert!(mixed(&up(&d32.c), &d64.c) <= 1e-4, "state {k}: C");
        assert!(mixed(&d32.g.map(f64::from), &d64.g) <= 1e-4, "state {k}: G");
        let t64 = a64.terms(&q, &dq);
        let t32 = a32.terms(&to32(&q), &to32(&dq));
        let up = |v: &SVector<f32, 6>| v.map(f64::from);
        assert!(mixed(&up(&t32.c_dq), &t64.c_dq) <= 1e-4, "state {k}: C q'");
        assert!(
            mixed(&up(&t32.ct_dq), &t64.ct_dq) <= 1e-4,
            "state {k}: C^T q'"
        );
    }
}

#[test]
fn invalid_links_are_rejected_naming_the_field() {
    let mut links = controller_core::puma560::puma560_links::<f64>();
    let g = [0.0, 0.0, -9.81];
    links[2].mass = -1.0;
    let err = SerialChain::new(links, g, 0.1).unwrap_err();
    assert_eq!(err.field(), "chain.links[2].mass");

    let mut links = controller_core::puma560::puma560_links::<f64>();
    links[4].inertia[3] = 1.0; // Ixy = 1 with Ixx = 0.3e-3: not semidefinite
    let err = SerialChain::new(links, g, 0.1).unwrap_err();
    assert_eq!(err.field(), "chain.links[4].inertia");

    let mut links = controller_core::puma560::puma560_links::<f64>();
    links[0].d = f64::NAN;
    let err = SerialChain::new(links, g, 0.1).unwrap_err();
    assert!(matches!(
        err,
        ParamError::NonFinite {
            field: "chain.links[0].d",
            ..
        }
    ));

    let links = controller_core::puma560::puma560_links::<f64>();
    let err = SerialChain::new(links, g, 0.0).unwrap_err();
    assert_eq!(err.field(), "chain.inertia_lower_bound");
    let err = SerialChain::new(links, [0.0, f64::INFINITY, 0.0], 0.1).unwrap_err();
    assert_eq!(err.field(), "chain.gravity");
}

/// Steps `controller` along a smooth 6-joint reference (`qd_i = 0.5
/// sin(0.5 t + i)`) with quasi-random tracking errors (up to 0.05 rad,
/// 0.5 rad/s) for 1 000 samples of 1 ms; every output must be a finite
/// torque without a fault flag.
fn steps_without_fault<C: Controller<f64, 6>>(name: &str, mut controller: C) {
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        let [e, de, _] = state::<6>(k);
        let phase = |i: usize| 0.5 * t + i as f64;
        let qd = SVector::<f64, 6>::from_fn(|i, _| 0.5 * phase(i).sin());
        let dqd = SVector::<f64, 6>::from_fn(|i, _| 0.25 * phase(i).cos());
        let input = StepInput {
            t,
            q: qd + e * (0.05 / std::f64::consts::PI),
            dq: dqd + de * (0.5 / 3.0),
            qd,
            dqd,
            ddqd: -qd * 0.25,
            tau_applied: None,
        };
        let out = controller.step(&input);
        assert!(
            !out.status.is_fault(),
            "{name}, sample {k}: {:?}",
            out.status
        );
        assert!(
            out.torque.iter().all(|x| x.is_finite()),
            "{name}, sample {k}"
        );
    }
}

#[test]
fn every_controller_builds_and_steps_with_the_puma560_as_its_model() {
    let arm = puma560::<f64>;
    let digital = OfastsmcParams {
        law: ControlLaw::Digital,
        observer: ObserverKind::Eso,
        ..Default::default()
    };
    let ofa = |p: OfastsmcParams<f64>| Ofastsmc::new(p, arm()).expect("valid");
    steps_without_fault("ofastsmc-digital", ofa(digital));
    steps_without_fault(
        "ofastsmc-corrected",
        ofa(OfastsmcParams {
            law: ControlLaw::Corrected,
            ..Default::default()
        }),
    );
    steps_without_fault(
        "agitsmc",
        Agitsmc::new(Default::default(), arm()).expect("valid"),
    );
    steps_without_fault("pid", Pid::new(Default::default(), arm()).expect("valid"));
    steps_without_fault(
        "ctc",
        ComputedTorque::new(Default::default(), arm()).expect("valid"),
    );
    steps_without_fault(
        "smc",
        BoundarySmc::new(Default::default(), arm()).expect("valid"),
    );
    steps_without_fault(
        "sta",
        SuperTwisting::new(Default::default(), arm()).expect("valid"),
    );
}

// Tolerance: 1e-12 relative (max norm) on q''. The override
// (`serial_chain/link_frames.rs`: link coordinates, constant body inertias)
// and the default (`terms` in world coordinates, then a Cholesky solve of
// `tau - C q' - G - Fv q'`) are independent evaluations of the same
// equations in f64, so they differ by the rounding of `H` and of the bias
// (a few ulp of |H| < 10 kg m^2, |bias| < 300 N m), amplified by
// `cond(H) <~ 100` in the solve: ~1e-14; 1e-12 leaves two decades. The
// worst found is printed.
#[test]
fn puma560_acceleration_equals_the_terms_solve_to_1e_12_relative_at_5000_states() {
    let arm = puma560::<f64>();
    let mut worst = 0.0_f64;
    for k in 0..5000 {
        let [q, dq, tau] = state::<6>(k);
        // Torques up to 100 N m, the size of the PUMA's gravity load.
        let tau = tau * 10.0;
        let t = arm.terms(&q, &dq);
        let expected =
            t.h.cholesky()
                .expect("H positive definite")
                .solve(&(tau - t.bias(&dq)));
        let got = arm.acceleration(&q, &dq, &tau).expect("solvable");
        let e = (got - expected).amax() / expected.amax();
        assert!(e <= 1e-12, "state {k}: relative error {e:e}");
        worst = worst.max(e);
    }
    println!("PUMA 560 acceleration vs terms + Cholesky, max relative error {worst:.1e}");
}

/// A 6-link chain with every parameter non-zero and generic (no right
/// angles, joint offsets, products of inertia, centres of mass off every
/// axis), so that no term of the link-coordinate transforms is multiplied
/// away by a zero of the PUMA 560's table.
fn general_chain() -> SerialChain<f64, 6> {
    let links = core::array::from_fn(|i| {
        let x = i as f64;
        controller_core::Link {
            d: 0.1 + 0.03 * x,
            a: 0.25 - 0.02 * x,
            alpha: 0.4 + 0.35 * x,
            offset: 0.2 - 0.15 * x,
            mass: 3.0 - 0.4 * x,
            com: [0.05 - 0.01 * x, -0.03 + 0.02 * x, 0.07],
            // Diagonally dominant: positive definite.
            inertia: [0.05, 0.04 + 0.001 * x, 0.03, 0.004, -0.003, 0.002],
            armature: 0.1 + 0.01 * x,
            viscous: 0.2,
        }
    });
    let bound = SerialChain::armature_bound(&links);
    SerialChain::new(links, [0.3, -0.5, -9.81], bound).expect("valid chain")
}

// Tolerance: as for the PUMA 560 above (two independent f64 evaluations,
// |H| < 5, |bias| < 200 N m here).
#[test]
fn general_chain_acceleration_equals_the_terms_solve_to_1e_12_relative_at_5000_states() {
    let arm = general_chain();
    let mut worst = 0.0_f64;
    for k in 0..5000 {
        let [q, dq, tau] = state::<6>(k);
        let tau = tau * 10.0;
        let t = arm.terms(&q, &dq);
        let expected =
            t.h.cholesky()
                .expect("H positive definite")
                .solve(&(tau - t.bias(&dq)));
        let got = arm.acceleration(&q, &dq, &tau).expect("solvable");
        let e = (got - expected).amax() / expected.amax();
        assert!(e <= 1e-12, "state {k}: relative error {e:e}");
        worst = worst.max(e);
        // And against the Newton-Euler inverse dynamics: tau back
        // (relative above 1 N m, absolute below: `tau` is 0 at state 0).
        let e_tau = mixed(&arm.inverse_dynamics(&q, &dq, &got), &tau);
        assert!(e_tau <= 1e-12, "state {k}: torque error {e_tau:e}");
    }
    println!("general chain acceleration vs terms + Cholesky, max relative error {worst:.1e}");
}
