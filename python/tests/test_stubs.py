"""The type stubs (bloodflow1d/_native.pyi) match the installed module:
every class, function, method, argument and default (mypy's stubtest)."""

import subprocess
import sys

import pytest

from conftest import ROOT


def test_stubs_match_the_module(tmp_path):
    pytest.importorskip("mypy.stubtest")
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "bloodflow1d._native",
         "--allowlist", str(ROOT / "python" / "stubtest-allowlist.txt")],
        cwd=tmp_path,  # the installed package, not the source folder
        capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_help_shows_the_solvers_arguments():
    # Solver passes its arguments on to SolverSpec; help() and inspect show
    # SolverSpec's, not (*args, **kwargs)
    import inspect

    import bloodflow1d as bf

    solver, spec = inspect.signature(bf.Solver), inspect.signature(bf.SolverSpec)
    assert list(solver.parameters) == list(spec.parameters)
    assert [p.default for p in solver.parameters.values()] == \
        [p.default for p in spec.parameters.values()]
    assert "time_stepper='ssp-rk3'" in str(solver)
