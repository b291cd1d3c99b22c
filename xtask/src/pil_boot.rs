//! A PIL run's session with the firmware on QEMU: the firmware's
//! parameter set and boot arguments for a scenario, QEMU started and the
//! link to it opened (the UART over TCP, or semihosting's named pipes),
//! and the firmware's `defmt` log decoded afterwards.

use std::fs;
use std::io::Read as _;
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use controller_core::{AgitsmcParams, OfastsmcParams};
use hil_bridge::host::{FifoTransport, TcpTransport, Transport};
use hil_bridge::ControllerId;
use nalgebra::SVector;
use plant_sim::{ArmModel, RunId, Scenario};

use crate::board::Board;
use crate::qemu::{Launch, Qemu, Serial, WATCHDOG_OFF};

/// Longest wait for QEMU to connect to the host's socket (or open its
/// named pipes): 60 s, because a QEMU pinned to a CPU that other jobs
/// saturated was seen not to get there within 20 s (load average 15).
const CONNECT_TIMEOUT: Duration = Duration::from_secs(60);
/// The firmware's link to the host in a PIL run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Link {
    /// The board's UART: its interrupt-driven driver, as on a board; QEMU
    /// hands each byte from one thread to the other.
    Uart,
    /// Whole frames through two named pipes over semihosting
    /// (`firmware/src/link.rs`): the same device and step code, not the UART
    /// driver; QEMU stands still while the firmware waits.
    Semihosting,
}

/// The firmware's parameter set for sample time `ts` (s): 0 for the
/// paper's 1 ms, else the sample time in microseconds (the firmware's
/// registry, `firmware/README.md`).
pub fn param_set(ts: f64) -> Result<(u32, u16), String> {
    let us = (ts * 1e6).round();
    if !(1.0..=65535.0).contains(&us) || (us * 1e-6 - ts).abs() > 1e-12 {
        return Err(format!(
            "Ts = {ts} s is not a whole number of microseconds up to 65535: the firmware has no parameter set for it"
        ));
    }
    let us = us as u32;
    Ok((us, if us == 1000 { 0 } else { us as u16 }))
}

/// Checks that the scenario's controller parameters and nominal model are
/// the firmware's (the `Default`s of `controller-core`; the arm's default
/// model, `Planar2Dof::default()` or the PUMA 560's table).
pub fn check_firmware_params<const N: usize, A: ArmModel<N>>(
    sc: &Scenario<N, A>,
    id: RunId,
) -> Result<(), String> {
    if sc.nominal_model() != A::default_model() {
        return Err(format!(
            "{id}: the scenario's nominal model is not the default {} arm, which is all the firmware carries",
            A::KIND.name()
        ));
    }
    let same = match id.ofastsmc_variant() {
        Some((law, observer)) => {
            sc.ofastsmc_params(law, observer)
                == OfastsmcParams {
                    ts: sc.timing.ts,
                    law,
                    observer,
                    ..OfastsmcParams::default()
                }
        }
        None => {
            sc.agitsmc_params()
                == AgitsmcParams {
                    ts: sc.timing.ts,
                    ..AgitsmcParams::default()
                }
        }
    };
    if same {
        Ok(())
    } else {
        Err(format!("{id}: the scenario's controller parameters differ from the paper's, which are all the firmware carries (parameter set 0)"))
    }
}

/// The boot arguments that tell the firmware's controller the scenario's
/// `[board]` (`firmware/src/boot_args.rs`, `board_arg`): the `f32` values
/// the host's `sil --scalar f32` controller gets, as their bits; none for
/// the ideal board.
pub fn board_args<const N: usize>(b: &controller_core::Board<f32, N>) -> Vec<String> {
    let bits = |v: &SVector<f32, N>| {
        let words: Vec<String> = v.iter().map(|x| format!("{:08x}", x.to_bits())).collect();
        words.join(":")
    };
    let mut args = Vec::new();
    if let Some(l) = &b.torque_limit {
        args.push(format!("torque_limit={}", bits(l)));
    }
    if b.q_resolution != SVector::<f32, N>::zeros() {
        args.push(format!("q_resolution={}", bits(&b.q_resolution)));
    }
    if b.delay > 0 {
        args.push(format!("delay={}", b.delay));
    }
    if b.velocity == controller_core::VelocitySource::Differenced {
        args.push("velocity=differenced".into());
    }
    if b.dq_noise != SVector::<f32, N>::zeros() {
        args.push(format!("dq_noise={}", bits(&b.dq_noise)));
    }
    args
}

/// The protocol id of a run id the firmware carries (docs/protocol.md
/// section 7.3).
pub fn controller_id(id: RunId) -> Result<ControllerId, String> {
    crate::firmware::controller_id(id.as_str())
        .ok_or_else(|| format!("{id}: the firmware does not carry this controller"))
}

/// Starts QEMU for `board` in `dir` with the firmware `elf` for run `id`
/// at `ts_us`, told the board by `board_args` ([`board_args`]), and opens
/// `link` to it.
pub fn boot(
    board: Board,
    link: Link,
    elf: &Path,
    dir: &Path,
    id: RunId,
    ts_us: u32,
    board_args: &[String],
) -> Result<(Qemu, Box<dyn Transport>), String> {
    let launch = |serial| Launch {
        board,
        elf: elf.to_path_buf(),
        args: [
            id.as_str().into(),
            format!("ts_us={ts_us}"),
            WATCHDOG_OFF.into(),
            // The law's own first torque, as the SIL run it is compared
            // with (the firmware's default is the bumpless start).
            "start=law".into(),
        ]
        .into_iter()
        .chain(board_args.iter().cloned())
        .collect(),
        serial,
    };
    match link {
        Link::Uart => {
            let listener =
                TcpListener::bind("127.0.0.1:0").map_err(|e| format!("bind 127.0.0.1:0: {e}"))?;
            let port = listener
                .local_addr()
                .map_err(|e| format!("socket: {e}"))?
                .port();
            let mut qemu = launch(Serial::Connect(port)).spawn(dir)?;
            let stream = accept(&listener, &mut qemu)?;
            let transport = TcpTransport::new(stream).map_err(|e| format!("socket: {e}"))?;
            Ok((qemu, Box::new(transport)))
        }
        Link::Semihosting => {
            let to = dir.join("link-to-device");
            let from = dir.join("link-from-device");
            for p in [&to, &from] {
                let _ = fs::remove_file(p);
                let ok = Command::new("mkfifo")
                    .arg(p)
                    .status()
                    .is_ok_and(|s| s.success());
                if !ok {
                    return Err(format!("mkfifo {}: failed", p.display()));
                }
            }
            let mut qemu = launch(Serial::Semihosting).spawn(dir)?;
            match FifoTransport::open(&to, &from, CONNECT_TIMEOUT) {
                Ok(t) => Ok((qemu, Box::new(t))),
                Err(e) => Err(match qemu.exited() {
                    Some(status) => format!("QEMU exited with {status}: {}", qemu.stderr()),
                    None => format!("{}: {e}", dir.display()),
                }),
            }
        }
    }
}

/// Waits for QEMU's UART to connect.
fn accept(listener: &TcpListener, qemu: &mut Qemu) -> Result<TcpStream, String> {
    listener
        .set_nonblocking(true)
        .map_err(|e| format!("listener: {e}"))?;
    let deadline = Instant::now() + CONNECT_TIMEOUT;
    loop {
        match listener.accept() {
            Ok((stream, _)) => {
                stream
                    .set_nonblocking(false)
                    .map_err(|e| format!("socket: {e}"))?;
                return Ok(stream);
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(format!("accept: {e}")),
        }
        if let Some(status) = qemu.exited() {
            let err = qemu.stderr();
            return Err(format!("QEMU exited before connecting ({status}): {err}"));
        }
        if Instant::now() > deadline {
            return Err(format!("QEMU did not connect within {CONNECT_TIMEOUT:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Decodes the firmware's `defmt` log with `defmt-print` when it is
/// installed (`cargo install defmt-print`), into `dir/firmware.log`.
pub fn decode_log(elf: &Path, dir: &Path) {
    let target = dir.join("firmware.log");
    let Ok(input) = fs::File::open(dir.join("defmt.bin")) else {
        return;
    };
    let decoded = Command::new("defmt-print")
        .arg("-e")
        .arg(elf)
        .stdin(input)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .and_then(|mut child| {
            let mut text = String::new();
            if let Some(out) = child.stdout.as_mut() {
                out.read_to_string(&mut text)?;
            }
            child.wait()?;
            Ok(text)
        });
    let text = decoded.unwrap_or_else(|e| {
        format!(
            "defmt-print not available ({e}): install it with `cargo install defmt-print`, then\n\
             defmt-print -e {} < {}\n",
            elf.display(),
            dir.join("defmt.bin").display()
        )
    });
    let _ = fs::write(target, text);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn board_args_give_one_hex_word_per_joint() {
        let mut b = controller_core::Board::<f32, 6>::ideal();
        b.torque_limit = Some(SVector::from_fn(|i, _| i as f32 + 1.0));
        b.delay = 2;
        let args = board_args(&b);
        let limit = args
            .iter()
            .find_map(|a| a.strip_prefix("torque_limit="))
            .expect("the torque limit");
        let words: Vec<f32> = limit
            .split(':')
            .map(|w| f32::from_bits(u32::from_str_radix(w, 16).unwrap()))
            .collect();
        assert_eq!(words, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert!(args.contains(&"delay=2".to_string()));
        assert!(!args.iter().any(|a| a.starts_with("q_resolution=")));
    }
}
