"""The steady stenosis cases of the sweep examples (shared by sweep.py,
dask_sweep.py and the tests): the paper's vessel (Table 1, CGS) with
severity s in [0.2, 0.7], the lesion stretched by f in [0.75, 1.25]
(vessel length 6 f cm) and the mean inflow velocity U in [10, 40] cm/s,
the extended model, P1 on 100 elements (the paper's mesh and degree), the
same grid as `cargo run --release --example sweep`.
"""

import math

import bloodflow1d as bf


def sizes(n):
    """Grid sizes (stretches, severities, velocities) of n cases: the
    factorisation closest to a cube (25 x 20 x 20 for 10^4)."""
    best = None
    for a in (a for a in range(1, n + 1) if n % a == 0):
        for b in (b for b in range(1, n // a + 1) if (n // a) % b == 0):
            c = n // (a * b)
            spread = max(a, b, c) / min(a, b, c)
            if best is None or spread < best[0]:
                best = (spread, (c, b, a))
    if best is not None and best[0] <= 2.0:
        return best[1]
    side = math.ceil(n ** (1.0 / 3.0))
    return (side, side, side)


def grid(n):
    """n cases (severity, stretch, velocity) on a serpentine grid, the inflow
    varying fastest, so that consecutive cases are neighbours."""
    ns, nj, nk = sizes(n)

    def at(i, side, lo, hi):
        return lo if side == 1 else lo + (hi - lo) * i / (side - 1)

    cases = []
    for i in range(ns):
        for jj in range(nj):
            j = jj if i % 2 == 0 else nj - 1 - jj
            for kk in range(nk):
                k = kk if (i * nj + jj) % 2 == 0 else nk - 1 - kk
                cases.append((at(j, nj, 0.2, 0.7), at(i, ns, 0.75, 1.25), at(k, nk, 10.0, 40.0)))
    return cases[:n]


def spec(severity, stretch, velocity, model="extended", degree=1, elements=100):
    """The solver specification of one case."""
    vessel = bf.Vessel(
        bf.Geometry.paper_stenosis(6.0 * stretch, 0.18, severity, length_scale=stretch),
        bf.Wall.thin_shell(0.06, 5.02e6, 0.5, 0.18),
        bf.PowerLawProfile(gamma=9.0),
        bf.Fluid(1.055, 0.04),
    )
    q = math.pi * 0.18**2 * velocity
    return bf.SolverSpec(
        vessel,
        model=model,
        elements=elements,
        degree=degree,
        initial=bf.Initial.uniform_flow(q),
        inlet=bf.Boundary.flow(q),
        outlet=bf.Boundary.pressure(0.0),
    )


def chunk_size(cases, threads):
    """Chunks of 64 cases, or fewer for small sweeps (at least 4 chunks per
    thread), as the Rust example."""
    return max(1, min(64, cases // (4 * threads)))
