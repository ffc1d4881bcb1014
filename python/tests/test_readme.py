"""The README's Python block runs as printed (from the repository root,
where its paths point)."""

import os
import re

from conftest import ROOT


def test_readme_python_block_runs(capsys):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a Python block"
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for block in blocks:
            exec(compile(block, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "dyn/cm^2 across the lesion" in out and "severity 1.5" in out
