//! The device loop on a byte stream: a [`Device`] running OFASTSMC (f32)
//! is fed one `Vec<u8>` holding encoded frames (`Configure`, `Arm`, three
//! `Sample`s) as a serial port would deliver them, and prints every answer
//! it writes (`Status` reports and the `Command`s with the torque).
//!
//! `cargo run --release -p hil-bridge --example device_stream`

use controller_core::{ControlLaw, Ofastsmc, OfastsmcParams, Planar2Dof};
use hil_bridge::{
    Accumulator, Configure, ControllerId, Device, DeviceConfig, Frame, Message, Options, Sample,
    TickSource, MAX_FRAME_LEN,
};

/// A fake microsecond clock that advances 1 ms (one sample period) per read.
struct Clock(u64);

impl TickSource for Clock {
    fn ticks_per_second(&self) -> u32 {
        1_000_000
    }
    fn now(&mut self) -> u64 {
        self.0 += 1000;
        self.0
    }
}

fn main() {
    let params = OfastsmcParams::<f32> {
        law: ControlLaw::Corrected,
        ..Default::default()
    };
    let ctrl = Ofastsmc::new(params, Planar2Dof::default()).expect("valid parameters");
    let config = DeviceConfig::new(ControllerId::OFASTSMC_CORRECTED, 0);
    let mut device = Device::new(ctrl, Clock(0), config);

    // The host's side of the wire: the frames, COBS-encoded, back to back.
    let configure = Configure {
        joints: 2,
        controller: ControllerId::OFASTSMC_CORRECTED,
        param_set: 0,
        sample_time_us: 1000,
        options: Options::NONE,
    };
    let mut messages = vec![Message::Configure(configure), Message::Arm];
    for k in 0..3u8 {
        let t = f32::from(k) * 1e-3;
        let (q, z) = ([0.0, 0.0], [0.0, 0.0]);
        messages.push(Message::Sample(Sample {
            t,
            q,
            dq: z,
            qd: [0.5, 1.0],
            dqd: z,
            ddqd: z,
        }));
    }
    let mut stream: Vec<u8> = Vec::new();
    let mut buf = [0u8; MAX_FRAME_LEN];
    for (seq, message) in (0u32..).zip(messages) {
        let n = Frame::new(seq, message)
            .encode(&mut buf)
            .expect("MAX_FRAME_LEN holds any frame");
        stream.extend_from_slice(&buf[..n]);
    }
    println!("{} bytes on the wire", stream.len());

    // The device's side: hand it the bytes until none remain; decode what
    // it answers as the host would.
    let mut input = stream.as_slice();
    let mut host_rx: Accumulator = Accumulator::new();
    let mut commands = 0;
    while !input.is_empty() {
        let received = device.receive(input, &mut buf);
        input = received.remaining;
        for frame in host_rx.frames(&buf[..received.written]) {
            if let Message::Command(c) = frame.message {
                commands += 1;
                println!(
                    "Command for sample {}: torque = {:?} N m",
                    c.sample_seq, c.torque
                );
            } else {
                println!("{:?}", frame.message);
            }
        }
    }
    println!(
        "device state {:?}, torque {:?}",
        device.state(),
        device.torque()
    );
    assert_eq!(commands, 3, "every Sample is answered by a Command");
}
