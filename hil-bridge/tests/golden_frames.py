#!/usr/bin/env python3
"""Independent cross-check of the protocol's golden frames.

Written from docs/protocol.md alone (sections 1-6 and 9.1: header, body
layouts, CRC-32/ISO-HDLC, COBS), with no project code: it encodes each
example message of section 10 from its field values with `struct`,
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
VERSION = 0x01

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
COMMAND_BODY = struct.pack("<I", 2) + f32s(12.5, -3.75, 0.0625, -0.125) + struct.pack(
    "<IBB", 4321, SATURATED, 0
)
EXAMPLES = {
    "Sample": payload(
        SAMPLE, 2, f32s(0.001, 0.1, -0.2, 0.0, 0.5, 0.5, 1.0, 0.25, -0.25, -1.0, 2.0)
    ),
    "Configure": payload(CONFIGURE, 0, struct.pack("<BHI", 2, 0, 1000)),
    "Arm": payload(ARM, 1, b""),
    "Disarm": payload(DISARM, 3, b""),
    "Ping": payload(PING, 7, b""),
    "Command": payload(COMMAND, 5, COMMAND_BODY),
    # state Disarmed (1, section 8.1), flags, last_sample_seq, frames_ok,
    # seq_gaps, watchdog_trips, then the seven drop counters (bad_crc = 2).
    "Status": payload(
        STATUS, 0, struct.pack("<BB4I7I", 1, DISARMED_FLAG, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0, 0)
    ),
    "Error": payload(ERROR, 9, struct.pack("<BII", WATCHDOG_TIMEOUT, 41, 3001)),
    "Configure with options": payload(CONFIGURE, 0, struct.pack("<BHIB", 4, 0, 1000, TELEMETRY)),
    "Command with telemetry": payload(
        COMMAND, 5, COMMAND_BODY + f32s(1.5, -0.5, 20.0, 10.0, 0.25, 2.0)
    ),
}

# The order of the frames in codec.rs: `golden()` then `golden_extension()`.
CODEC_ORDER = [
    "Configure", "Sample", "Arm", "Disarm", "Ping", "Command", "Status", "Error",
    "Configure with options", "Command with telemetry",
]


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
