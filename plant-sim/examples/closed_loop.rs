//! A closed loop in a few lines: the paper's scenario (SPEC.md: the 2-DOF
//! arm, disturbance (38), fault (39), 10 s at 1 kHz with RK4) run with the
//! OFASTSMC controller (corrected law, the paper's observer), printing the
//! tracking error at the end and its peak after the first second.
//!
//! `cargo run --release -p plant-sim --example closed_loop`

use controller_core::{ControlLaw, ObserverKind, Ofastsmc};
use plant_sim::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sc = Scenario::default();
    let params = sc.ofastsmc_params(ControlLaw::Corrected, ObserverKind::Paper);
    let mut ctrl = Ofastsmc::new(params, sc.nominal_model())?;
    let log = plant_sim::run::<f64, _, _, 2>(&sc.plant_setup(), &mut ctrl, "ofastsmc")
        .map_err(|(_, e)| format!("the plant diverged: {e:?}"))?;
    let last = log.rows.last().ok_or("empty log")?;
    let peak = |j: usize| {
        let after_1s = log.rows.iter().filter(|r| r.t >= 1.0);
        after_1s.map(|r| r.e[j].abs()).fold(0.0, f64::max)
    };
    println!(
        "t = {} s: e = [{:.3e}, {:.3e}] rad",
        last.t, last.e[0], last.e[1]
    );
    println!("max |e| after 1 s: [{:.3e}, {:.3e}] rad", peak(0), peak(1));
    // A broken loop fails the run instead of printing a number.
    if !(peak(0) < 1e-2 && peak(1) < 1e-2) {
        return Err("the tracking error did not converge".into());
    }
    Ok(())
}
