# %% [markdown]
# # Translesional pressure drop versus severity
#
# A Jupyter-style script (cells marked `# %%`; run it as a script or open it
# in Jupyter/VS Code): the steady pressure drop p(0) - p(L) across the
# paper's stenosis (Table 1, CGS; Poiseuille inflow of peak velocity 45 cm/s,
# p = 0 at the outlet) for severities 0.2 to 0.7, classical and extended
# models, P2 on 100 elements, solved by one sweep each. Writes
# `OUT/pressure_vs_severity.png` (and .csv) and prints key=value lines.
#
#     python python/examples/pressure_vs_severity.py [--out DIR] [--points N]

# %%
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import bloodflow1d as bf  # noqa: E402

ap = argparse.ArgumentParser(description="pressure drop versus severity (matplotlib)")
ap.add_argument("--out", default="out/pressure_vs_severity", help="output folder")
ap.add_argument("--points", type=int, default=26, help="severities in [0.2, 0.7] (default 26)")
o, _ = ap.parse_known_args()  # known args only: Jupyter passes its own


# %%
def case(severity, model):
    vessel = bf.Vessel(
        bf.Geometry.paper_stenosis(6.0, 0.18, severity),
        bf.Wall.thin_shell(0.06, 5.02e6, 0.5, 0.18),
        bf.PowerLawProfile(gamma=9.0),
        bf.Fluid(1.055, 0.04),
    )
    return bf.SolverSpec(
        vessel,
        model=model,
        elements=100,
        degree=2,
        inlet=bf.Boundary.poiseuille_peak_velocity(45.0),
        outlet=bf.Boundary.pressure(0.0),
    )


severities = np.linspace(0.2, 0.7, o.points)
drops = {}
for model in ("classical", "extended"):
    result = bf.sweep_steady([case(s, model) for s in severities], fractions=[0.0, 1.0])
    assert result.failures == 0, result.errors
    drops[model] = result.pressure[:, 0] - result.pressure[:, 1]
    print(f"{model}_wall_s={result.wall_s:.3f}")

# %%
mmhg = 1333.22  # dyn/cm^2
fig, ax = plt.subplots(figsize=(7, 4.5))
for model, style in (("classical", "-"), ("extended", "--")):
    ax.plot(100 * severities, drops[model] / mmhg, style, label=model)
for paper in (23, 40, 50):
    ax.axvline(paper, color="0.85", zorder=0)
ax.set_xlabel("severity, % of the radius")
ax.set_ylabel("p(0) - p(L) [mmHg]")
ax.set_title("Steady pressure drop across the paper's stenosis (45 cm/s peak inflow)")
ax.legend()
fig.tight_layout()

out = pathlib.Path(o.out)
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "pressure_vs_severity.png", dpi=120)
np.savetxt(out / "pressure_vs_severity.csv",
           np.column_stack([severities, drops["classical"], drops["extended"]]),
           delimiter=",", header="severity,drop_classical,drop_extended", comments="")
print(f"drop_50_classical_mmhg={np.interp(0.5, severities, drops['classical']) / mmhg:.4f}")
print(f"drop_50_extended_mmhg={np.interp(0.5, severities, drops['extended']) / mmhg:.4f}")
print(f"figure={out / 'pressure_vs_severity.png'}")
