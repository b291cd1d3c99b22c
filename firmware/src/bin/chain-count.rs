//! The cost of one `ofastsmc-digital` step with the 6-joint PUMA 560 as its
//! nominal model (`SerialChain<f32, 6>`), counted on the target: QEMU's
//! `mps2-an386` (Cortex-M4F) under `-icount`, where a SysTick difference is
//! an exact instruction count (`xtask/src/pil.rs`). Run by `cargo xtask
//! pil-chain` (`xtask/src/chain_count.rs`), which converts the ticks and
//! writes the report.
//!
//! The controller is the registry's `ofastsmc-digital`
//! (`RunId::OFASTSMC_DIGITAL`: the digital law with the extended state
//! observer) with the default parameters at `Ts = 1 ms` on the ideal board,
//! in `f32`. It steps, from its initial state each time:
//!
//! - the **stress** states: [`STRESS_STATES`] seeded random inputs over the
//!   PIL's stress ranges (`|q| < 4 rad`, `|q'| < 16 rad/s`, `|q_d''| < 64
//!   rad/s^2`, `t` in `[0, 16) s`), twice, so that the counts can be
//!   checked to repeat;
//! - a short **trajectory**: [`TRAJECTORY_STEPS`] samples of 1 ms of the
//!   reference `q_d,i = 0.5 sin(t + i)` with seeded tracking errors (up to
//!   0.05 rad and 0.5 rad/s). Open loop: no plant runs on the target.
//!
//! Each step is timed with interrupts masked and clear of a SysTick wrap
//! ([`systick::clear_of_wrap`]); the model alone
//! (`Manipulator::terms`, what the step evaluates once) is timed on the same
//! inputs. For comparison in the same run, the stress pass is repeated with
//! [`FullCoriolis`]: the same chain whose `terms` are the default ones,
//! products with the full matrix `C` of `Manipulator::dynamics` (the step's
//! model before the recursive form). The firmware writes `chain-count.txt` (`key=value` lines, tick
//! lists comma-separated) to QEMU's working directory and exits with 0; 2
//! when a step faulted or the controller cannot be built, 3 without the
//! core peripherals, 4 when the report could not be written, 101 on a
//! panic, 102 on a HardFault.
//!
//! `cargo build --release --features chain-count --bin chain-count`.
#![no_std]
#![no_main]

#[path = "../semihost.rs"]
#[allow(dead_code)]
mod semihost;
#[path = "../board/systick.rs"]
mod systick;

use core::fmt::Write as _;
use core::hint::black_box;

use controller_core::{
    puma560, Controller, Dynamics, Kind, Manipulator, Ofastsmc, OfastsmcParams, ParamError, Real,
    RunId, SerialChain, StepInput,
};
use cortex_m::interrupt;
use cortex_m_rt::{entry, exception, ExceptionFrame};
use nalgebra::SVector;

/// Joints.
const N: usize = 6;
/// Random states of the stress pass (the PIL's count).
const STRESS_STATES: usize = 2000;
/// Seed of the stress states.
const STRESS_SEED: u64 = 0x0FA5_75AC_0006;
/// Samples of the trajectory (1 s at 1 ms).
const TRAJECTORY_STEPS: usize = 1000;
/// Seed of the trajectory's tracking errors.
const TRAJECTORY_SEED: u64 = 0x7EA7_0006;

/// The PUMA 560 without its recursive `terms`: `Manipulator::terms`'s
/// default, `C q'` and `C^T q'` as products with the full `C`.
#[derive(Clone, Copy)]
struct FullCoriolis(SerialChain<f32, N>);

impl Manipulator<f32, N> for FullCoriolis {
    fn dynamics(&self, q: &SVector<f32, N>, dq: &SVector<f32, N>) -> Dynamics<f32, N> {
        self.0.dynamics(q, dq)
    }
    fn potential_energy(&self, q: &SVector<f32, N>) -> f32 {
        self.0.potential_energy(q)
    }
    fn validate(&self) -> Result<(), ParamError> {
        self.0.validate()
    }
    fn inertia_lower_bound(&self) -> f32 {
        self.0.inertia_lower_bound()
    }
}

/// SplitMix64: small and seeded, for the inputs.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[-a, a]`, rounded to `f32`.
    fn sym(&mut self, a: f32) -> f32 {
        let u = (self.next() >> 40) as f32 / (1u32 << 24) as f32;
        (2.0 * u - 1.0) * a
    }

    fn vec(&mut self, a: f32) -> SVector<f32, N> {
        SVector::from_fn(|_, _| self.sym(a))
    }
}

/// The next stress state of the stream `g`.
fn stress_input(g: &mut SplitMix) -> StepInput<f32, N> {
    StepInput {
        t: 8.0 + g.sym(8.0),
        q: g.vec(4.0),
        dq: g.vec(16.0),
        qd: g.vec(4.0),
        dqd: g.vec(16.0),
        ddqd: g.vec(64.0),
        tau_applied: None,
    }
}

/// Trajectory sample `k` (at `t = k ms`) with the errors of `g`.
fn trajectory_input(k: usize, g: &mut SplitMix) -> StepInput<f32, N> {
    let t = k as f32 * 1e-3;
    let sc: [(f32, f32); N] = core::array::from_fn(|i| (t + i as f32).sin_cos_r());
    let qd = SVector::from_fn(|i, _| 0.5 * sc[i].0);
    let dqd = SVector::from_fn(|i, _| 0.5 * sc[i].1);
    StepInput {
        t,
        q: qd + g.vec(0.05),
        dq: dqd + g.vec(0.5),
        qd,
        dqd,
        ddqd: -qd,
        tau_applied: None,
    }
}

/// Ticks of `f`, run with interrupts masked once SysTick is clear of a wrap.
#[inline(always)]
fn ticks_of<R>(f: impl FnOnce() -> R) -> (R, u32) {
    systick::clear_of_wrap();
    interrupt::free(|_| {
        let t0 = systick::ticks();
        let r = f();
        let t1 = systick::ticks();
        (r, t1.wrapping_sub(t0) as u32)
    })
}

/// The step and model ticks of one pass over `inputs` from the initial
/// state, and how many steps reported a fault.
struct Pass<const M: usize> {
    step: [u32; M],
    model: [u32; M],
    faults: u32,
}

fn pass<const M: usize, A: Manipulator<f32, N>>(
    controller: &mut Ofastsmc<f32, A, N>,
    model: &A,
    input: impl Fn(usize, &mut SplitMix) -> StepInput<f32, N>,
    seed: u64,
) -> Pass<M> {
    controller.reset();
    let mut g = SplitMix(seed);
    let mut out = Pass {
        step: [0; M],
        model: [0; M],
        faults: 0,
    };
    for (k, (s, m)) in out.step.iter_mut().zip(out.model.iter_mut()).enumerate() {
        let x = input(k, &mut g);
        let (o, ticks) = ticks_of(|| controller.step(black_box(&x)));
        *s = ticks;
        if o.status.is_fault() {
            out.faults += 1;
        }
        black_box(o);
        let (t, ticks) = ticks_of(|| model.terms(black_box(&x.q), black_box(&x.dq)));
        black_box(t);
        *m = ticks;
    }
    out
}

/// A report file written through a fixed buffer, flushed when full.
struct Report {
    file: Option<semihost::File>,
    buf: heapless::String<512>,
    ok: bool,
}

impl Report {
    fn flush(&mut self) {
        if let Some(f) = self.file {
            self.ok &= f.write(self.buf.as_bytes());
        }
        self.buf.clear();
    }

    fn text(&mut self, s: &str) {
        if self.buf.push_str(s).is_err() {
            self.flush();
            // A piece longer than the buffer is not written here.
            self.ok &= self.buf.push_str(s).is_ok();
        }
    }

    fn value(&mut self, key: &str, v: impl core::fmt::Display) {
        let mut line: heapless::String<96> = heapless::String::new();
        self.ok &= writeln!(line, "{key}={v}").is_ok();
        self.text(&line);
    }

    fn list(&mut self, key: &str, values: &[u32]) {
        self.text(key);
        self.text("=");
        for (i, v) in values.iter().enumerate() {
            let mut n: heapless::String<12> = heapless::String::new();
            let sep = if i == 0 { "" } else { "," };
            self.ok &= write!(n, "{sep}{v}").is_ok();
            self.text(&n);
        }
        self.text("\n");
    }
}

#[entry]
fn main() -> ! {
    let Some(cp) = cortex_m::Peripherals::take() else {
        semihost::exit(3)
    };
    semihost::set_available(true);
    systick::start(cp.SYST);

    let id = RunId::OFASTSMC_DIGITAL;
    let Kind::Ofastsmc { law, observer } = id.kind() else {
        semihost::exit(2)
    };
    let params = OfastsmcParams::<f32> {
        ts: 1e-3,
        law,
        observer,
        ..Default::default()
    };
    let model = puma560::<f32>();
    let Ok(mut controller) = Ofastsmc::new(params, model) else {
        semihost::exit(2)
    };
    let full = FullCoriolis(model);
    let Ok(mut full_controller) = Ofastsmc::new(params, full) else {
        semihost::exit(2)
    };
    let (_, read_overhead) = ticks_of(|| ());

    let stress = |_: usize, g: &mut SplitMix| stress_input(g);
    let first: Pass<STRESS_STATES> = pass(&mut controller, &model, stress, STRESS_SEED);
    let second: Pass<STRESS_STATES> = pass(&mut controller, &model, stress, STRESS_SEED);
    let trajectory: Pass<TRAJECTORY_STEPS> =
        pass(&mut controller, &model, trajectory_input, TRAJECTORY_SEED);
    let before: Pass<STRESS_STATES> = pass(&mut full_controller, &full, stress, STRESS_SEED);

    let mut r = Report {
        file: semihost::File::create(c"chain-count.txt"),
        buf: heapless::String::new(),
        ok: true,
    };
    r.value("run_id", id.as_str());
    r.value("model", "puma560");
    r.value("scalar", "f32");
    r.value("joints", N);
    r.value("tick_read_overhead", read_overhead);
    r.value("stress_states", STRESS_STATES);
    r.value("stress_faults", first.faults);
    r.list("stress_step_ticks", &first.step);
    r.list("stress_step_ticks_again", &second.step);
    r.list("stress_model_ticks", &first.model);
    r.value("trajectory_steps", TRAJECTORY_STEPS);
    r.value("trajectory_faults", trajectory.faults);
    r.list("trajectory_step_ticks", &trajectory.step);
    r.list("trajectory_model_ticks", &trajectory.model);
    r.value("full_coriolis_stress_faults", before.faults);
    r.list("full_coriolis_stress_step_ticks", &before.step);
    r.list("full_coriolis_stress_model_ticks", &before.model);
    r.value("end", 1);
    r.flush();
    if let Some(f) = r.file {
        f.close();
    }
    let code = if !r.ok || r.file.is_none() {
        4
    } else if first.faults + trajectory.faults + before.faults > 0 {
        2
    } else {
        0
    };
    semihost::exit(code)
}

#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    semihost::exit(101)
}

#[exception]
unsafe fn HardFault(_frame: &ExceptionFrame) -> ! {
    semihost::exit(102)
}
