//! The boot arguments that tell the firmware's controller its hardware and
//! behaviour: the board (`torque_limit=`, `q_resolution=`, `dq_noise=`,
//! `delay=`, `velocity=`: [`board_arg`]) and the fault policy and start (`fault=`,
//! `start=`: [`behaviour_arg`], [`Behaviour`]). The protocol has no field
//! for them, so whoever starts the firmware chooses them, as it chooses
//! the controller (the semihosting command line on QEMU, `firmware/src/main.rs`;
//! on a board a build setting or a configuration word).
//!
//! Each parser takes one argument and says whether it was one of its own
//! (`Ok(true)`), not one of its own (`Ok(false)`), or one of its own whose
//! value does not parse (`Err` with the key), and leaves what it fills
//! unchanged unless the value parses. The board's parser is generic over
//! the joint count, so that this module needs nothing of the arm the
//! firmware is built for.

// `ArmBoard`: what a controller is told about its hardware (limits, encoder
// resolution, delay, velocity source); this crate's `board` is the chip's.
use controller_core::board::Board as ArmBoard;
use controller_core::{FaultPolicy, VelocitySource};

/// Applies one board argument of the boot command line to `board`:
/// `torque_limit=L1:L2:...`, `q_resolution=R1:R2:...` and
/// `dq_noise=N1:N2:...` (`N` values, one
/// per joint, each the bits of an `f32` in hexadecimal, so that the value is
/// exactly the host's `f32`; colons, since QEMU's `-semihosting-config`
/// takes commas as its own separator), `delay=N` (samples) and
/// `velocity=differenced|measured`. `Ok(false)`: not a board argument;
/// `Err(key)`: a board argument whose value does not parse (or has another
/// number of values than `N`).
pub fn board_arg<const N: usize>(
    board: &mut ArmBoard<f32, N>,
    arg: &str,
) -> Result<bool, &'static str> {
    let per_joint = |v: &str| -> Option<[f32; N]> {
        // `split_once`, not `split`: `split`'s searcher keeps a panic path
        // (a slice index) that the whole-firmware no-panic proof refuses.
        let mut out = [0.0; N];
        let mut rest = Some(v);
        for o in &mut out {
            let (x, tail) = match rest?.split_once(':') {
                Some((x, tail)) => (x, Some(tail)),
                None => (rest?, None),
            };
            *o = u32::from_str_radix(x, 16).ok().map(f32::from_bits)?;
            rest = tail;
        }
        rest.is_none().then_some(out)
    };
    let Some((key, value)) = arg.split_once('=') else {
        return Ok(false);
    };
    match key {
        "torque_limit" => {
            let l = per_joint(value).ok_or("torque_limit")?;
            board.torque_limit = Some(l.into());
        }
        "q_resolution" => board.q_resolution = per_joint(value).ok_or("q_resolution")?.into(),
        "dq_noise" => board.dq_noise = per_joint(value).ok_or("dq_noise")?.into(),
        "delay" => board.delay = value.parse().map_err(|_| "delay")?,
        "velocity" => {
            board.velocity = match value {
                "differenced" => VelocitySource::Differenced,
                "measured" => VelocitySource::Measured,
                _ => return Err("velocity"),
            }
        }
        _ => return Ok(false),
    }
    Ok(true)
}

/// How OFASTSMC starts after a reset of the device (`Configure`, `Arm`);
/// see the [`controllers`](super) module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Start {
    /// The first step after a reset takes over the torque the device held
    /// (`Ofastsmc::reset_with`): zero, or the sample's measured applied
    /// torque. The default.
    #[default]
    Bumpless,
    /// The law's own first torque (a plain reset), as `cargo xtask sil`,
    /// whose simulated arm starts at rest, held at its initial position.
    Law,
}

/// What the host chooses at boot about the controller's behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Behaviour {
    /// The torque of a fault step (`fault=`; default `zero`).
    pub fault: FaultPolicy,
    /// How OFASTSMC starts after a reset (`start=`; default `bumpless`).
    pub start: Start,
}

/// Applies one behaviour argument of the boot command line to `b`:
/// `fault=zero|hold-last|gravity` and `start=bumpless|law`. `Ok(false)`:
/// not a behaviour argument; `Err(key)`: one whose value is not one of
/// these.
pub fn behaviour_arg(b: &mut Behaviour, arg: &str) -> Result<bool, &'static str> {
    let Some((key, value)) = arg.split_once('=') else {
        return Ok(false);
    };
    match key {
        "fault" => {
            b.fault = match value {
                "zero" => FaultPolicy::Zero,
                "hold-last" => FaultPolicy::HoldLast,
                "gravity" => FaultPolicy::Gravity,
                _ => return Err("fault"),
            }
        }
        "start" => {
            b.start = match value {
                "bumpless" => Start::Bumpless,
                "law" => Start::Law,
                _ => return Err("start"),
            }
        }
        _ => return Ok(false),
    }
    Ok(true)
}

// Run on the host by `cargo test -p xtask` (which compiles this file with
// `controllers.rs`; the firmware itself has no test harness).
#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};

    #[test]
    fn board_arguments_take_one_value_per_joint_and_name_a_wrong_count() {
        let mut b = ArmBoard::<f32, 2>::ideal();
        let (x, y) = (1.5f32.to_bits(), (-0.25f32).to_bits());
        assert_eq!(
            board_arg(&mut b, &format!("torque_limit={x:08x}:{y:08x}")),
            Ok(true)
        );
        assert_eq!(b.torque_limit, Some(Vector2::new(1.5, -0.25)));
        for bad in [
            format!("torque_limit={x:08x}"),
            format!("torque_limit={x:08x}:{y:08x}:{y:08x}"),
            format!("torque_limit={x:08x}:"),
            format!("torque_limit=:{y:08x}"),
            "torque_limit=".to_string(),
        ] {
            assert_eq!(board_arg(&mut b, &bad), Err("torque_limit"), "{bad}");
        }
        assert_eq!(
            board_arg(&mut b, &format!("q_resolution={y:08x}:zz")),
            Err("q_resolution")
        );
        // A refused argument leaves the board as it was.
        assert_eq!(b.torque_limit, Some(Vector2::new(1.5, -0.25)));
        assert_eq!(b.q_resolution, Vector2::zeros());
    }

    #[test]
    fn behaviour_arguments_parse_and_name_a_bad_value() {
        let mut b = Behaviour::default();
        assert_eq!(behaviour_arg(&mut b, "fault=hold-last"), Ok(true));
        assert_eq!(behaviour_arg(&mut b, "start=law"), Ok(true));
        assert_eq!(
            b,
            Behaviour {
                fault: FaultPolicy::HoldLast,
                start: Start::Law
            }
        );
        assert_eq!(behaviour_arg(&mut b, "fault=gravity"), Ok(true));
        assert_eq!(b.fault, FaultPolicy::Gravity);
        assert_eq!(behaviour_arg(&mut b, "fault=hold"), Err("fault"));
        assert_eq!(behaviour_arg(&mut b, "start=soft"), Err("start"));
        assert_eq!(behaviour_arg(&mut b, "delay=2"), Ok(false));
        assert_eq!(behaviour_arg(&mut b, "ofastsmc-eso"), Ok(false));
        assert_eq!(b.fault, FaultPolicy::Gravity);
    }

    #[test]
    fn board_arguments_take_as_many_values_as_the_arm_has_joints() {
        let mut b = ArmBoard::<f32, 3>::ideal();
        let (x, y, z) = (1.0f32.to_bits(), 2.0f32.to_bits(), 0.5f32.to_bits());
        assert_eq!(
            board_arg(&mut b, &format!("q_resolution={x:08x}:{y:08x}:{z:08x}")),
            Ok(true)
        );
        assert_eq!(b.q_resolution, Vector3::new(1.0, 2.0, 0.5));
        assert_eq!(
            board_arg(&mut b, &format!("torque_limit={x:08x}:{y:08x}")),
            Err("torque_limit")
        );
        assert_eq!(b.torque_limit, None);
    }
}
