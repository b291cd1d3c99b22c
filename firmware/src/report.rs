//! The firmware's facts for the host (`cargo xtask pil`), written as
//! `key=value` lines to the file `pil-target.txt` in QEMU's working
//! directory through semihosting: which controller runs, the stack
//! high-water marks and the cost of one tick read.
//!
//! Formatting is by hand (no `core::fmt`), so that this code adds no panic
//! path to the `no-panic-proof` build.

use crate::board::StepCounter;
use crate::semihost;

/// What the firmware reports.
pub struct TargetReport {
    /// The run id the firmware runs.
    pub run_id: &'static str,
    /// Ticks per second of the time base.
    pub ticks_per_second: u32,
    /// What `Command.step_cycles` counts.
    pub step_counter: StepCounter,
    /// Ticks between two back-to-back reads of the step counter (included
    /// in every `step_cycles`).
    pub cycles_read_overhead: u32,
    /// Stack bytes one controller step used below its caller (measured at
    /// boot on a painted stack, call included).
    pub step_stack_bytes: usize,
    /// Stack bytes in use at the deepest point since boot (main loop,
    /// device, controller, interrupts).
    pub stack_high_water_bytes: usize,
    /// Size of the stack region (RAM above `.bss`).
    pub stack_region_bytes: usize,
    /// Received bytes lost to a full receive buffer.
    pub rx_overruns: u32,
}

/// A fixed buffer that drops what does not fit.
struct Buf {
    bytes: [u8; 512],
    len: usize,
}

impl Buf {
    fn push(&mut self, s: &[u8]) {
        for &b in s {
            if let Some(slot) = self.bytes.get_mut(self.len) {
                *slot = b;
                self.len += 1;
            }
        }
    }

    fn number(&mut self, mut n: u64) {
        let mut digits = [0u8; 20];
        let mut i = digits.len();
        loop {
            i -= 1;
            if let Some(d) = digits.get_mut(i) {
                *d = b'0' + (n % 10) as u8;
            }
            n /= 10;
            if n == 0 || i == 0 {
                break;
            }
        }
        self.push(digits.get(i..).unwrap_or_default());
    }

    fn line(&mut self, key: &str, value: u64) {
        self.push(key.as_bytes());
        self.push(b"=");
        self.number(value);
        self.push(b"\n");
    }
}

impl TargetReport {
    /// Writes the report to `pil-target.txt`; `false` if the host refused
    /// the file.
    pub fn write(&self) -> bool {
        let mut b = Buf {
            bytes: [0; 512],
            len: 0,
        };
        b.push(b"run_id=");
        b.push(self.run_id.as_bytes());
        b.push(b"\n");
        b.line("ticks_per_second", u64::from(self.ticks_per_second));
        b.push(b"step_counter=");
        b.push(self.step_counter.as_str().as_bytes());
        b.push(b"\n");
        b.line("cycles_read_overhead", u64::from(self.cycles_read_overhead));
        b.line("step_stack_bytes", self.step_stack_bytes as u64);
        b.line("stack_high_water_bytes", self.stack_high_water_bytes as u64);
        b.line("stack_region_bytes", self.stack_region_bytes as u64);
        b.line("rx_overruns", u64::from(self.rx_overruns));
        let text = b.bytes.get(..b.len).unwrap_or_default();
        let Some(file) = semihost::File::create(c"pil-target.txt") else {
            return false;
        };
        let ok = file.write(text);
        file.close();
        ok
    }
}
