"""Shared set-up: the repository, the Rust examples' outputs to compare with,
and the paper's parameters (Table 1, CGS)."""

import csv
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
OPENBF = ROOT / "tests" / "data" / "openbf"

# Table 1 of the paper (CGS: cm, g, s, dyn/cm^2)
LENGTH, RMAX, H, E, SIGMA, RHO, NU, GAMMA = 6.0, 0.18, 0.06, 5.02e6, 0.5, 1.055, 0.04, 9.0
PEAK_VELOCITY = 45.0
CASES = {"23": 1.0 - 0.1394 / RMAX, "40": 0.40, "50": 0.50}


def paper_vessel(bf, severity, length=LENGTH, scale=1.0):
    return bf.Vessel(
        bf.Geometry.paper_stenosis(length, RMAX, severity, length_scale=scale),
        bf.Wall.thin_shell(H, E, SIGMA, RMAX, 0.0),
        bf.PowerLawProfile(gamma=GAMMA),
        bf.Fluid(RHO, NU),
    )


def run_example(name, *args):
    """Runs a Rust example (release) from the repository root; returns its
    stdout. The examples are built by `cargo test --release` before."""
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "--example", name, "--", *args],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    )
    return out.stdout


def rust_csv(folder, example, csv_name, *args):
    """The rows (dicts) of a CSV file a Rust example writes into `folder`
    (run with `*args --out folder` unless the file is already there)."""
    path = pathlib.Path(folder) / csv_name
    if not path.exists():
        run_example(example, *args, "--out", str(folder))
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="session")
def rust_out(tmp_path_factory):
    """A folder for the Rust examples' outputs (or BLOODFLOW1D_RUST_OUT, where
    they were written before)."""
    given = os.environ.get("BLOODFLOW1D_RUST_OUT")
    if given:
        return pathlib.Path(given)
    return tmp_path_factory.mktemp("rust")
