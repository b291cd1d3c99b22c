//! Physics tests of the plant: the 2-DOF planar arm model (SPEC section 1,
//! `controller_core::Planar2Dof`) and the RK4 integrator of
//! [`plant_sim::Plant`].
//!
//! What is checked, and against which tolerance (every tolerance is derived
//! next to the test that uses it):
//!
//! 1. Without friction, input or disturbance, the energy `E = K + P` is
//!    conserved by the dynamics, so `|E(t) - E(0)|` measures the integrator's
//!    error. It must stay below an a-priori RK4 bound at the simulator's step
//!    `h = Ts / 10 = 1e-4 s`, and halving `h` must shrink it by about
//!    `2^4 = 16` (fourth order).
//! 2. With viscous friction, `dE/dt = -q'^T Fv q' <= 0`: `E` is non-increasing
//!    sample to sample, and `E(0) - E(T)` equals the integrated dissipation
//!    (trapezoid on the 1 ms samples, `O(Ts^2)`, and Simpson, `O(Ts^4)`).
//! 3. `H(q)` is exactly symmetric and positive definite for random `q` and
//!    random valid arms; its smallest eigenvalue is smallest at `q2 = 0`,
//!    where it is about 0.082 kg m^2 for the paper's arm (SPEC section 4).
//! 4. `H' - 2C` is skew-symmetric (property P2), with `H'` from central
//!    differences along `q'`.
//! 5. `G(q)` is the gradient of `potential_energy(q)` (central differences).
//! 6. `acceleration(q, q', tau)` solves `H q'' + C q' + G + Fv q' = tau` to
//!    rounding.
//!
//! Run with `cargo test -p plant-sim --release --test physics -- --nocapture`
//! to see the measured numbers.

use controller_core::{Manipulator, Planar2Dof};
use nalgebra::{Matrix2, Vector2};
use plant_sim::{Disturbance, JointState, Plant};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Controller sample time (SPEC section 3).
const TS: f64 = 1e-3;
/// RK4 sub-steps per sample in the simulator (SPEC section 3): `h = 1e-4 s`.
const SUBSTEPS: u32 = 10;
/// Duration of the energy runs (s), the paper scenario's `T`.
const T_END: f64 = 10.0;
/// Unit round-off of `f64` is `EPS / 2`; bounds below use `EPS` for simplicity.
const EPS: f64 = f64::EPSILON;

/// The arm with every parameter given.
fn arm(m1: f64, m2: f64, l1: f64, l2: f64, g: f64, fv: [f64; 2]) -> Planar2Dof<f64> {
    Planar2Dof {
        m1,
        m2,
        l1,
        l2,
        g,
        fv,
    }
}

/// The paper's arm with the friction replaced.
fn paper_arm_with_friction(fv: [f64; 2]) -> Planar2Dof<f64> {
    Planar2Dof {
        fv,
        ..Planar2Dof::default()
    }
}

/// Total mechanical energy `K + P`.
fn energy(m: &Planar2Dof<f64>, s: &JointState) -> f64 {
    m.kinetic_energy(&s.q, &s.dq) + m.potential_energy(&s.q)
}

/// Amplitude of the potential: `P` ranges over `[-p_max, p_max]`.
fn p_max(m: &Planar2Dof<f64>) -> f64 {
    m.g * ((m.m1 + m.m2) * m.l1 + m.m2 * m.l2)
}

/// Energy scale of a run: its energy above the hanging equilibrium,
/// `E(0) - P_min` (> 0 whenever the arm moves). Relative errors are relative
/// to this, since `P` is referenced at the pivot and `E(0)` itself can be near
/// zero.
fn energy_scale(m: &Planar2Dof<f64>, e0: f64) -> f64 {
    e0 + p_max(m)
}

/// The largest linearised natural frequency (rad/s) about the hanging
/// equilibrium: `sqrt` of the largest root of `det(K - w^2 H(0)) = 0`, with
/// `K` the Hessian of `P` at `q = 0`.
fn linear_frequency(m: &Planar2Dof<f64>) -> f64 {
    let h = m.dynamics(&Vector2::zeros(), &Vector2::zeros()).h;
    let k22 = m.m2 * m.g * m.l2;
    let k = Matrix2::new((m.m1 + m.m2) * m.g * m.l1 + k22, k22, k22, k22);
    // det(K - x H) = a x^2 + b x + c.
    let a = h.determinant();
    let b = -(k[(0, 0)] * h[(1, 1)] + k[(1, 1)] * h[(0, 0)] - 2.0 * k[(0, 1)] * h[(0, 1)]);
    let c = k.determinant();
    ((-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)).sqrt()
}

/// A simulated free motion (no input, no disturbance), sampled every `TS`.
struct Run {
    model: Planar2Dof<f64>,
    /// Sub-steps per sample.
    substeps: u32,
    /// States at `t_k = k TS`, `k = 0..=n`.
    states: Vec<JointState>,
    /// Energies at the same times.
    energy: Vec<f64>,
}

impl Run {
    /// Integrates from `(q, dq)` over `T_END` with `substeps` RK4 steps per
    /// sample, exactly as the closed loop does (`advance` once per sample).
    fn new(model: Planar2Dof<f64>, q: [f64; 2], dq: [f64; 2], substeps: u32) -> Self {
        let state = JointState {
            q: Vector2::from(q),
            dq: Vector2::from(dq),
        };
        let mut plant = Plant::new(model, Disturbance::default(), state);
        let n = (T_END / TS).round() as usize;
        let h = TS / f64::from(substeps);
        let mut states = Vec::with_capacity(n + 1);
        states.push(plant.state());
        for k in 0..n {
            plant
                .advance(k as f64 * TS, h, substeps, &Vector2::zeros())
                .expect("a validated arm's inertia stays positive definite");
            states.push(plant.state());
        }
        let energy = states.iter().map(|s| energy(&model, s)).collect();
        Self {
            model,
            substeps,
            states,
            energy,
        }
    }

    /// The RK4 step (s).
    fn h(&self) -> f64 {
        TS / f64::from(self.substeps)
    }

    /// Number of RK4 steps.
    fn steps(&self) -> f64 {
        (self.states.len() - 1) as f64 * f64::from(self.substeps)
    }

    /// `max_k |E(t_k) - E(0)|`.
    fn drift(&self) -> f64 {
        let e0 = self.energy[0];
        self.energy
            .iter()
            .map(|e| (e - e0).abs())
            .fold(0.0, f64::max)
    }

    /// See [`energy_scale`].
    fn energy_scale(&self) -> f64 {
        energy_scale(&self.model, self.energy[0])
    }

    /// Characteristic angular rate of the motion (rad/s): the larger of the
    /// fastest joint speed seen and the fastest linear natural frequency. The
    /// solution's `n`-th time derivatives scale like `omega^n` (the nonlinear
    /// terms are functions of `q` that change at the rate `|q'|`, the linear
    /// part oscillates at up to `linear_frequency`).
    fn omega(&self) -> f64 {
        let speed = self.states.iter().map(|s| s.dq.amax()).fold(0.0, f64::max);
        speed.max(linear_frequency(&self.model))
    }

    /// A-priori bound on the RK4 truncation part of `|E(t) - E(0)|`.
    ///
    /// Classic RK4's local error on `y' = lambda y` is `(h lambda)^5 / 120`
    /// relative; with `omega` as the rate, the local relative error in the
    /// state is about `(omega h)^5 / 120`, and in the energy, which is
    /// quadratic in the velocities, twice that. Summed without any
    /// cancellation over `T / h` steps (a non-symplectic method's energy error
    /// is secular, it does not average out) this gives
    /// `|dE| <= T omega^5 h^4 / 60 * E_scale`: `O(h^4)`, with the constant
    /// from the system's own time scale, not from a measurement. It is an
    /// estimate, not a theorem (RK4's error constant for a nonlinear system is
    /// a sum of elementary differentials); the tests confirm both its order
    /// (the h / h/2 ratio) and that it is not optimistic.
    fn truncation_bound(&self) -> f64 {
        T_END * self.omega().powi(5) * self.h().powi(4) / 60.0 * self.energy_scale()
    }

    /// Bound on the round-off part of `|E(t) - E(0)|`: each step rounds the
    /// state at relative `EPS`, perturbing `E` by a few `EPS E_scale`;
    /// independent roundings add like a random walk, `sqrt(N)`. The factor 8
    /// covers the several roundings per step (the floor observed when
    /// refining the moderate case to `h = 2.5e-5`, 4e5 steps, where
    /// truncation is negligible, is 1.0e-12 J = 0.47 `sqrt(N) EPS E_scale`).
    /// Plus the evaluation of `E` itself, `8 EPS E_scale`. (The worst case,
    /// `N EPS E_scale` = 3e-10 J at 1e5 steps, is not approached: roundings
    /// of both signs do cancel.)
    fn rounding_bound(&self) -> f64 {
        (8.0 * self.steps().sqrt() + 8.0) * EPS * self.energy_scale()
    }

    /// The realistic round-off floor (random walk with unit constant), used
    /// only to check that a drift is dominated by truncation.
    fn rounding_floor(&self) -> f64 {
        self.steps().sqrt() * EPS * self.energy_scale()
    }
}

/// The conservative test cases: a moderate swing, and a motion energetic
/// enough to go over the top (`E(0) > P_max`), with joint speeds up to
/// 36 rad/s.
const MODERATE: ([f64; 2], [f64; 2]) = ([1.0, -0.5], [0.5, 2.0]);
const ENERGETIC: ([f64; 2], [f64; 2]) = ([2.5, 1.0], [3.0, -4.0]);

// ---------------------------------------------------------------------------
// 1. Energy conservation without friction
// ---------------------------------------------------------------------------

/// `|E(t) - E(0)| <= truncation_bound + rounding_bound` at the simulator's
/// step `h = 1e-4 s`, over 10 s, for both cases.
///
/// Measured (x86-64): moderate case 1.92e-12 J (1.2e-13 of E_scale =
/// 15.6 J; truncation there is already at the round-off floor, see the
/// order test), against a bound of 5.8e-11 J; energetic case 1.39e-9 J
/// (2.1e-11 of E_scale = 67.0 J, omega = 36.0 rad/s) against 6.7e-8 J.
#[test]
fn energy_conserved_without_friction() {
    let model = paper_arm_with_friction([0.0, 0.0]);
    for (q, dq) in [MODERATE, ENERGETIC] {
        let run = Run::new(model, q, dq, SUBSTEPS);
        let drift = run.drift();
        let bound = run.truncation_bound() + run.rounding_bound();
        println!(
            "energy conservation q0={q:?} dq0={dq:?}: h = {:e} s, E(0) = {:.6} J, \
             E_scale = {:.3} J, omega = {:.2} rad/s, max|E-E0| = {drift:.3e} J \
             ({:.2e} relative), bound = {bound:.3e} J (truncation {:.3e}, rounding {:.3e})",
            run.h(),
            run.energy[0],
            run.energy_scale(),
            run.omega(),
            drift / run.energy_scale(),
            run.truncation_bound(),
            run.rounding_bound(),
        );
        assert!(
            drift <= bound,
            "energy drift {drift:e} J exceeds the RK4 bound {bound:e} J from q0={q:?} dq0={dq:?}"
        );
    }
}

/// Halving the step divides the energy drift by about 16: RK4 is fourth
/// order. Accepting `[8, 32]` allows for the drift being a maximum over time
/// of an error that depends on the trajectory (which itself changes with `h`
/// in this chaotic system), while a clean third- or fifth-order method
/// would sit at the band's edges (8 or 32) and second or sixth order far
/// outside.
///
/// The ratio only means something while truncation dominates round-off, so
/// each pair is first checked to lie at least 10x above the round-off floor.
/// At `h = 1e-4` the energetic case does (measured: 1.392e-9 J vs
/// 8.965e-11 J, ratio 15.52, observed order 3.96); the moderate case's drift
/// at `h = 1e-4` (1.9e-12 J) is at the round-off floor, so its order is
/// measured at `h = 5e-4` vs `2.5e-4` (1.140e-9 J vs 7.195e-11 J, ratio
/// 15.85, order 3.99).
///
/// The same runs estimate the RK4 energy-error constant
/// `C = drift / (T h^4 E_scale)`: 2.1e4 s^-5 (energetic) and 1.2e2 s^-5
/// (moderate), which must not exceed the a-priori `omega^5 / 60` used by
/// `Run::truncation_bound` (1.0e6 and 3.2e3 s^-5 with omega = 36.0 and
/// 11.4 rad/s): the bound of the conservation test is 48x and 27x above
/// the measured truncation error, a margin that comes from the estimate of
/// the time scale, not from inflating a measurement.
#[test]
fn rk4_energy_error_is_fourth_order() {
    let model = paper_arm_with_friction([0.0, 0.0]);
    for ((q, dq), substeps) in [(ENERGETIC, SUBSTEPS), (MODERATE, 2)] {
        let coarse = Run::new(model, q, dq, substeps);
        let fine = Run::new(model, q, dq, 2 * substeps);
        let (d1, d2) = (coarse.drift(), fine.drift());
        let ratio = d1 / d2;
        let c_measured = d1 / (T_END * coarse.h().powi(4) * coarse.energy_scale());
        let c_apriori = coarse.omega().powi(5) / 60.0;
        println!(
            "RK4 order q0={q:?} dq0={dq:?}: drift(h = {:e}) = {d1:.3e} J, drift(h/2) = {d2:.3e} J, \
             ratio = {ratio:.2} (order {:.2}), round-off floor at h/2 = {:.2e} J, \
             C = drift/(T h^4 E_scale) = {c_measured:.3e} s^-5, a-priori omega^5/60 = {c_apriori:.3e} s^-5",
            coarse.h(),
            ratio.log2(),
            fine.rounding_floor(),
        );
        assert!(
            d2 >= 10.0 * fine.rounding_floor(),
            "drift at h/2 ({d2:e} J) is too close to round-off ({:e} J) to measure the order",
            fine.rounding_floor()
        );
        assert!(
            (8.0..=32.0).contains(&ratio),
            "drift ratio h/(h/2) = {ratio} is not that of a fourth-order method"
        );
        assert!(
            c_measured <= c_apriori,
            "measured RK4 energy constant {c_measured:e} exceeds the a-priori {c_apriori:e}"
        );
    }
}

// ---------------------------------------------------------------------------
// 2. Energy balance with friction
// ---------------------------------------------------------------------------

/// With `Fv = diag(0.5, 0.5)` and no input, `dE/dt = -q'^T Fv q'` (the `C`
/// term drops out by P2). Checks, on the 1 ms samples of 10 s runs:
///
/// * monotonicity: `E(t_{k+1}) <= E(t_k) + slack`, the slack being the
///   round-off of evaluating `E` twice, `8 EPS E_scale`, plus one sample's
///   share of test 1's RK4 bound (at most 6.7e-12 J, energetic case). The
///   physical decrease per sample is far larger: at least 6.4e-10 J
///   measured (the first sample from rest), 4.5e-7 J and 3.7e-5 J for the
///   two moving starts;
/// * the balance `E(0) - E(T) = int_0^T q'^T Fv q' dt`:
///   - trapezoid rule on the samples: error `(Ts^2 / 12) int f'' dt` +
///     `O(Ts^4)` (`f = q'^T Fv q'`), bounded by `(Ts^2 / 12) sum_k Ts |f''(t_k)|`, with `f''`
///     from second differences (`|Delta^2 f_k| / Ts^2`), times 2 for the
///     maximum of `|f''|` within an interval versus its sampled value;
///   - the trapezoid error is `O(Ts^2)`: the rule on every other sample
///     (`2 Ts`) must be off by a factor in `[3, 5]` (about 4);
///   - Simpson's rule (error `(Ts^4 / 180) int |f''''|`, bounded the same
///     way with fourth differences) must match much more tightly; the
///     remaining terms are the RK4 energy error (test 1's bound) and the
///     round-off of the sums (`n EPS sum|terms|`) and of `E` (`8 EPS E_scale`).
///
/// Measured: trapezoid residuals -3.3e-6 J, 5.6e-6 J, 4.0e-7 J (drops of
/// 9.2 J, 51.8 J, 49.2 J), ratio 4.00; Simpson residuals 3.8e-11 J,
/// 4.4e-12 J, 9.9e-12 J.
#[test]
fn friction_dissipates_energy() {
    let fv = [0.5, 0.5];
    let model = paper_arm_with_friction(fv);
    let from_rest_near_top = ([3.0, 0.0], [0.0, 0.0]);
    for (q, dq) in [MODERATE, ENERGETIC, from_rest_near_top] {
        let run = Run::new(model, q, dq, SUBSTEPS);
        let e = &run.energy;
        let e_scale = run.energy_scale();

        // Monotone decrease.
        let samples = (e.len() - 1) as f64;
        let slack = 8.0 * EPS * e_scale + run.truncation_bound() / samples;
        let (k_max, max_increase) = e.windows(2).map(|w| w[1] - w[0]).enumerate().fold(
            (0, f64::NEG_INFINITY),
            |a, (k, d)| if d > a.1 { (k, d) } else { a },
        );
        assert!(
            max_increase <= slack,
            "E increased by {max_increase:e} J over sample {k_max} from q0={q:?} dq0={dq:?}"
        );

        // Dissipated power at the samples.
        let f: Vec<f64> = run
            .states
            .iter()
            .map(|s| s.dq.component_mul(&Vector2::from(fv)).dot(&s.dq))
            .collect();
        let drop = e[0] - e[e.len() - 1];
        let n = f.len() - 1;
        assert_eq!(
            n % 4,
            0,
            "the 2 Ts trapezoid and Simpson need n divisible by 4"
        );

        let trapezoid = |stride: usize| -> f64 {
            let dt = TS * stride as f64;
            f.windows(stride + 1)
                .step_by(stride)
                .map(|w| 0.5 * dt * (w[0] + w[stride]))
                .sum()
        };
        let trap = trapezoid(1);
        let trap2 = trapezoid(2);
        let simpson: f64 = f
            .windows(3)
            .step_by(2)
            .map(|w| TS / 3.0 * (w[0] + 4.0 * w[1] + w[2]))
            .sum();

        let second: f64 = f.windows(3).map(|w| (w[0] - 2.0 * w[1] + w[2]).abs()).sum();
        let fourth: f64 = f
            .windows(5)
            .map(|w| (w[0] - 4.0 * w[1] + 6.0 * w[2] - 4.0 * w[3] + w[4]).abs())
            .sum();
        let sum_rounding = n as f64 * EPS * f.iter().map(|x| x.abs() * TS).sum::<f64>();
        let e_rounding = 8.0 * EPS * e_scale;
        let other = run.truncation_bound() + run.rounding_bound() + sum_rounding + e_rounding;
        // (Ts^2/12) sum Ts |Delta^2 f / Ts^2|, times 2.
        let trap_bound = 2.0 * TS / 12.0 * second + other;
        // (Ts^4/180) sum Ts |Delta^4 f / Ts^4|, times 2.
        let simpson_bound = 2.0 * TS / 180.0 * fourth + other;

        let (r_trap, r_trap2, r_simp) = (trap - drop, trap2 - drop, simpson - drop);
        println!(
            "friction q0={q:?} dq0={dq:?}: E(0) = {:.6} J, E(T) = {:.6} J, drop = {drop:.6} J, \
             largest sample-to-sample change = {max_increase:.3e} J; trapezoid residual = {r_trap:.3e} J \
             (bound {trap_bound:.3e}), 2 Ts trapezoid residual = {r_trap2:.3e} J (ratio {:.3}), \
             Simpson residual = {r_simp:.3e} J (bound {simpson_bound:.3e})",
            e[0],
            e[n],
            r_trap2 / r_trap,
        );
        assert!(
            r_trap.abs() <= trap_bound,
            "trapezoid balance off by {r_trap:e} J > {trap_bound:e} J"
        );
        assert!(
            r_simp.abs() <= simpson_bound,
            "Simpson balance off by {r_simp:e} J > {simpson_bound:e} J"
        );
        // The order check needs the trapezoid error to dominate everything
        // else, which the Simpson residual measures.
        assert!(r_trap.abs() >= 100.0 * r_simp.abs());
        let ratio = r_trap2 / r_trap;
        assert!(
            (3.0..=5.0).contains(&ratio),
            "trapezoid error ratio 2Ts/Ts = {ratio}, expected about 4 (second order)"
        );
    }
}

// ---------------------------------------------------------------------------
// Strategies for the property tests
// ---------------------------------------------------------------------------

/// Valid arms: the paper's, and random ones with masses in [0.05, 10] kg,
/// lengths in [0.05, 2] m, gravity in [0, 20] m/s^2 and friction in
/// [0, 2] N m s/rad (mass and length ratios up to 200 and 40, so `H` can be
/// badly conditioned).
fn any_arm() -> impl Strategy<Value = Planar2Dof<f64>> {
    prop_oneof![
        1 => Just(Planar2Dof::default()),
        4 => (
            0.05..10.0f64,
            0.05..10.0f64,
            0.05..2.0f64,
            0.05..2.0f64,
            0.0..20.0f64,
            0.0..2.0f64,
            0.0..2.0f64,
        )
            .prop_map(|(m1, m2, l1, l2, g, f1, f2)| arm(m1, m2, l1, l2, g, [f1, f2])),
    ]
}

fn any_q() -> impl Strategy<Value = Vector2<f64>> {
    (-2.0 * PI..2.0 * PI, -2.0 * PI..2.0 * PI).prop_map(|(a, b)| Vector2::new(a, b))
}

fn any_dq() -> impl Strategy<Value = Vector2<f64>> {
    (-10.0..10.0f64, -10.0..10.0f64).prop_map(|(a, b)| Vector2::new(a, b))
}

fn any_tau() -> impl Strategy<Value = Vector2<f64>> {
    (-100.0..100.0f64, -100.0..100.0f64).prop_map(|(a, b)| Vector2::new(a, b))
}

/// The infinity norm (largest absolute row sum).
fn norm_inf(a: &Matrix2<f64>) -> f64 {
    (a[(0, 0)].abs() + a[(0, 1)].abs()).max(a[(1, 0)].abs() + a[(1, 1)].abs())
}

/// Proptest settings: the default 256 cases, without failure persistence
/// (an integration test has no `lib.rs` for proptest to find, and a failure
/// is reported with its minimal input anyway).
fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// `max_ij |A_ij|`.
fn max_abs(a: &Matrix2<f64>) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The smallest eigenvalue of a symmetric 2x2 matrix (nalgebra's symmetric
/// eigensolver).
fn min_eigenvalue(h: &Matrix2<f64>) -> f64 {
    h.symmetric_eigen().eigenvalues.min()
}

// ---------------------------------------------------------------------------
// 3. H symmetric positive definite
// ---------------------------------------------------------------------------

/// `S = m1 l1^2 + m2 (l1 + l2)^2`, the largest possible `H11`: the scale of
/// `H`'s entries and of their round-off.
fn inertia_scale(m: &Planar2Dof<f64>) -> f64 {
    m.m1 * m.l1 * m.l1 + m.m2 * (m.l1 + m.l2) * (m.l1 + m.l2)
}

proptest! {
    #![proptest_config(config())]

    /// `H(q) = H(q)^T` exactly (both off-diagonal entries are the same
    /// computed value), `H11 > 0`, `det H > 0` and the smallest eigenvalue is
    /// positive (and Cholesky succeeds).
    ///
    /// Also: `det H` equals the closed form
    /// `m1 m2 l1^2 l2^2 + (m2 l1 l2 sin q2)^2 > 0` to round-off. The entries
    /// carry absolute errors of a few `EPS` times their largest partial sums
    /// (`S` for `H11`, where `l1^2 + l2^2 + 2 l1 l2 cos q2` can cancel;
    /// `m2 (l2^2 + l1 l2)` for `H12`), so `H11 H22 - H12^2` is off by up to a
    /// few `EPS (S H22 + H11 H22 + 2 |H12| m2 (l2^2 + l1 l2))`; 16x that is
    /// allowed (the worst seen in 1e5 random cases is 1.3x).
    ///
    /// And the smallest eigenvalue is never below its value at `q2 = 0` (the
    /// trace is largest and the determinant smallest there, and
    /// `lambda_min = (tr - sqrt(tr^2 - 4 det)) / 2` falls with the trace and
    /// rises with the determinant), up to the eigensolver's backward error, a
    /// few `EPS max|H|`.
    #[test]
    fn inertia_is_symmetric_positive_definite(m in any_arm(), q in any_q(), dq in any_dq()) {
        prop_assert!(m.validate().is_ok());
        let h = m.dynamics(&q, &dq).h;
        prop_assert_eq!(h[(0, 1)].to_bits(), h[(1, 0)].to_bits());
        prop_assert!(h[(0, 0)] > 0.0);
        let det = h[(0, 0)] * h[(1, 1)] - h[(0, 1)] * h[(1, 0)];
        prop_assert!(det > 0.0, "det H = {det}");
        let hs = m.m2 * m.l1 * m.l2 * q.y.sin();
        let det_exact = m.m1 * m.m2 * (m.l1 * m.l2).powi(2) + hs * hs;
        let det_tol = 16.0 * EPS * (inertia_scale(&m) * h[(1, 1)] + h[(0, 0)] * h[(1, 1)]
            + 2.0 * h[(0, 1)].abs() * m.m2 * (m.l2 * m.l2 + m.l1 * m.l2));
        prop_assert!((det - det_exact).abs() <= det_tol,
            "det H = {det}, closed form {det_exact}, tolerance {det_tol}");
        let lambda = min_eigenvalue(&h);
        prop_assert!(lambda > 0.0, "smallest eigenvalue {lambda}");
        prop_assert!(h.cholesky().is_some());
        let h0 = m.dynamics(&Vector2::new(q.x, 0.0), &dq).h;
        let lambda0 = min_eigenvalue(&h0);
        prop_assert!(lambda >= lambda0 - 8.0 * EPS * max_abs(&h0),
            "lambda_min(q) = {lambda} < lambda_min(q2 = 0) = {lambda0}");
    }
}

/// The paper arm's smallest inertia eigenvalue at `q2 = 0` (any `q1`; `H`
/// does not depend on `q1`): closed form `(tr - sqrt(tr^2 - 4 det)) / 2` with
/// `H = [[5.63375, 2.35875], [2.35875, 1.08375]]`, `det = m1 m2 l1^2 l2^2 =
/// 0.541875`, giving 0.0816588260 kg m^2, i.e. "about 0.082" as SPEC section 4
/// says. It is the global minimum over `q` (property test above), so the
/// observer's `lambda0 = 0.05` is below the smallest eigenvalue everywhere.
#[test]
fn paper_arm_smallest_inertia_eigenvalue() {
    let m = Planar2Dof::<f64>::default();
    let expected = {
        let (h11, h12, h22): (f64, f64, f64) = (5.63375, 2.35875, 1.08375);
        let (tr, det) = (h11 + h22, h11 * h22 - h12 * h12);
        (tr - (tr * tr - 4.0 * det).sqrt()) / 2.0
    };
    for q1 in [0.0, 1.3, -2.0] {
        let h = m.dynamics(&Vector2::new(q1, 0.0), &Vector2::zeros()).h;
        let lambda = min_eigenvalue(&h);
        println!("paper arm: smallest eigenvalue of H at q = [{q1}, 0]: {lambda:.10} kg m^2");
        assert!((lambda - expected).abs() <= 1e-12, "{lambda} vs {expected}");
        assert_eq!((lambda * 1000.0).round(), 82.0, "SPEC: about 0.082 kg m^2");
        assert!(0.05 < lambda);
    }
    assert!((expected - 0.081_658_826).abs() < 1e-9);
}

// ---------------------------------------------------------------------------
// 4. H' - 2C skew-symmetric
// ---------------------------------------------------------------------------

/// Step of the central differences along `q'` (in seconds: `H` is evaluated
/// at `q +- D_SKEW q'`).
///
/// Error of `H'` per entry: truncation `(d^2 / 6) |d^3 H / ds^3|` with
/// `|d^3 H11 / ds^3| <= 2 m2 l1 l2 |q2'|^3`, plus round-off `delta / d` with
/// `delta` the absolute error of an evaluated entry of `H`, `8 EPS S` for the
/// arithmetic and `libm`, plus `4 EPS m2 l1 l2 (|q2| + d |q2'|)` for the
/// rounding of the argument `q2 +- d q2'`. For the paper arm at
/// `|q2'| ~ 3 rad/s` the optimum `d = (3 delta / (2 m2 l1 l2 |q2'|^3))^(1/3)`
/// is about 1e-5 s, the step used; the resulting tolerance is about 1e-9 of
/// the entries of `H'` (the worst error seen in 1e5 random cases is 0.49 of
/// it).
const D_SKEW: f64 = 1e-5;

/// The bound on the error of each entry of the central-difference `H'`.
fn h_dot_tolerance(m: &Planar2Dof<f64>, q: &Vector2<f64>, dq: &Vector2<f64>) -> f64 {
    let d = D_SKEW;
    let a = m.m2 * m.l1 * m.l2;
    let truncation = d * d / 6.0 * 2.0 * a * dq.y.abs().powi(3);
    let delta = 8.0 * EPS * inertia_scale(m) + 4.0 * EPS * a * (q.y.abs() + d * dq.y.abs());
    truncation + delta / d
}

/// `H'(q, q') = sum_i dH/dq_i q_i'`, by central differences along `q'`.
fn h_dot(m: &Planar2Dof<f64>, q: &Vector2<f64>, dq: &Vector2<f64>) -> Matrix2<f64> {
    let hp = m.dynamics(&(q + dq * D_SKEW), dq).h;
    let hm = m.dynamics(&(q - dq * D_SKEW), dq).h;
    (hp - hm) / (2.0 * D_SKEW)
}

/// `max |(N + N^T)_ij|` with `N = H' - 2C`, and its tolerance:
/// `2 x h_dot_tolerance` (two `H'` entries per sum) plus the round-off of
/// `2 (C_ij + C_ji)`, `16 EPS m2 l1 l2 (|q1'| + |q2'|)`, all times 2 for the
/// rounding of the sums and products themselves.
fn skew_defect(
    m: &Planar2Dof<f64>,
    q: &Vector2<f64>,
    dq: &Vector2<f64>,
    c: &Matrix2<f64>,
) -> (f64, f64) {
    let n = h_dot(m, q, dq) - c * 2.0;
    let defect = max_abs(&(n + n.transpose()));
    let a = m.m2 * m.l1 * m.l2;
    let tol = 2.0 * (2.0 * h_dot_tolerance(m, q, dq) + 16.0 * EPS * a * dq.abs().sum());
    (defect, tol)
}

proptest! {
    #![proptest_config(config())]

    /// P2: `H' - 2C` is skew-symmetric; also the finite-difference `H'`
    /// matches the closed form `[[-2 hs q2', -hs q2'], [-hs q2', 0]]`,
    /// `hs = m2 l1 l2 sin q2`, within the same per-entry error bound.
    #[test]
    fn h_dot_minus_2c_is_skew_symmetric(m in any_arm(), q in any_q(), dq in any_dq()) {
        let c = m.dynamics(&q, &dq).c;
        let (defect, tol) = skew_defect(&m, &q, &dq, &c);
        prop_assert!(defect <= tol, "|N + N^T| = {defect:e} > {tol:e}");
        let hs = m.m2 * m.l1 * m.l2 * q.y.sin();
        let exact = Matrix2::new(-2.0 * hs * dq.y, -hs * dq.y, -hs * dq.y, 0.0);
        let err = max_abs(&(h_dot(&m, &q, &dq) - exact));
        let tol_entry = 2.0 * h_dot_tolerance(&m, &q, &dq);
        prop_assert!(err <= tol_entry, "H' off by {err:e} > {tol_entry:e}");
    }
}

/// The skew check is sharp enough to reject a wrong factorisation:
/// `C_alt = [[-2 hs q2', -hs q2'], [hs q1', 0]]` gives the same `C q'` as the
/// standard `C` (so the equations of motion cannot tell them apart) but
/// `(H' - 2 C_alt)_11 = 2 hs q2' != 0`.
#[test]
fn skew_check_rejects_a_non_skew_factorisation() {
    let m = Planar2Dof::<f64>::default();
    let (q, dq) = (Vector2::new(0.3, 1.1), Vector2::new(-1.5, 2.5));
    let c = m.dynamics(&q, &dq).c;
    let hs = m.m2 * m.l1 * m.l2 * q.y.sin();
    let c_alt = Matrix2::new(-2.0 * hs * dq.y, -hs * dq.y, hs * dq.x, 0.0);
    assert!(((c_alt - c) * dq).amax() <= 1e-12);
    let (good, tol) = skew_defect(&m, &q, &dq, &c);
    let (bad, _) = skew_defect(&m, &q, &dq, &c_alt);
    println!("skew defect: standard C {good:.2e}, C_alt {bad:.2e}, tolerance {tol:.2e}");
    assert!(good <= tol);
    assert!(bad > 1e6 * tol);
}

// ---------------------------------------------------------------------------
// 5. G is the gradient of P
// ---------------------------------------------------------------------------

/// Step of the central differences of `P`.
///
/// Per component: truncation `(d^2 / 6) |d^3 P / dq_i^3| <= (d^2 / 6) P_max`
/// (each cosine term's derivatives are bounded by its amplitude), round-off
/// `delta / d` with `delta = EPS P_max (8 + 2 (|q1| + |q2| + d))` (arithmetic
/// and `libm`, plus the rounding of the arguments `q_i +- d` and
/// `q1 + q2`, up to 4 pi each here). Minimising `d^2 / 6 + delta' / d` gives
/// `d = (3 delta')^(1/3)`, about 3e-5 for `|q| <= 2 pi`; the tolerance is then
/// about 4e-10 `P_max` (the worst error seen in 1e5 random cases is 0.65 of
/// the tolerance: it is sharp, round-off dominated).
const D_GRAD: f64 = 3e-5;

proptest! {
    #![proptest_config(config())]

    /// `G = grad P` by central differences; tolerance: the bound above plus
    /// the round-off of `G` itself, `8 EPS P_max`.
    #[test]
    fn gravity_is_gradient_of_potential(m in any_arm(), q in any_q()) {
        let g = m.dynamics(&q, &Vector2::zeros()).g;
        let pm = p_max(&m);
        let d = D_GRAD;
        let delta = EPS * pm * (8.0 + 2.0 * (q.x.abs() + q.y.abs() + d));
        let tol = d * d / 6.0 * pm + delta / d + 8.0 * EPS * pm;
        for i in 0..2 {
            let mut e = Vector2::zeros();
            e[i] = d;
            let fd = (m.potential_energy(&(q + e)) - m.potential_energy(&(q - e))) / (2.0 * d);
            prop_assert!((fd - g[i]).abs() <= tol,
                "dP/dq{} = {fd}, G = {}, tolerance {tol:e}", i + 1, g[i]);
        }
    }
}

// ---------------------------------------------------------------------------
// 6. Forward dynamics
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    /// `qdd = acceleration(q, dq, tau)` satisfies the equation of motion:
    /// `r = H qdd + C dq + G + Fv dq - tau` is at round-off level.
    ///
    /// Tolerance, infinity norms: Cholesky is backward stable, the computed
    /// solution solves `(H + dH) qdd = b` with `|dH| <= gamma_{3n+1} |R^T| |R|`
    /// (Higham, Accuracy and Stability, Thm 10.4) and
    /// `|| |R^T| |R| || <= n || H ||_2`, so with `n = 2` and the 2-to-inf norm
    /// factor 2, `||dH|| <= 28 EPS ||H||`; forming `b = tau - (C dq + G + Fv dq)`
    /// and the residual rounds at a few `EPS` of each term. Hence
    /// `||r|| <= 64 EPS (||H|| ||qdd|| + ||C|| ||dq|| + ||G|| + ||Fv dq|| + ||tau||)`,
    /// independent of the condition number of `H` (about 36 `EPS` derived,
    /// 64 allowed; the worst seen in 1e5 random cases is 1.3 `EPS` times the
    /// scale, as expected of a backward-stable 2x2 solve).
    #[test]
    fn acceleration_solves_equation_of_motion(
        m in any_arm(), q in any_q(), dq in any_dq(), tau in any_tau()
    ) {
        let d = m.dynamics(&q, &dq);
        let qdd = m.acceleration(&q, &dq, &tau);
        prop_assert!(qdd.is_some(), "a valid arm's H is positive definite");
        let qdd = qdd.unwrap_or_else(Vector2::zeros);
        let fv_dq = d.fv.component_mul(&dq);
        let r = d.h * qdd + d.c * dq + d.g + fv_dq - tau;
        let scale = norm_inf(&d.h) * qdd.amax()
            + norm_inf(&d.c) * dq.amax()
            + d.g.amax()
            + fv_dq.amax()
            + tau.amax();
        let tol = 64.0 * EPS * scale;
        prop_assert!(r.amax() <= tol, "residual {:e} > {tol:e} (qdd = {qdd:?})", r.amax());
    }
}
