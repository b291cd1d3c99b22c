"""Shared fixtures: the repository root and the outputs of `cargo xtask sil`."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

import ofastsmc

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper.toml"


def sil_dir(scalar: str) -> Path:
    """`cargo xtask sil` of the paper scenario, every controller, in `scalar`.

    `cargo xtask test` writes them first and passes the directory in
    OFASTSMC_SIL_DIR (subdirectories `f64`, `f32`); run alone, pytest runs
    `cargo xtask sil` itself (skipped without cargo).
    """
    given = os.environ.get("OFASTSMC_SIL_DIR")
    if given:
        return Path(given) / scalar
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("cargo not found and OFASTSMC_SIL_DIR not set")
    out = ROOT / "target" / "pytest-sil" / scalar
    subprocess.run(
        [cargo, "xtask", "sil", "--scenario", str(PAPER),
         "--controllers", ",".join(ofastsmc.controllers()),
         "--scalar", scalar, "--out", str(out)],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
    )
    return out


@pytest.fixture(scope="session", params=["f64", "f32"])
def sil(request):
    """(scalar, directory) of a `cargo xtask sil` run."""
    return request.param, sil_dir(request.param)
