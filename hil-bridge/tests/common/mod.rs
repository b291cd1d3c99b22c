//! Helpers shared by the integration tests: message strategies and the
//! encoder into a vector.

use controller_core::Status;
use hil_bridge::{
    Command, Configure, ControllerId, DeviceState, DropCounts, ErrorCode, ErrorReport, Frame,
    LinkFlags, Message, Options, Sample, StatusReport, Telemetry, MAX_FRAME_LEN,
};
use proptest::prelude::*;

pub fn any_f32() -> impl Strategy<Value = f32> + Clone {
    // Every bit pattern: NaNs, infinities, subnormals, -0.0.
    any::<u32>().prop_map(f32::from_bits)
}

fn pair<T: Strategy + Clone>(s: T) -> impl Strategy<Value = [T::Value; 2]> + Clone {
    (s.clone(), s).prop_map(|(a, b)| [a, b])
}

fn drop_counts() -> impl Strategy<Value = DropCounts> + Clone {
    any::<[u32; 7]>().prop_map(|[a, b, c, d, e, f, g]| DropCounts {
        bad_cobs: a,
        bad_crc: b,
        bad_version: c,
        unknown_type: d,
        bad_length: e,
        bad_field: f,
        oversized: g,
    })
}

pub fn message_with(
    f: impl Strategy<Value = f32> + Clone + 'static,
) -> impl Strategy<Value = Message> + Clone {
    let state = prop_oneof![
        Just(DeviceState::Unconfigured),
        Just(DeviceState::Disarmed),
        Just(DeviceState::Armed),
        Just(DeviceState::Tripped),
    ];
    prop_oneof![
        (any::<u8>(), any::<u16>(), any::<u32>(), any::<u8>()).prop_map(|(c, p, ts, o)| {
            Message::Configure(Configure {
                controller: ControllerId(c),
                param_set: p,
                sample_time_us: ts,
                options: Options::from_bits_retain(o),
            })
        }),
        (
            f.clone(),
            pair(f.clone()),
            pair(f.clone()),
            pair(f.clone()),
            pair(f.clone()),
            pair(f.clone())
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
            pair(f.clone()),
            pair(f.clone()),
            any::<u32>(),
            any::<u8>(),
            any::<u8>(),
            proptest::option::of((pair(f.clone()), pair(f.clone()), pair(f)))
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

pub fn encode(frame: &Frame) -> Vec<u8> {
    let mut out = [0u8; MAX_FRAME_LEN];
    let n = frame
        .encode(&mut out)
        .expect("MAX_FRAME_LEN holds any frame");
    out[..n].to_vec()
}
