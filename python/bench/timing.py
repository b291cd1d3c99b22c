"""Timing of the Python package against the Rust benches, in one run.

    python python/bench/timing.py [--controllers a,b] [--no-rust]

1. `Controller.step` from Python, numpy arrays in, the torque as a numpy
   array out (`c.step(t, q, dq, qd, dqd, ddqd).torque`): the median and the
   minimum over 30 batches of 20 000 calls, per call.
2. `ofastsmc.simulate` of scenarios/paper.toml: the median of 15 runs,
   both the extension's own call (`ofastsmc._ofastsmc.simulate`: scenario
   parse, closed loop, metrics, log to numpy) and the package's
   (`ofastsmc.simulate`, which adds the pandas DataFrame).
3. In the same run, between two rounds of 2: `cargo bench -p plant-sim
   --bench closed_loop -- <id>` (criterion; its median from
   target/criterion/closed_loop/<id>/new/estimates.json), and the ratio.

The VM's speed varies up to 3x between runs: only the ratios within one run
mean something.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import ofastsmc
from ofastsmc import _ofastsmc

ROOT = Path(__file__).resolve().parents[2]
PAPER = str(ROOT / "scenarios" / "paper.toml")


def step_times(controller: str, batches: int = 30, calls: int = 20_000) -> list[float]:
    c = ofastsmc.Controller(controller)
    sc = ofastsmc.Scenario(PAPER)
    qd, dqd, ddqd = sc.reference(0.5)
    q = qd + np.array([1e-3, -2e-3])
    dq = dqd + np.array([1e-2, 5e-3])
    per_call = []
    for _ in range(batches):
        c.reset()
        t0 = time.perf_counter()
        for _ in range(calls):
            c.step(0.5, q, dq, qd, dqd, ddqd).torque
        per_call.append((time.perf_counter() - t0) / calls)
    return per_call


def simulate_times(controller: str, runs: int = 15) -> tuple[list[float], list[float]]:
    raw, full = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        _ofastsmc.simulate(PAPER, controller, None)
        t1 = time.perf_counter()
        ofastsmc.simulate(PAPER, controller)
        t2 = time.perf_counter()
        raw.append(t1 - t0)
        full.append(t2 - t1)
    return raw, full


def rust_bench(controller: str) -> float:
    subprocess.run(
        ["cargo", "bench", "-p", "plant-sim", "--bench", "closed_loop", "--",
         f"closed_loop/{controller}$"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    est = ROOT / "target" / "criterion" / "closed_loop" / controller / "new" / "estimates.json"
    return json.loads(est.read_text())["median"]["point_estimate"] * 1e-9


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controllers", default="ofastsmc-digital,ofastsmc-paper,agitsmc")
    ap.add_argument("--no-rust", action="store_true", help="skip the criterion bench")
    args = ap.parse_args()
    ids = args.controllers.split(",")
    print("step from Python (numpy in, torque numpy out), per call:")
    for c in ids:
        t = step_times(c)
        print(f"  {c:20s} median {statistics.median(t) * 1e6:.3f} us, min {min(t) * 1e6:.3f} us")
    print("simulate(scenarios/paper.toml), median of 15 | Rust closed_loop bench median | ratio:")
    for c in ids:
        raw1, full1 = simulate_times(c)
        rust = None if args.no_rust else rust_bench(c)
        raw2, full2 = simulate_times(c)
        raw = statistics.median(raw1 + raw2)
        full = statistics.median(full1 + full2)
        line = f"  {c:20s} extension {raw * 1e3:.2f} ms, with DataFrame {full * 1e3:.2f} ms"
        if rust is not None:
            line += f" | Rust {rust * 1e3:.2f} ms | {raw / rust:.3f}x, {full / rust:.3f}x"
        print(line)


if __name__ == "__main__":
    main()
