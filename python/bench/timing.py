"""Timing of the Python package against the Rust benches, in one run.

    python python/bench/timing.py [--controllers a,b] [--no-rust]

1. `Controller.step` from Python, numpy arrays in, the torque as a numpy
   array out (`c.step(t, q, dq, qd, dqd, ddqd).torque`): the median and the
   minimum over 30 batches of 20 000 calls, per call.
2. `ofastsmc.simulate` of scenarios/paper.toml, samples of 4 runs each
   (as criterion's closed-loop samples), both the extension's own call
   (`ofastsmc._ofastsmc.simulate`: scenario
   parse, closed loop, metrics, log to numpy) and the package's
   (`ofastsmc.simulate`, which adds the pandas DataFrame).
3. In the same run, in paired rounds (`--rounds`, 6): 3 such samples, then
   `cargo bench -p plant-sim --bench closed_loop -- <id>` (criterion: 10
   samples of 4 runs, from target/criterion/closed_loop/<id>/new/sample.json);
   the ratio of the two medians in each round (a pair seconds apart, so a
   slow phase of the VM affects both), their median and range, and the
   ratio of the fastest samples overall.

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


def simulate_samples(controller: str, samples: int = 3, runs: int = 4) -> tuple[list[float], list[float]]:
    """Per-run times, each the mean of `runs` consecutive runs (criterion's
    closed-loop samples are 4 runs each, so the two compare alike)."""
    raw, full = [], []
    for _ in range(samples):
        t0 = time.perf_counter()
        for _ in range(runs):
            _ofastsmc.simulate(PAPER, controller, None)
        t1 = time.perf_counter()
        for _ in range(runs):
            ofastsmc.simulate(PAPER, controller)
        t2 = time.perf_counter()
        raw.append((t1 - t0) / runs)
        full.append((t2 - t1) / runs)
    return raw, full


def rust_bench(controller: str) -> list[float]:
    """Criterion's samples (per run, s): each the mean of its iterations."""
    subprocess.run(
        ["cargo", "bench", "-p", "plant-sim", "--bench", "closed_loop", "--",
         f"closed_loop/{controller}$"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    new = ROOT / "target" / "criterion" / "closed_loop" / controller / "new"
    sample = json.loads((new / "sample.json").read_text())
    return [t / n * 1e-9 for t, n in zip(sample["times"], sample["iters"])]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controllers", default=",".join(ofastsmc.controllers()))
    ap.add_argument("--simulate", default="ofastsmc-digital,agitsmc",
                    help="controllers of the simulate comparison")
    ap.add_argument("--no-rust", action="store_true", help="skip the criterion bench")
    ap.add_argument("--rounds", type=int, default=6, help="paired rounds of the simulate comparison")
    args = ap.parse_args()
    ids = args.controllers.split(",")
    print("step from Python (numpy in, torque numpy out), per call:")
    for c in ids:
        t = step_times(c)
        print(f"  {c:20s} median {statistics.median(t) * 1e6:.3f} us, min {min(t) * 1e6:.3f} us",
              flush=True)
    print(f"simulate(scenarios/paper.toml) against the Rust closed_loop bench, {args.rounds} paired rounds:")
    med = statistics.median
    for c in args.simulate.split(","):
        raw, full, rust, pairs_raw, pairs_full = [], [], [], [], []
        for _ in range(args.rounds):
            r, f = simulate_samples(c)
            rs = [] if args.no_rust else rust_bench(c)
            raw += r
            full += f
            rust += rs
            if rs:
                pairs_raw.append(med(r) / med(rs))
                pairs_full.append(med(f) / med(rs))
        line = (f"  {c:18s} per run, median (fastest): extension {med(raw) * 1e3:.2f} "
                f"({min(raw) * 1e3:.2f}) ms, with DataFrame {med(full) * 1e3:.2f} ({min(full) * 1e3:.2f}) ms")
        if rust:
            line += (f", Rust {med(rust) * 1e3:.2f} ({min(rust) * 1e3:.2f}) ms\n"
                     f"  {'':18s} ratio per round, median [min, max]: extension {med(pairs_raw):.3f}x "
                     f"[{min(pairs_raw):.3f}, {max(pairs_raw):.3f}], with DataFrame {med(pairs_full):.3f}x "
                     f"[{min(pairs_full):.3f}, {max(pairs_full):.3f}]; fastest against fastest "
                     f"{min(raw) / min(rust):.3f}x, {min(full) / min(rust):.3f}x")
        print(line, flush=True)

if __name__ == "__main__":
    main()
