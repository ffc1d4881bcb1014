"""Pressure (mmHg, top) and flow (ml/s, bottom) against time from the CSV
files of the `boileau` and `openbf` examples, as the PNG figures of
docs/validation.md.

    python3 docs/figures/waveforms.py OUT.png TITLE FILE.csv:POINT[:LABEL] ...

POINT is in, mid or out (the columns p_<POINT> and q_<POINT>). For example,
after `cargo run --release --example boileau -- --case uta`:

    python3 docs/figures/waveforms.py docs/figures/boileau_uta.png "Boileau uta" \\
        out/boileau/uta.csv:in:inlet out/boileau/uta.csv:mid:middle out/boileau/uta.csv:out:outlet
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MMHG = 133.322  # Pa


def main(argv):
    if len(argv) < 4 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    out, title, series = Path(argv[1]), argv[2], argv[3:]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7), dpi=100)
    for item in series:
        parts = item.split(":")
        path, point = parts[0], parts[1]
        label = parts[2] if len(parts) > 2 else f"{Path(path).stem}/{point}"
        data = np.genfromtxt(path, delimiter=",", names=True)
        top.plot(data["t"], data[f"p_{point}"] / MMHG, lw=1, label=label)
        bottom.plot(data["t"], data[f"q_{point}"] * 1e6, lw=1, label=label)
    for ax, what in ((top, "p [mmHg]"), (bottom, "Q [ml/s]")):
        ax.set_title(f"{title}: {what}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="right")
    fig.tight_layout()
    fig.savefig(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
