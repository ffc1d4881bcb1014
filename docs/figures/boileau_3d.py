"""The aligned cycle of the `boileau` example beside the 3D reference and the
benchmark's FVM code, as the PNG figures of docs/validation.md §16.

    python3 docs/figures/boileau_3d.py OUT.png CASE_3d.csv

CASE_3d.csv is what `cargo run --release --example boileau -- --case CASE`
writes beside its other output when the benchmark's data are found: tau
and, per quantity (and site), the columns <q>_1d, <q>_3d and <q>_fvm.
For example:

    cargo run --release --example boileau -- --case ibif --out out/boileau
    python3 docs/figures/boileau_3d.py docs/figures/boileau_3d_ibif.png out/boileau/ibif_3d.csv
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

UNITS = {"P": "P [kPa]", "Q": "Q [ml/s]", "dr": "dr [mm]", "dP": "dP [kPa]"}


def main(argv):
    if len(argv) != 3 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    out, path = Path(argv[1]), Path(argv[2])
    data = np.genfromtxt(path, delimiter=",", names=True)
    labels = [n[: -len("_1d")] for n in data.dtype.names if n.endswith("_1d")]
    sites = []
    for label in labels:
        site = label.split("_", 1)[1] if "_" in label else ""
        if site not in sites:
            sites.append(site)
    per_row = len(labels) // len(sites)
    fig, axes = plt.subplots(
        len(sites), per_row, figsize=(3.6 * per_row, 3.0 * len(sites)), dpi=100, squeeze=False
    )
    case = path.stem.replace("_3d", "")
    for k, label in enumerate(labels):
        ax = axes[k // per_row][k % per_row]
        quantity = label.split("_", 1)[0]
        ax.plot(data["tau"], data[f"{label}_3d"], color="0.5", lw=2.5, label="3D (Xiao et al.)")
        if np.isfinite(data[f"{label}_fvm"]).any():
            ax.plot(data["tau"], data[f"{label}_fvm"], "b--", lw=1, label="FVM (benchmark)")
        ax.plot(data["tau"], data[f"{label}_1d"], "k", lw=1, label="bloodflow1d")
        site = label.split("_", 1)[1] if "_" in label else "midpoint"
        ax.set_title(f"{case} {site}: {quantity}", fontsize=10)
        ax.set_xlabel("tau [s]")
        ax.set_ylabel(UNITS[quantity])
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
