//! The firmware on QEMU: the QEMU command line of an emulated board
//! ([`crate::board`]), the QEMU process, and
//! `cargo xtask qemu`, which boots the firmware with its UART on a local
//! TCP port for a host in any language.
//!
//! Timing mode: `-icount shift=ICOUNT_SHIFT,align=off,sleep=off`. Each
//! executed instruction advances virtual time by `2^ICOUNT_SHIFT` ns, so a
//! SysTick difference around a step is an exact instruction count (`pil`).
//! `sleep=on` would let QEMU's vCPU thread sleep while the firmware waits in
//! WFI (25 % less CPU per step, measured), but it adds the host's sleeping
//! time to virtual time at moments that do not always fall between two
//! steps: the counts of the same states repeated then differed by a few
//! instructions (docs/performance.md), so it is not used.
//!
//! QEMU runs pinned to one host CPU (`taskset`, when installed): the UART
//! models take one byte at a time, and every byte is a hand-off between
//! QEMU's main-loop thread (the socket) and its vCPU thread (the guest's
//! read of the data register); on one CPU a hand-off is a plain context
//! switch, across two it is a cross-CPU wake-up (measured in
//! docs/performance.md). Not for the semihosting link
//! ([`Serial::Semihosting`]), which hands nothing off per byte.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};

use plant_sim::RunId;

pub use crate::board::{firmware_dir, Board};

/// `-icount shift`: 256 ns of virtual time per instruction.
pub const ICOUNT_SHIFT: u32 = 8;

/// The firmware's watchdog argument for runs on QEMU: `u32::MAX` sample
/// periods, off in practice. Under `-icount ... sleep=off` the device's
/// clock runs at 256 ns per instruction and jumps to the next timer
/// deadline whenever the CPU sleeps, so its time between two samples is
/// not the host's; the watchdog's behaviour is tested in `hil-bridge`.
pub const WATCHDOG_OFF: &str = "watchdog=4294967295";

/// The message when QEMU is missing.
pub const QEMU_MISSING: &str =
    "qemu-system-arm not found (install: apt-get install -y qemu-system-arm)";

/// `true` when `qemu-system-arm` can be started.
pub fn qemu_available() -> bool {
    Command::new("qemu-system-arm")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Where the firmware's UART goes.
#[derive(Clone, Copy, Debug)]
pub enum Serial {
    /// QEMU connects to a host listening on `127.0.0.1:port` (PIL).
    Connect(u16),
    /// QEMU listens on `127.0.0.1:port` and waits for one host to connect
    /// before the firmware boots (`cargo xtask qemu`).
    Listen(u16),
    /// No UART: the firmware's frames go over semihosting to two named
    /// pipes in QEMU's working directory (`firmware/src/link.rs`; PIL
    /// only, `cargo xtask pil --link semihosting`).
    Semihosting,
}

/// One QEMU invocation.
#[derive(Clone, Debug)]
pub struct Launch {
    /// The emulated board.
    pub board: Board,
    /// The firmware ELF built for it.
    pub elf: PathBuf,
    /// The firmware's semihosting arguments after `firmware` (run id,
    /// `ts_us=N`, `watchdog=N`).
    pub args: Vec<String>,
    /// The UART's far end.
    pub serial: Serial,
}

/// The host CPU QEMU is pinned to: the last one this process may use
/// (`taskset` is part of util-linux; without it QEMU runs unpinned).
fn pin_cpu() -> Option<usize> {
    let ok = Command::new("taskset")
        .arg("-V")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    let n = std::thread::available_parallelism().ok()?.get();
    (ok && n > 1).then_some(n - 1)
}

impl Launch {
    /// The program and its arguments, exactly as started.
    pub fn argv(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        // Pinning pays off only for the UART's per-byte hand-offs; the
        // semihosting link has none, and a pinned QEMU cannot move off a
        // CPU that other jobs saturate.
        let pin = !matches!(self.serial, Serial::Semihosting);
        if let Some(cpu) = pin_cpu().filter(|_| pin) {
            v.extend(["taskset".into(), "-c".into(), cpu.to_string()]);
        }
        v.push("qemu-system-arm".into());
        v.extend(["-machine".into(), self.board.machine().into()]);
        if let Some(cpu) = self.board.cpu() {
            v.extend(["-cpu".into(), cpu.into()]);
        }
        v.extend(["-nographic".into(), "-monitor".into(), "none".into()]);
        let mut semi = String::from("enable=on,target=native,arg=firmware");
        for a in &self.args {
            semi.push_str(",arg=");
            semi.push_str(a);
        }
        if matches!(self.serial, Serial::Semihosting) {
            semi.push_str(",arg=link=semihosting");
        }
        v.extend(["-semihosting-config".into(), semi]);
        v.extend([
            "-icount".into(),
            format!("shift={ICOUNT_SHIFT},align=off,sleep=off"),
        ]);
        // The STM32F405's first serial port is USART1; the firmware's link is
        // USART2, the second.
        if self.board == Board::Netduinoplus2 {
            v.extend(["-serial".into(), "null".into()]);
        }
        match self.serial {
            Serial::Connect(port) => {
                v.extend(["-serial".into(), format!("tcp:127.0.0.1:{port},nodelay=on")]);
            }
            Serial::Listen(port) => {
                v.extend([
                    "-chardev".into(),
                    format!(
                        "socket,id=uart,host=127.0.0.1,port={port},server=on,wait=on,nodelay=on"
                    ),
                    "-serial".into(),
                    "chardev:uart".into(),
                ]);
            }
            Serial::Semihosting => v.extend(["-serial".into(), "null".into()]),
        }
        v.extend(["-kernel".into(), self.elf.display().to_string()]);
        v
    }

    /// [`Launch::argv`] as one shell line.
    pub fn command_line(&self) -> String {
        self.argv()
            .iter()
            .map(|a| {
                if a.contains([' ', '\'', '"']) {
                    format!("'{}'", a.replace('\'', r"'\''"))
                } else {
                    a.clone()
                }
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Starts QEMU in `dir`: its standard output (the semihosting console:
    /// the firmware's `defmt` frames) goes to `dir/defmt.bin`, its
    /// standard error to `dir/qemu-stderr.txt`, files the firmware writes
    /// land in `dir`.
    pub fn spawn(&self, dir: &Path) -> Result<Qemu, String> {
        let file = |name: &str| {
            fs::File::create(dir.join(name)).map_err(|e| format!("{}: {e}", dir.display()))
        };
        let argv = self.argv();
        let (program, args) = argv.split_first().ok_or("empty QEMU command line")?;
        let child = Command::new(program)
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(file("defmt.bin")?)
            .stderr(file("qemu-stderr.txt")?)
            .spawn()
            .map_err(|e| format!("{program}: {e}; {QEMU_MISSING}"))?;
        Ok(Qemu {
            child,
            stderr: dir.join("qemu-stderr.txt"),
        })
    }
}

/// A running QEMU, killed and reaped when dropped (also on error).
pub struct Qemu {
    child: Child,
    stderr: PathBuf,
}

impl Qemu {
    /// `Some(status)` when QEMU has exited.
    pub fn exited(&mut self) -> Option<ExitStatus> {
        self.child.try_wait().ok().flatten()
    }

    /// Waits for QEMU to exit.
    pub fn wait(&mut self) -> Result<ExitStatus, String> {
        self.child.wait().map_err(|e| format!("qemu: {e}"))
    }

    /// What QEMU wrote to its standard error.
    pub fn stderr(&self) -> String {
        fs::read_to_string(&self.stderr).unwrap_or_default()
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Options of `cargo xtask qemu`.
pub struct Options {
    /// The emulated board.
    pub board: Board,
    /// The run id the firmware boots with.
    pub controller: RunId,
    /// The TCP port QEMU listens on (127.0.0.1).
    pub port: u16,
    /// Where `defmt.bin` and the firmware's files go.
    pub out: PathBuf,
}

/// `cargo xtask qemu`: builds the firmware, prints the QEMU command line,
/// and runs QEMU in the foreground until it exits (Ctrl-C ends it).
pub fn main(opts: &Options) -> Result<(), String> {
    if !qemu_available() {
        return Err(QEMU_MISSING.into());
    }
    let elf = crate::firmware_build::build_firmware(opts.board, repro::Scalar::F32)?;
    fs::create_dir_all(&opts.out).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    let launch = Launch {
        board: opts.board,
        elf,
        args: vec![opts.controller.to_string(), WATCHDOG_OFF.into()],
        serial: Serial::Listen(opts.port),
    };
    println!("{}", launch.command_line());
    println!(
        "QEMU ({}) waits for one TCP client on 127.0.0.1:{}; the firmware boots when it connects \
         and speaks docs/protocol.md over it (controller {}, watchdog off). Its defmt log: {}; \
         Ctrl-C ends QEMU.",
        opts.board.machine(),
        opts.port,
        opts.controller,
        opts.out.join("defmt.bin").display()
    );
    let mut qemu = launch.spawn(&opts.out)?;
    let status = qemu.wait()?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("QEMU exited with {status}: {}", qemu.stderr()))
    }
}
