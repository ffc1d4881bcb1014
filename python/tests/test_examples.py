"""The Python examples run end to end and agree with what they compare with."""

import csv
import pathlib
import subprocess
import sys

import pytest

from conftest import ROOT, rust_csv

EXAMPLES = ROOT / "python" / "examples"


def run(script, *args):
    out = subprocess.run([sys.executable, str(EXAMPLES / script), *args], check=True,
                         capture_output=True, text=True, timeout=600)
    return dict(line.split("=", 1) for line in out.stdout.splitlines() if "=" in line)


def test_python_sweep_equals_the_rust_example(tmp_path, rust_out):
    # the same threads, so the same chunks and warm-start chains
    keys = run("sweep.py", "--cases", "400", "--threads", "2", "--out", str(tmp_path))
    assert keys["cases"] == "400" and keys["failures"] == "0"
    theirs = rust_csv(rust_out / "sweep", "sweep", "sweep.csv", "--cases", "400", "--threads", "2")
    with open(tmp_path / "sweep.csv") as f:
        ours = list(csv.DictReader(f))
    assert len(ours) == len(theirs) == 400
    for a, b in zip(ours, theirs):
        for k in ("severity", "stretch", "velocity", "iterations"):
            assert a[k] == b[k], k
        # the Rust example prints 11 significant digits
        assert float(a["p_inlet"]) == pytest.approx(float(b["p_inlet"]), rel=1e-10)


def test_dask_sweep_on_a_local_cluster_equals_the_serial_sweep(tmp_path):
    pytest.importorskip("dask.distributed")
    pytest.importorskip("pandas")
    keys = run("dask_sweep.py", "--cases", "120", "--chunk", "15", "--workers", "2",
               "--out", str(tmp_path))
    assert keys["workers"] == "2" and keys["chunks"] == "8" and keys["failures"] == "0"
    assert keys["equal_to_serial"] == "true", keys["max_rel_difference"]
    assert (tmp_path / "dask_sweep.csv").stat().st_size > 0


def test_pressure_versus_severity_plot(tmp_path):
    pytest.importorskip("matplotlib")
    keys = run("pressure_vs_severity.py", "--out", str(tmp_path), "--points", "6")
    assert pathlib.Path(keys["figure"]).stat().st_size > 10_000
    with open(tmp_path / "pressure_vs_severity.csv") as f:
        rows = list(csv.DictReader(f))
    for model in ("classical", "extended"):
        drops = [float(r[f"drop_{model}"]) for r in rows]
        assert all(b > a > 0 for a, b in zip(drops, drops[1:])), model
