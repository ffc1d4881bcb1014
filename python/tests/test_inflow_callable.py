"""A user-defined inflow callable: the same waveform as a Python function
and as a FourierSeries (evaluated in Rust) gives the same run."""

import math
import time

import numpy as np
import pytest

import bloodflow1d as bf
from test_periodic import cca_solver

PERIOD, MEAN, COS, SIN = 1.1, 6.0e-6, [3.0e-6, 1.0e-6], [2.0e-6, 0.0]


def fourier(t):
    w = 2.0 * math.pi * t / PERIOD
    return MEAN + sum(a * math.cos((k + 1) * w) + b * math.sin((k + 1) * w)
                      for k, (a, b) in enumerate(zip(COS, SIN)))


def test_callable_inflow_equals_the_series():
    series = bf.FourierSeries(PERIOD, MEAN, COS, SIN)
    assert abs(series(0.3) - fourier(0.3)) <= 1e-15 * MEAN
    runs = {}
    for name, inflow in [("series", series), ("callable", fourier)]:
        solver = cca_solver(inflow)
        solver.add_probe("mid", 0.063)
        start = time.perf_counter()
        solver.advance_to(0.4)
        runs[name] = (solver.probes()["mid"], time.perf_counter() - start)
    a, b = runs["series"][0], runs["callable"][0]
    np.testing.assert_allclose(b.t, a.t, rtol=1e-12)
    np.testing.assert_allclose(b.pressure, a.pressure, rtol=1e-12)
    np.testing.assert_allclose(b.flow, a.flow, rtol=0, atol=1e-12 * np.abs(a.flow).max())
    # documented as slower than a table or series (the GIL per call); not gated
    print(f"series {runs['series'][1]:.3f} s, callable {runs['callable'][1]:.3f} s")


def test_initial_function_is_projected():
    # a state linear in z: the P2 projection reproduces it to round-off
    def state(z):
        return math.pi * 9e-6 * (1.0 + 0.1 * z), 1e-6 * (1.0 + z)

    b = bf.Solver(
        bf.Vessel(
            bf.Geometry.uniform(0.126, 3.0e-3),
            bf.Wall(1.0e5),
            bf.PowerLawProfile(2.0),
            bf.Fluid(1060.0, 4e-6),
        ),
        model="classical",
        elements=8,
        initial=bf.Initial.function(state),
        inlet=bf.Boundary.flow(1e-6),
        outlet=bf.Boundary.resistance(1e8),
    )
    for z in (0.0, 0.031, 0.05, 0.126):
        c = b.evaluate(z)
        area, flow = state(z)
        assert c["area"] == pytest.approx(area, rel=1e-13)
        assert c["flow"] == pytest.approx(flow, rel=1e-13)
