"""Timing of the Python package against the Rust benches, in one run.

    python python/bench/timing.py [--controllers a,b] [--no-rust]

1. `Controller.step` from Python, numpy arrays in, the torque as a numpy
   array out (`c.step(t, q, dq, qd, dqd, ddqd).torque`): the median and the
   minimum over 30 batches of 20 000 calls, per call.
2. `ofastsmc.simulate` of scenarios/paper.toml: the median of 15 runs,
   both the extension's own call (`ofastsmc._ofastsmc.simulate`: scenario
   parse, closed loop, metrics, log to numpy) and the package's
   (`ofastsmc.simulate`, which adds the pandas DataFrame).
3. In the same run, alternating with three rounds of 2 (5 runs each):
   `cargo bench -p plant-sim --bench closed_loop -- <id>` twice (criterion;
   its median from target/criterion/closed_loop/<id>/new/estimates.json),
   and the ratios of the medians and of the fastest runs (the latter less
   sensitive to other load on the machine).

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


def simulate_times(controller: str, runs: int = 5) -> tuple[list[float], list[float]]:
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


def rust_bench(controller: str) -> tuple[float, float]:
    """Criterion's median, and the fastest of its samples (per run, s)."""
    subprocess.run(
        ["cargo", "bench", "-p", "plant-sim", "--bench", "closed_loop", "--",
         f"closed_loop/{controller}$"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    new = ROOT / "target" / "criterion" / "closed_loop" / controller / "new"
    median = json.loads((new / "estimates.json").read_text())["median"]["point_estimate"]
    sample = json.loads((new / "sample.json").read_text())
    fastest = min(t / n for t, n in zip(sample["times"], sample["iters"]))
    return median * 1e-9, fastest * 1e-9


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controllers", default=",".join(ofastsmc.controllers()))
    ap.add_argument("--simulate", default="ofastsmc-digital,ofastsmc-paper,agitsmc",
                    help="controllers of the simulate comparison")
    ap.add_argument("--no-rust", action="store_true", help="skip the criterion bench")
    args = ap.parse_args()
    ids = args.controllers.split(",")
    print("step from Python (numpy in, torque numpy out), per call:")
    for c in ids:
        t = step_times(c)
        print(f"  {c:20s} median {statistics.median(t) * 1e6:.3f} us, min {min(t) * 1e6:.3f} us",
              flush=True)
    print("simulate(scenarios/paper.toml): median (fastest) | Rust closed_loop bench | ratios:")
    for c in args.simulate.split(","):
        raw, full, rust, rust_min = [], [], [], []
        for round_ in range(3):
            r, f = simulate_times(c)
            raw += r
            full += f
            if round_ < 2 and not args.no_rust:
                m, fastest = rust_bench(c)
                rust.append(m)
                rust_min.append(fastest)
        raw_m, full_m = statistics.median(raw), statistics.median(full)
        line = (f"  {c:18s} extension {raw_m * 1e3:.2f} ({min(raw) * 1e3:.2f}) ms, "
                f"with DataFrame {full_m * 1e3:.2f} ({min(full) * 1e3:.2f}) ms")
        if rust:
            rust_m = statistics.median(rust)
            line += (f" | Rust {rust_m * 1e3:.2f} ({min(rust_min) * 1e3:.2f}) ms"
                     f" | medians {raw_m / rust_m:.3f}x, {full_m / rust_m:.3f}x;"
                     f" fastest {min(raw) / min(rust_min):.3f}x, {min(full) / min(rust_min):.3f}x")
        print(line, flush=True)

if __name__ == "__main__":
    main()
