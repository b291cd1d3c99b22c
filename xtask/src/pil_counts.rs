//! What a PIL run counts on the target: SysTick ticks converted to
//! instructions (exact under `-icount`), the seeded stress states, and the
//! firmware's `pil-target.txt`.

use std::fs;
use std::path::Path;

use controller_core::StepInput;
use nalgebra::SVector;
use repro::pil::TargetFacts;

use crate::qemu::ICOUNT_SHIFT;

/// Random states per controller in the stress pass.
pub const STRESS_STATES: usize = 2000;
/// Seed of the stress states.
const STRESS_SEED: u64 = 0x0FA5_75AC;
/// SysTick ticks at `hz` as instructions, rounded: at 256 ns per
/// instruction, 6.4 ticks per instruction at 25 MHz and 43.008 at
/// 168 MHz. A tick difference is exact to +-1 tick (each end is the floor
/// of virtual ns over the tick), at most 0.16 instruction, so rounding
/// gives the exact instruction count (with shift 6 at 25 MHz, 1.6 ticks
/// per instruction, it would not).
fn ticks_to_instructions(ticks: u32, hz: f64) -> i64 {
    (f64::from(ticks) * (1e9 / hz) / f64::from(1u32 << ICOUNT_SHIFT)).round() as i64
}

/// Instructions of a step from its `step_cycles` (SysTick ticks at `hz`),
/// less those of reading the counter (`overhead`, back-to-back reads, in
/// ticks).
pub fn instructions(ticks: u32, overhead: u32, hz: f64) -> i64 {
    ticks_to_instructions(ticks, hz) - ticks_to_instructions(overhead, hz)
}

/// A small seeded generator (SplitMix64) for the stress states.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-a, a].
    fn sym(&mut self, a: f64) -> f64 {
        let u = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
        (2.0 * u - 1.0) * a
    }
    /// `N` draws, joint 0 first.
    fn vec<const N: usize>(&mut self, a: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.sym(a))
    }
}

/// The stress states: uniform over the working ranges of the protocol's
/// table (|q| < 4 rad, |q'| < 16 rad/s, |q''_d| < 64 rad/s^2), time in
/// [0, 16) s, so errors and sliding variables span small to large values
/// and the gains reach their limits. For any joint count `N` the draws
/// are in the same order (per field, joint 0 first), so the 2-joint states
/// are those of the 2-joint runs before the arm became generic.
pub fn stress_states<const N: usize>(n: usize) -> Vec<StepInput<f64, N>> {
    let mut g = SplitMix(STRESS_SEED);
    (0..n)
        .map(|_| StepInput {
            t: 8.0 + g.sym(8.0),
            q: g.vec(4.0),
            dq: g.vec(16.0),
            qd: g.vec(4.0),
            dqd: g.vec(16.0),
            ddqd: g.vec(64.0),
            tau_applied: None,
        })
        .collect()
}

/// Reads the firmware's `pil-target.txt` ([`TargetFacts::parse`]).
pub fn read_facts(path: &Path) -> Result<TargetFacts, String> {
    let text = fs::read_to_string(path)
        .map_err(|e| format!("{}: {e} (the firmware writes it at Disarm)", path.display()))?;
    Ok(TargetFacts::parse(&text))
}
