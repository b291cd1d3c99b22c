#!/usr/bin/env python3
"""Independent cross-check of the protocol's golden frames.

Written from docs/protocol.md alone (sections 1-6 and 9.1: header, body
layouts per joint count N, CRC-32/ISO-HDLC, COBS), with no project code:
it encodes each example message of section 10 (N = 2 and N = 6) from its
field values with `struct`,
`zlib.crc32` and the COBS of section 4, and requires the result to be
byte for byte

  * the payload and the frame printed in docs/protocol.md section 10, and
  * the frame of hil-bridge/tests/codec.rs's golden vectors (which the
    crate's encoder and decoder are tested against),

so that the document, the Rust test vectors and an encoder that shares no
code with the crate agree. Run by `cargo xtask test` when python3 is
present; exit status 0 when everything matches.
"""

import re
import struct
import sys
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
VERSION = 0x02  # protocol version 2 (section 9)

# Message types (section 5).
CONFIGURE, SAMPLE, ARM, DISARM, PING = 0x01, 0x02, 0x03, 0x04, 0x05
COMMAND, STATUS, ERROR = 0x81, 0x82, 0x83


def cobs_encode(data: bytes) -> bytes:
    """COBS as section 4 specifies it."""
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out.append(len(block) + 1)
            out += block
            block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out.append(0xFF)
                out += block
                block = bytearray()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def payload(kind: int, seq: int, body: bytes) -> bytes:
    """Header (section 2), body, CRC-32 little-endian (section 3)."""
    head_body = struct.pack("<BBI", VERSION, kind, seq) + body
    return head_body + struct.pack("<I", zlib.crc32(head_body) & 0xFFFFFFFF)


def frame(p: bytes) -> bytes:
    """COBS of the payload and the 0x00 delimiter (section 1)."""
    return cobs_encode(p) + b"\x00"


def f32s(*xs: float) -> bytes:
    return struct.pack("<" + "f" * len(xs), *xs)


# The examples of section 10, from their descriptions there.
SATURATED = 0x04  # section 7.1
DISARMED_FLAG = 0x01  # section 7.2
WATCHDOG_TIMEOUT = 0x08  # section 7.4
TELEMETRY = 0x01  # section 9.1


def configure(joints: int, controller: int, param_set: int, ts_us: int, options=None) -> bytes:
    """Section 6.2: joints, controller, param_set, sample_time_us[, options]."""
    body = struct.pack("<BBHI", joints, controller, param_set, ts_us)
    return body if options is None else body + struct.pack("<B", options)


def sample(t: float, q, dq, qd, dqd, ddqd) -> bytes:
    """Section 6.3: joints (N), t, then q, dq, qd, dqd, ddqd, N f32 each."""
    n = len(q)
    assert all(len(v) == n for v in (dq, qd, dqd, ddqd))
    return struct.pack("<B", n) + f32s(t, *q, *dq, *qd, *dqd, *ddqd)


def command(sample_seq: int, torque, s, cycles: int, status: int, flags: int, telemetry=None) -> bytes:
    """Section 6.5: joints (N), sample_seq, torque[N], s[N], step_cycles,
    status, flags[, tau_hat[N], k1[N], k2[N]]."""
    n = len(torque)
    body = struct.pack("<BI", n, sample_seq) + f32s(*torque, *s) + struct.pack("<IBB", cycles, status, flags)
    if telemetry is not None:
        tau_hat, k1, k2 = telemetry
        body += f32s(*tau_hat, *k1, *k2)
    return body


TORQUE2, S2 = (12.5, -3.75), (0.0625, -0.125)
TORQUE6, S6 = (12.5, -3.75, 100.0, -0.5, 7.25, -64.0), (0.0625, -0.125, 0.25, -0.5, 1.0, -2.0)
TELEMETRY6 = ((1.5, -0.5, 3.0, -6.0, 0.75, 0.0), (20.0, 10.0, 30.0, 40.0, 50.0, 60.0), (0.25, 2.0, 0.5, 1.0, 4.0, 8.0))
EXAMPLES = {
    "Sample": payload(
        SAMPLE, 2, sample(0.001, (0.1, -0.2), (0.0, 0.5), (0.5, 1.0), (0.25, -0.25), (-1.0, 2.0))
    ),
    "Configure": payload(CONFIGURE, 0, configure(2, 2, 0, 1000)),
    "Arm": payload(ARM, 1, b""),
    "Disarm": payload(DISARM, 3, b""),
    "Ping": payload(PING, 7, b""),
    "Command": payload(COMMAND, 5, command(2, TORQUE2, S2, 4321, SATURATED, 0)),
    # state Disarmed (1, section 8.1), flags, last_sample_seq, frames_ok,
    # seq_gaps, watchdog_trips, then the eight drop counters (bad_crc = 2).
    "Status": payload(
        STATUS, 0, struct.pack("<BB4I8I", 1, DISARMED_FLAG, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0)
    ),
    "Error": payload(ERROR, 9, struct.pack("<BII", WATCHDOG_TIMEOUT, 41, 3001)),
    "Configure with options": payload(CONFIGURE, 0, configure(2, 4, 0, 1000, TELEMETRY)),
    "Command with telemetry": payload(
        COMMAND, 5, command(2, TORQUE2, S2, 4321, SATURATED, 0, ((1.5, -0.5), (20.0, 10.0), (0.25, 2.0)))
    ),
    # Section 10.3: six joints.
    "Configure, 6 joints": payload(CONFIGURE, 0, configure(6, 4, 0, 1000)),
    "Sample, 6 joints": payload(
        SAMPLE,
        2,
        sample(
            0.002,
            (0.1, -0.2, 0.3, -0.4, 0.5, -0.6),
            (0.0, 0.5, -0.5, 1.0, -1.0, 2.0),
            (0.5, 1.0, 1.5, -0.5, -1.0, -1.5),
            (0.25, -0.25, 0.0, 0.125, -0.125, 0.0),
            (-1.0, 2.0, -4.0, 8.0, -16.0, 32.0),
        ),
    ),
    "Command, 6 joints": payload(COMMAND, 5, command(2, TORQUE6, S6, 9876, SATURATED, 0)),
    "Command with telemetry, 6 joints": payload(
        COMMAND, 5, command(2, TORQUE6, S6, 9876, SATURATED, 0, TELEMETRY6)
    ),
}

# The order of the frames in codec.rs: `golden()`, `golden_extension()`,
# then `golden_six_joints()`.
CODEC_ORDER = [
    "Configure", "Sample", "Arm", "Disarm", "Ping", "Command", "Status", "Error",
    "Configure with options", "Command with telemetry",
    "Configure, 6 joints", "Sample, 6 joints", "Command, 6 joints", "Command with telemetry, 6 joints",
]

# The longest frame on the wire per joint count (section 4.1): the
# formula, and the examples' lengths against it.
def max_frame_len(n: int) -> int:
    longest_body = max(11 + 20 * n, 50)  # Command with telemetry, Status
    payload_len = 6 + longest_body + 4
    return payload_len + -(-payload_len // 254) + 1


def hex_bytes(text: str) -> bytes:
    return bytes(int(h, 16) for h in text.split())


def doc_vectors(doc: str) -> dict:
    """Section 10's payloads and frames, by example name."""
    out = {}
    section = doc.split("## 10. Worked examples", 1)[1]
    sample = section.split("### 10.2", 1)[0]
    wire = re.search(r"Frame on the wire \(\d+ bytes\):\s*```text\n(.*?)```", sample, re.S)
    rows = re.findall(r"^\| (\d+) \| `([0-9A-F ]+)` \|", sample, re.M)
    out["Sample"] = (hex_bytes(" ".join(b for _, b in rows)), hex_bytes(wire.group(1)))
    for name, block in re.findall(r"\*\*(.+?)\*\*, `seq`.*?```text\n(.*?)```", section, re.S):
        p, f = block.split("frame:")
        out[name] = (hex_bytes(p.replace("payload:", "")), hex_bytes(f))
    return out


def codec_vectors(src: str) -> list:
    """The byte arrays of codec.rs's golden vectors, in order."""
    arrays = re.findall(r"&\[\s*((?:0x[0-9A-F]{2},\s*)+)\]", src)
    return [bytes(int(h, 16) for h in re.findall(r"0x([0-9A-F]{2})", a)) for a in arrays]


def main() -> int:
    failures = []
    if zlib.crc32(b"123456789") != 0xCBF43926:
        failures.append("zlib.crc32 is not CRC-32/ISO-HDLC")
    doc = doc_vectors((ROOT / "docs/protocol.md").read_text())
    codec = codec_vectors((ROOT / "hil-bridge/tests/codec.rs").read_text())
    if sorted(doc) != sorted(EXAMPLES):
        failures.append(f"section 10 has examples {sorted(doc)}, expected {sorted(EXAMPLES)}")
    if len(codec) != len(CODEC_ORDER):
        failures.append(f"codec.rs has {len(codec)} golden frames, expected {len(CODEC_ORDER)}")
    for name, want_payload in EXAMPLES.items():
        want_frame = frame(want_payload)
        doc_payload, doc_frame = doc.get(name, (b"", b""))
        if doc_payload != want_payload:
            failures.append(f"{name}: docs/protocol.md payload {doc_payload.hex(' ')} != {want_payload.hex(' ')}")
        if doc_frame != want_frame:
            failures.append(f"{name}: docs/protocol.md frame {doc_frame.hex(' ')} != {want_frame.hex(' ')}")
    for n, want in ((2, 63), (6, 143)):
        if max_frame_len(n) != want:
            failures.append(f"max frame length for N = {n}: {max_frame_len(n)} != {want}")
    for name in ("Command with telemetry", "Command with telemetry, 6 joints"):
        n = EXAMPLES[name][6]  # the joint-count byte, first of the body
        if len(frame(EXAMPLES[name])) != max_frame_len(n):
            failures.append(f"{name}: {len(frame(EXAMPLES[name]))} bytes, not the maximum {max_frame_len(n)}")
    for name, got in zip(CODEC_ORDER, codec):
        want = frame(EXAMPLES[name])
        if got != want:
            failures.append(f"{name}: codec.rs frame {got.hex(' ')} != {want.hex(' ')}")
    for f in failures:
        print(f"golden frames: {f}", file=sys.stderr)
    if failures:
        return 1
    print(
        f"golden frames: {len(EXAMPLES)} examples encoded from docs/protocol.md match "
        f"its section 10 and the {len(codec)} frames of hil-bridge/tests/codec.rs"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
