"""Figure 4 of the paper (tracking error of joint 1, OFASTSMC against
AGITSMC) from `ofastsmc.simulate`, with matplotlib, notebook style: each
`# %%` cell runs on its own in Jupyter/VS Code, or run the whole file:

    python python/examples/figure4.py [--out DIR]

The same runs as `cargo xtask sil` (scenarios/paper.toml, the same
controllers, bit for bit: python/tests/test_sil_bitwise.py), drawn as
`cargo xtask sil`'s fig4_e1.png: e1 over [0, T], and |e1| on a log scale
for t >= 1 s, where the runs differ by orders of magnitude.
"""

# %% Runs
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import ofastsmc

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper.toml"
CONTROLLERS = ["ofastsmc-paper", "ofastsmc-corrected", "ofastsmc-eso", "ofastsmc-digital", "agitsmc"]

runs = {c: ofastsmc.simulate(PAPER, c) for c in CONTROLLERS}

# %% Metrics of the figure (SPEC section 6, as in report.md)
for c, r in runs.items():
    m = r["metrics"]["joint_1"]
    print(f"{c:20s} e_max {m['e_max']:.4f} rad, e_max_1s {m['e_max_1s']:.3e} rad, "
          f"e_rms {m['e_rms']:.4f} rad, t_settle {m['t_settle']:.3f} s")

# %% Figure 4
fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
for c, r in runs.items():
    log = r["log"]
    top.plot(log["t"], log["e_1"], label=c)
    late = log["t"] >= 1.0
    bottom.semilogy(log["t"][late], np.maximum(np.abs(log["e_1"][late]), 1e-12), label=c)
top.set_ylabel("e1 = q1 - qd1 (rad)")
top.set_title("Fig. 4: tracking error of joint 1 (paper scenario, fault from t > 3 s)")
top.legend()
bottom.set_ylabel("|e1| (rad), t >= 1 s")
bottom.set_xlabel("t (s)")
bottom.axvline(3.0, color="grey", lw=0.8, ls=":")
fig.tight_layout()

# %% Save
if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=ROOT / "target" / "examples")
    out = ap.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "fig4_e1.png", dpi=120)
    print(f"wrote {out / 'fig4_e1.png'}")
