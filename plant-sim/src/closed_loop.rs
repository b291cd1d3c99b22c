//! The sampled closed loop of SPEC section 3, for an arm of any joint
//! count `N` (the plant's model `M: Manipulator<f64, N>`).
//!
//! At each sample `t_k = k Ts` (a product, never accumulated): read the exact
//! state, evaluate the reference, step the controller, log the sample, then
//! hold `u_k + tau_f,k` and integrate the plant to `t_{k+1}` with RK4. The
//! controller also runs at `t = T`; that command is logged but not applied.
//!
//! The plant-only effects of [`crate::effects`] enter here: the payload
//! swaps the plant's model from the first sample after its onset, the
//! actuator saturates `u_k + tau_f,k`, and the sensor chain (after the
//! measurement noise) quantises and delays what the controller sees (and,
//! with current sensing, the torque delivered). The log
//! keeps the true state, the command `u_k` and the fault torque `tau_f,k`.
//!
//! The controller may run in `f32` or `f64` (`T`): the plant always runs in
//! `f64`, and the measurements are rounded to `T` as a target's ADC/encoder
//! pipeline would deliver them.

use controller_core::{Controller, Manipulator, Real, StepInput};
use nalgebra::SVector;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::effects::{ActuatorSaturation, CoulombFriction, SensorChain, SensorModel};
use crate::fault::{ActuatorFault, FaultSet};
use crate::log::{Log, Sample};
use crate::plant::{JointState, Plant, SingularInertia};
use crate::trajectory::Trajectory;
use crate::Disturbance;

/// Timing of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Controller sample time `Ts` (s).
    pub ts: f64,
    /// Duration `T` (s); the run has `round(T / Ts)` intervals.
    pub duration: f64,
    /// RK4 sub-steps per sample.
    pub substeps: u32,
}

impl Timing {
    /// The paper's timing: 1 kHz for 10 s, 10 RK4 sub-steps per sample.
    pub fn paper() -> Self {
        Self {
            ts: 1e-3,
            duration: 10.0,
            substeps: 10,
        }
    }

    /// The number of sample intervals, `round(T / Ts)`.
    pub fn intervals(&self) -> u64 {
        (self.duration / self.ts).round() as u64
    }
}

/// Seeded Gaussian white noise on the measurements the controller sees (the
/// log keeps the true state).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementNoise<const N: usize = 2> {
    /// Standard deviation of the position noise per joint (rad), >= 0.
    #[serde(deserialize_with = "crate::per_joint::array")]
    pub q_std: [f64; N],
    /// Standard deviation of the velocity noise per joint (rad/s), >= 0.
    #[serde(deserialize_with = "crate::per_joint::array")]
    pub dq_std: [f64; N],
    /// Seed of the generator (ChaCha8): the same seed gives the same run.
    pub seed: u64,
}

impl<const N: usize> MeasurementNoise<N> {
    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        for (key, v) in [("q_std", self.q_std), ("dq_std", self.dq_std)] {
            if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                return Err((key, format!("= {x} is not allowed: must be in [0, inf)")));
            }
        }
        Ok(())
    }
}

/// The noise generator of a run.
struct NoiseSource<const N: usize> {
    rng: ChaCha8Rng,
    q: [Normal<f64>; N],
    dq: [Normal<f64>; N],
}

impl<const N: usize> NoiseSource<N> {
    fn new(n: &MeasurementNoise<N>) -> Self {
        // A scenario's noise is validated on load (finite, >= 0), for which
        // `Normal::new` cannot fail; a hand-built invalid one is a caller bug.
        let normal = |std: f64| {
            Normal::new(0.0, std).expect("MeasurementNoise::validate: deviations finite and >= 0")
        };
        Self {
            rng: ChaCha8Rng::seed_from_u64(n.seed),
            q: n.q_std.map(normal),
            dq: n.dq_std.map(normal),
        }
    }

    fn corrupt(&mut self, x: &JointState<N>) -> JointState<N> {
        let mut m = *x;
        for (v, d) in m.q.iter_mut().zip(&self.q) {
            *v += d.sample(&mut self.rng);
        }
        for (v, d) in m.dq.iter_mut().zip(&self.dq) {
            *v += d.sample(&mut self.rng);
        }
        m
    }
}

/// Everything the plant side of a run on an arm of `N` joints needs.
#[derive(Debug, Clone)]
pub struct PlantSetup<M, const N: usize = 2> {
    /// The plant's model (its "true" parameters).
    pub model: M,
    /// External disturbance.
    pub disturbance: Disturbance,
    /// Actuator faults.
    pub faults: Vec<ActuatorFault<N>>,
    /// Reference trajectory.
    pub trajectory: Trajectory<N>,
    /// Initial state.
    pub initial: JointState<N>,
    /// Timing.
    pub timing: Timing,
    /// Measurement noise, if any.
    pub noise: Option<MeasurementNoise<N>>,
    /// The controllers' nominal model, for the logged total uncertainty
    /// `tau_total`; the plant's own model when `None`.
    pub nominal: Option<M>,
    /// Coulomb friction in the plant, if any.
    pub friction: Option<CoulombFriction<N>>,
    /// A payload step: from the first sample with `t_k > onset` (the first
    /// field) the plant's model is the second field.
    pub payload: Option<(f64, M)>,
    /// Actuator saturation, if any.
    pub actuator: Option<ActuatorSaturation<N>>,
    /// Encoder quantisation and measurement delay, if any.
    pub sensor: Option<SensorModel<N>>,
}

/// Runs `controller` against the plant and returns the log of every sample.
///
/// The run ends early, with the log so far and the error, if the plant state
/// diverges (non-finite inertia matrix).
pub fn run<T, C, M, const N: usize>(
    setup: &PlantSetup<M, N>,
    controller: &mut C,
    name: &str,
) -> Result<Log<N>, (Log<N>, SingularInertia)>
where
    T: Real,
    C: Controller<T, N>,
    M: Manipulator<f64, N> + Clone,
{
    let timing = setup.timing;
    let n = timing.intervals();
    let h = timing.ts / f64::from(timing.substeps);
    let mut plant = Plant::new(
        setup.model.clone(),
        setup.disturbance.clone(),
        setup.initial,
    )
    .with_friction(setup.friction);
    let mut loaded = false;
    let mut sensor = setup.sensor.map(|m| SensorChain::new(m, timing.ts));
    let mut faults = FaultSet::new(setup.faults.clone());
    let mut noise = setup.noise.as_ref().map(NoiseSource::new);
    let mut log = Log {
        controller: name.to_string(),
        rows: Vec::with_capacity(n as usize + 1),
    };
    let to_t = |v: &SVector<f64, N>| v.map(T::c);
    let to_f64 = |v: &SVector<T, N>| v.map(|x| x.to_f64());
    for k in 0..=n {
        let t = k as f64 * timing.ts;
        if let Some((onset, model)) = &setup.payload {
            if !loaded && t > *onset {
                plant.set_model(model.clone());
                loaded = true;
            }
        }
        let x = plant.state();
        let measured = noise.as_mut().map_or(x, |n| n.corrupt(&x));
        let measured = sensor.as_mut().map_or(measured, |s| s.measure(&measured));
        let r = setup.trajectory.at(t);
        let out = controller.step(&StepInput {
            t: T::c(t),
            q: to_t(&measured.q),
            dq: to_t(&measured.dq),
            qd: to_t(&r.q),
            dqd: to_t(&r.dq),
            ddqd: to_t(&r.ddq),
            tau_applied: sensor
                .as_ref()
                .and_then(SensorChain::applied_torque)
                .map(|u| to_t(&u)),
        });
        let u = to_f64(&out.torque);
        let tau_f = faults.torque(t, &u);
        let tau_d = plant.disturbance(t);
        let delivered = setup.actuator.map_or(u + tau_f, |a| a.apply(&(u + tau_f)));
        if let Some(s) = sensor.as_mut() {
            s.record_delivered(&delivered);
        }
        let true_model = if loaded {
            setup.payload.as_ref().map_or(&setup.model, |(_, m)| m)
        } else {
            &setup.model
        };
        let tau_total = total_uncertainty(setup, true_model, &x, &u, &(delivered + tau_d));
        log.rows.push(Sample {
            t,
            q: x.q.into(),
            dq: x.dq.into(),
            qd: r.q.into(),
            dqd: r.dq.into(),
            e: (x.q - r.q).into(),
            s: to_f64(&out.s).into(),
            u: u.into(),
            tau_d: tau_d.into(),
            tau_f: tau_f.into(),
            tau_hat: to_f64(&out.tau_hat).into(),
            k1: to_f64(&out.gain1).into(),
            k2: to_f64(&out.gain2).into(),
            status: out.status.bits(),
            tau_total: tau_total.into(),
        });
        if k < n {
            if let Err(e) = plant.advance(t, h, timing.substeps, &delivered) {
                return Err((log, e));
            }
        }
    }
    Ok(log)
}

/// `H_nom q'' + C_nom q' + G_nom + Fv_nom q' - u` at the state `x`, with the
/// plant's true acceleration (model `plant`, with its Coulomb friction) under
/// the applied torque `applied`: everything the nominal model does not
/// explain (NaN if the plant's `H` is singular).
fn total_uncertainty<M: Manipulator<f64, N>, const N: usize>(
    setup: &PlantSetup<M, N>,
    plant: &M,
    x: &JointState<N>,
    u: &SVector<f64, N>,
    applied: &SVector<f64, N>,
) -> SVector<f64, N> {
    let friction = setup.friction.map(|f| f.torque(&x.dq));
    let applied = friction.map_or(*applied, |f| applied + f);
    let Some(ddq) = plant.acceleration(&x.q, &x.dq, &applied) else {
        return SVector::repeat(f64::NAN);
    };
    let nominal = setup.nominal.as_ref().unwrap_or(&setup.model);
    nominal.inverse_dynamics(&x.q, &x.dq, &ddq) - u
}
