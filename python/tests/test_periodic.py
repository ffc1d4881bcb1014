"""A periodic run from Python against the Rust example: Boileau et al.'s
common carotid artery (`cargo run --release --example boileau -- --case cca`,
SI units, P2 on 24 elements, RCR outlet, openBF's inflow table, the
benchmark's alpha = 1 and p_d = 10.933 kPa, periodic to 0.01 mmHg, then
0.056 s on for the 3D reference's alignment)."""

import math

import numpy as np
import pytest

import bloodflow1d as bf
from conftest import OPENBF, rust_csv


def cca_solver(inflow, p_d=10.9e3, alpha=None):
    beta = 4.0 / 3.0 * math.sqrt(math.pi) * 7.0e5 * 3.0e-4
    area = math.pi * 3.0e-3**2
    profile = bf.PowerLawProfile(gamma=2.0)
    if alpha is not None:
        profile = profile.with_momentum_coefficient(alpha)
    vessel = bf.Vessel(
        bf.Geometry.uniform(0.126, 3.0e-3),
        bf.Wall.from_beta(beta, area, p_d),
        profile,
        bf.Fluid.with_dynamic_viscosity(1060.0, 4.0e-3),
    )
    return bf.Solver(
        vessel,
        model="classical",
        elements=24,
        degree=2,
        inlet=bf.Boundary.flow(inflow),
        outlet=bf.Boundary.windkessel(2.4875e8, 1.8697e9, 1.7529e-10, 0.0),
    )


@pytest.fixture(scope="module")
def rust_cca(rust_out):
    rows = rust_csv(rust_out / "boileau", "boileau", "cca.csv", "--case", "cca", "--elements", "24", "--no-compare")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_periodic_cca_equals_rust_example(rust_cca):
    solver = cca_solver(bf.PeriodicSpline.read(OPENBF / "cca_inlet.dat"), p_d=10.933e3, alpha=1.0)
    solver.add_standard_probes(1)
    report = solver.run_periodic(tolerance=0.01 * 133.322)
    assert report["periodic_distance"] < 0.01 * 133.322
    solver.advance_to(solver.time + 0.056)
    probes = solver.probes()
    assert list(probes) == ["inlet", "mid", "outlet"]
    ours = {
        "t": probes["inlet"].t,
        "p_in": probes["inlet"].pressure,
        "p_mid": probes["mid"].pressure,
        "p_out": probes["outlet"].pressure,
        "q_in": probes["inlet"].flow,
        "q_mid": probes["mid"].flow,
        "q_out": probes["outlet"].flow,
        "a_in": probes["inlet"].area,
        "a_mid": probes["mid"].area,
        "a_out": probes["outlet"].area,
    }
    for key, expected in rust_cca.items():
        assert ours[key].shape == expected.shape, key
        scale = np.abs(expected).max()
        np.testing.assert_allclose(ours[key], expected, rtol=0.0, atol=1e-12 * scale, err_msg=key)
