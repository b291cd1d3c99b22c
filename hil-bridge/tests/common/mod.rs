//! Helpers shared by the integration tests: message strategies and the
//! encoder into a vector.

use controller_core::Status;
use hil_bridge::{
    Command, Configure, ControllerId, DeviceState, DropCounts, ErrorCode, ErrorReport, Frame,
    LinkFlags, Message, Options, Sample, StatusReport, Telemetry, MAX_JOINTS,
};
use proptest::prelude::*;

pub fn any_f32() -> impl Strategy<Value = f32> + Clone {
    // Every bit pattern: NaNs, infinities, subnormals, -0.0.
    any::<u32>().prop_map(f32::from_bits)
}

/// `N` values of `s`.
fn joints<T: Strategy + Clone, const N: usize>(s: T) -> impl Strategy<Value = [T::Value; N]> + Clone
where
    T::Value: Clone,
{
    proptest::array::uniform::<T, N>(s)
}

fn drop_counts() -> impl Strategy<Value = DropCounts> + Clone {
    any::<[u32; 8]>().prop_map(|[a, b, c, d, e, f, g, h]| DropCounts {
        bad_cobs: a,
        bad_crc: b,
        bad_version: c,
        unknown_type: d,
        bad_length: e,
        bad_field: f,
        oversized: g,
        bad_joints: h,
    })
}

/// Any message of `N` joints, its f32 fields from `f`, its `Configure`
/// naming any joint count.
pub fn message_with<const N: usize>(
    f: impl Strategy<Value = f32> + Clone + 'static,
) -> impl Strategy<Value = Message<N>> + Clone {
    let state = prop_oneof![
        Just(DeviceState::Unconfigured),
        Just(DeviceState::Disarmed),
        Just(DeviceState::Armed),
        Just(DeviceState::Tripped),
    ];
    prop_oneof![
        (
            any::<u8>(),
            any::<u8>(),
            any::<u16>(),
            any::<u32>(),
            any::<u8>()
        )
            .prop_map(|(j, c, p, ts, o)| Message::Configure(Configure {
                joints: j,
                controller: ControllerId(c),
                param_set: p,
                sample_time_us: ts,
                options: Options::from_bits_retain(o),
            })),
        (
            f.clone(),
            joints(f.clone()),
            joints(f.clone()),
            joints(f.clone()),
            joints(f.clone()),
            joints(f.clone())
        )
            .prop_map(|(t, q, dq, qd, dqd, ddqd)| Message::Sample(Sample {
                t,
                q,
                dq,
                qd,
                dqd,
                ddqd
            })),
        Just(Message::Arm),
        Just(Message::Disarm),
        Just(Message::Ping),
        (
            any::<u32>(),
            joints(f.clone()),
            joints(f.clone()),
            any::<u32>(),
            any::<u8>(),
            any::<u8>(),
            proptest::option::of((joints(f.clone()), joints(f.clone()), joints(f)))
        )
            .prop_map(
                |(seq, torque, s, cycles, st, fl, tel)| Message::Command(Command {
                    sample_seq: seq,
                    torque,
                    s,
                    step_cycles: cycles,
                    status: Status::from_bits_retain(st),
                    flags: LinkFlags::from_bits_retain(fl),
                    telemetry: tel.map(|(tau_hat, k1, k2)| Telemetry { tau_hat, k1, k2 }),
                })
            ),
        (state, any::<u8>(), any::<[u32; 4]>(), drop_counts()).prop_map(
            |(state, fl, [a, b, c, d], dropped)| Message::Status(StatusReport {
                state,
                flags: LinkFlags::from_bits_retain(fl),
                last_sample_seq: a,
                frames_ok: b,
                seq_gaps: c,
                watchdog_trips: d,
                dropped,
            })
        ),
        (any::<u8>(), any::<u32>(), any::<u32>()).prop_map(|(c, r, d)| Message::Error(
            ErrorReport {
                code: ErrorCode(c),
                ref_seq: r,
                detail: d,
            }
        )),
    ]
}

/// The frame's bytes on the wire.
pub fn encode<const N: usize>(frame: &Frame<N>) -> Vec<u8> {
    let mut out = [0u8; hil_bridge::max_frame_len(MAX_JOINTS)];
    let n = frame
        .encode(&mut out)
        .expect("max_frame_len(MAX_JOINTS) holds any frame");
    out[..n].to_vec()
}
