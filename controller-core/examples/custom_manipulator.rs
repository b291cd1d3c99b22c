//! A manipulator of your own: a single-link pendulum (point mass `m` at
//! length `l`, viscous friction `fv`) implementing [`Manipulator`], driven
//! by the OFASTSMC controller (digital law with the extended state observer)
//! through a sine reference, simulated here with RK4 under zero-order-hold
//! torque at 1 kHz; prints the final tracking error.
//!
//! `cargo run --release -p controller-core --example custom_manipulator`

use controller_core::{
    ControlLaw, Controller, Dynamics, Manipulator, ObserverKind, Ofastsmc, OfastsmcParams,
    ParamError, StepInput,
};
use nalgebra::{SMatrix, SVector, Vector1};

/// A point mass `m` (kg) on a massless rod of length `l` (m), angle from the
/// downward vertical, viscous friction `fv` (N m s/rad).
#[derive(Debug, Clone, Copy)]
struct Pendulum {
    m: f64,
    l: f64,
    fv: f64,
}

const G: f64 = 9.81;

impl Manipulator<f64, 1> for Pendulum {
    /// `m l^2 q'' + fv q' + m g l sin q = tau`: `H = m l^2`, `C = 0`.
    fn dynamics(&self, q: &SVector<f64, 1>, _dq: &SVector<f64, 1>) -> Dynamics<f64, 1> {
        Dynamics {
            h: SMatrix::<f64, 1, 1>::new(self.m * self.l * self.l),
            c: SMatrix::<f64, 1, 1>::zeros(),
            g: Vector1::new(self.m * G * self.l * q.x.sin()),
            fv: Vector1::new(self.fv),
        }
    }
    fn potential_energy(&self, q: &SVector<f64, 1>) -> f64 {
        -self.m * G * self.l * q.x.cos()
    }
    fn validate(&self) -> Result<(), ParamError> {
        for (field, value) in [("pendulum.m", self.m), ("pendulum.l", self.l)] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(ParamError::NonPositive { field, value });
            }
        }
        Ok(())
    }
    fn inertia_lower_bound(&self) -> f64 {
        self.m * self.l * self.l
    }
}

fn main() -> Result<(), ParamError> {
    let arm = Pendulum {
        m: 0.5,
        l: 0.4,
        fv: 0.05,
    };
    let ts = 1e-3;
    let params = OfastsmcParams::<f64> {
        ts,
        law: ControlLaw::Digital,
        observer: ObserverKind::Eso,
        ..Default::default()
    };
    let mut ctrl = Ofastsmc::new(params, arm)?;
    // The plant is the same pendulum with a 20 % heavier mass.
    let plant = Pendulum { m: 0.6, ..arm };
    let (mut q, mut dq) = (Vector1::new(0.3), Vector1::zeros());
    let mut e_end = 0.0;
    for k in 0..=5000 {
        let t = k as f64 * ts;
        let (qd, dqd, ddqd) = (0.5 * t.sin(), 0.5 * t.cos(), -0.5 * t.sin());
        let out = ctrl.step(&StepInput {
            t,
            q,
            dq,
            qd: Vector1::new(qd),
            dqd: Vector1::new(dqd),
            ddqd: Vector1::new(ddqd),
            tau_applied: None,
        });
        e_end = q.x - qd;
        // RK4 over one sample, the torque held.
        let f = |q: &Vector1<f64>, dq: &Vector1<f64>| {
            plant.acceleration(q, dq, &out.torque).expect("m l^2 > 0")
        };
        let (k1q, k1v) = (dq, f(&q, &dq));
        let (k2q, k2v) = (
            dq + k1v * (ts / 2.0),
            f(&(q + k1q * (ts / 2.0)), &(dq + k1v * (ts / 2.0))),
        );
        let (k3q, k3v) = (
            dq + k2v * (ts / 2.0),
            f(&(q + k2q * (ts / 2.0)), &(dq + k2v * (ts / 2.0))),
        );
        let (k4q, k4v) = (dq + k3v * ts, f(&(q + k3q * ts), &(dq + k3v * ts)));
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (ts / 6.0);
        dq += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (ts / 6.0);
    }
    println!("pendulum, t = 5 s: e = {e_end:.3e} rad (started 0.3 rad off)");
    // A loop that does not track fails the run instead of printing a number.
    assert!(
        e_end.abs() < 1e-2,
        "the pendulum did not track the reference"
    );
    Ok(())
}
