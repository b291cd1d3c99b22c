//! The finite-time ESO converges on the plant: to a known constant and a known
//! sinusoidal disturbance, and after the fault step at t = 3 s; under sensor
//! noise its estimate stays finite and bounded. The observer runs inside
//! `ofastsmc-digital` (it needs a stabilising loop around the plant).

use e2e_tests::{run_f64, scenario};
use plant_sim::{DisturbanceTerm, Log, RunId, Scenario};

/// Largest |tau_hat - (tau_d + tau_f)| over the samples with t in [from, to].
fn max_error(log: &Log, from: f64, to: f64) -> [f64; 2] {
    let mut worst = [0.0_f64; 2];
    for r in log.rows.iter().filter(|r| r.t >= from && r.t <= to) {
        for (j, w) in worst.iter_mut().enumerate() {
            let err = (r.tau_hat[j] - (r.tau_d[j] + r.tau_f[j])).abs();
            assert!(err.is_finite(), "non-finite estimate at t = {}", r.t);
            *w = w.max(err);
        }
    }
    worst
}

fn constant_disturbance() -> Scenario {
    let mut sc = scenario("paper");
    sc.fault.clear();
    sc.disturbance = vec![
        DisturbanceTerm::Constant {
            joint: 1,
            value: 2.0,
        },
        DisturbanceTerm::Constant {
            joint: 2,
            value: -1.0,
        },
    ];
    sc
}

// Error budget of the estimate (docs/math.md, ESO): the observer estimates
// the mean of d over the last sample interval, from the momentum balance
// integrated with the trapezoidal rule for beta. So after convergence
// |error| <= (Ts / 2) max|d'| (half a sample of lag)
//          + (Ts^2 / 12) max|beta''| (trapezoid; ~1e-7 beta'', beta'' of order
//            10^2-10^3 N m/s^2 in the transient, so below 1e-4 N m),
// and with the loss of effectiveness, tau_f,k = -0.4 u_k is unknown until
// the next sample: + 0.4 |u_k - u_{k-1}|.
const TRAPEZOID: f64 = 1e-4;

#[test]
fn converges_to_a_constant_disturbance() {
    // d' = 0: only the trapezoid term remains.
    let log = run_f64(&constant_disturbance(), RunId::OFASTSMC_DIGITAL);
    let e = max_error(&log, 0.1, 10.0);
    println!("constant: max error after 0.1 s = {e:?}");
    assert!(e.iter().all(|&x| x <= TRAPEZOID), "{e:?}");
}

#[test]
fn tracks_a_sinusoidal_disturbance() {
    let mut sc = scenario("paper");
    sc.fault.clear();
    let log = run_f64(&sc, RunId::OFASTSMC_DIGITAL);
    let e = max_error(&log, 0.1, 10.0);
    println!("sinusoidal: max error after 0.1 s = {e:?}");
    // tau_d = [sin t, 0.5 cos 2t]: max|d'| = 1 N m/s on both joints.
    let bound = sc.timing.ts / 2.0 * 1.0 + TRAPEZOID;
    assert!(e.iter().all(|&x| x <= bound), "{e:?} vs {bound}");
}

#[test]
fn recovers_from_the_fault_step() {
    let sc = scenario("paper");
    let log = run_f64(&sc, RunId::OFASTSMC_DIGITAL);
    // Convergence time: the linear part's double discrete eigenvalue is
    // 1 / (1 + omega Ts) = 1/1.5 per sample (omega = 500 rad/s, Ts = 1 ms);
    // from the ~16 N m step to 1e-2 N m takes ln(1600) / ln(1.5) = 18
    // samples, ~2x that for the double pole: 40 ms, well inside 50 ms.
    let settle = log
        .rows
        .iter()
        .filter(|r| r.t > 3.0)
        .rev()
        .take_while(|r| (0..2).all(|j| (r.tau_hat[j] - r.tau_d[j] - r.tau_f[j]).abs() <= 1e-2))
        .last()
        .map(|r| r.t)
        .expect("the estimate must converge after the fault");
    println!("fault: |error| <= 1e-2 N m from t = {settle} s on");
    assert!(settle - 3.0 <= 0.05, "converged only at t = {settle} s");
    // After convergence, sample by sample, the error budget above.
    for w in log.rows.windows(2).filter(|w| w[1].t >= 3.1) {
        let (prev, r) = (&w[0], &w[1]);
        for j in 0..2 {
            let err = (r.tau_hat[j] - r.tau_d[j] - r.tau_f[j]).abs();
            let bound = 0.4 * (r.u[j] - prev.u[j]).abs() + sc.timing.ts / 2.0 + TRAPEZOID;
            assert!(
                err <= bound,
                "t = {}, joint {}: {err} > {bound}",
                r.t,
                j + 1
            );
        }
    }
}

/// RMS of the estimation error over the samples with t in [from, to].
fn rms_error(log: &Log, from: f64, to: f64) -> [f64; 2] {
    let rows: Vec<_> = log
        .rows
        .iter()
        .filter(|r| r.t >= from && r.t <= to)
        .collect();
    [0, 1].map(|j| {
        let sum: f64 = rows
            .iter()
            .map(|r| (r.tau_hat[j] - r.tau_d[j] - r.tau_f[j]).powi(2))
            .sum();
        (sum / rows.len() as f64).sqrt()
    })
}

fn noisy_run(q_std: f64, dq_std: f64) -> Log {
    let mut sc = scenario("paper");
    sc.noise = Some(plant_sim::MeasurementNoise {
        q_std: [q_std; 2],
        dq_std: [dq_std; 2],
        seed: 7,
    });
    run_f64(&sc, RunId::OFASTSMC_DIGITAL)
}

#[test]
fn estimate_stays_finite_and_bounded_under_sensor_noise() {
    // Encoder-class noise (seeded Gaussian): 1e-5 rad on q, 1e-3 rad/s on q'.
    // The observer differentiates the momentum H q', so its error is
    // dominated by the velocity noise, amplified by up to omega^2 Ts /
    // (1 + omega Ts)^2 per sample; and the fault torque -0.4 u it must
    // estimate becomes noisy itself, since u reacts to the noise. What must
    // hold is boundedness, checked as two properties that an unstable or
    // drifting estimate would break:
    let log = noisy_run(1e-5, 1e-3);
    assert!(log
        .rows
        .iter()
        .all(|r| r.tau_hat.iter().chain(&r.u).all(|x| x.is_finite())));
    // 1. stationary: the error does not grow over the run (the second half's
    //    RMS is no more than 1.5x the first's, after the fault at 3 s);
    let early = rms_error(&log, 3.1, 6.5);
    let late = rms_error(&log, 6.5, 10.0);
    println!("noise: RMS error [3.1, 6.5] s {early:?}, [6.5, 10] s {late:?}");
    assert!(
        (0..2).all(|j| late[j] <= 1.5 * early[j]),
        "{early:?} -> {late:?}"
    );
    // 2. proportional to the noise: 10x less noise gives at least 5x less
    //    error (the response to noise is linear near the trajectory; the
    //    noise-free residual, ~1e-3 N m after the fault's first 0.1 s, is far
    //    below both levels; the window starts there, since the fault step
    //    itself leaves 0.26 N m RMS over [0.5, 10] s even without noise).
    let quiet = rms_error(&noisy_run(1e-6, 1e-4), 3.1, 10.0);
    let loud = rms_error(&log, 3.1, 10.0);
    println!("noise: RMS error over [3.1, 10] s: {loud:?} (x10 noise) vs {quiet:?}");
    assert!(
        (0..2).all(|j| quiet[j] * 5.0 <= loud[j]),
        "{quiet:?} vs {loud:?}"
    );
}
