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
