"""Periodic sweeps: vessels and networks to their periodic states in
parallel, equal to one-by-one runs, and obeying the Windkessel's periodic
law mean(p_out) = (R1 + R2) mean(Q_out)."""

import math

import numpy as np
import pytest

import bloodflow1d as bf
from conftest import OPENBF
from test_network_radial import R1, R2, bifurcation

CCA_R1, CCA_R2 = 2.4875e8, 1.8697e9


def cca_spec(scale):
    """Boileau's CCA with the peripheral resistance R2 scaled."""
    beta = 4.0 / 3.0 * math.sqrt(math.pi) * 7.0e5 * 3.0e-4
    vessel = bf.Vessel(
        bf.Geometry.uniform(0.126, 3.0e-3),
        bf.Wall.from_beta(beta, math.pi * 3.0e-3**2, 10.9e3),
        bf.PowerLawProfile(2.0),
        bf.Fluid.with_dynamic_viscosity(1060.0, 4.0e-3),
    )
    return bf.SolverSpec(vessel, model="classical", elements=24, degree=2,
                         inlet=bf.Boundary.flow(bf.PeriodicSpline.read(OPENBF / "cca_inlet.dat")),
                         outlet=bf.Boundary.windkessel(CCA_R1, scale * CCA_R2, 1.7529e-10))


def test_periodic_sweep_of_vessels_equals_single_runs():
    scales = [0.8, 1.0, 1.2]
    specs = [cca_spec(s) for s in scales]
    result = bf.sweep_periodic(specs, threads=2, waveforms=True)
    assert result.failures == 0 and result.probe_names == ["f0", "f1", "f2"]
    assert result.p_max.shape == (3, 3)
    for i, spec in enumerate(specs):
        solver = spec.build()
        for k, f in enumerate([0.0, 0.5, 1.0]):
            solver.add_probe(f"f{k}", f * 0.126)
        report = solver.run_periodic()
        assert result.cycles[i] == report["cycles"]
        out = solver.probes()["f2"]
        assert result.p_max[i, 2] == out.pressure.max()
        np.testing.assert_array_equal(result.waveforms[i]["f2"].pressure, out.pressure)
        # the RCR's periodic law (within the periodicity tolerance)
        r_total = CCA_R1 + scales[i] * CCA_R2
        assert result.p_mean[i, 2] == pytest.approx(r_total * result.q_mean[i, 2], rel=5e-3)
    assert np.all(result.p_min <= result.p_mean) and np.all(result.p_mean <= result.p_max)
    # a larger peripheral resistance raises the pressure
    assert np.all(np.diff(result.p_mean[:, 0]) > 0)


def test_periodic_sweep_of_networks():
    inflows = [bf.FourierSeries(0.9, q, [0.5 * q], [0.3 * q]) for q in (6e-6, 8e-6)]
    # to an estimated 1 Pa from the periodic state: a capacitor still
    # charging by dp per cycle stores C dp / T of the mean inflow
    result = bf.sweep_periodic([bifurcation_spec(w) for w in inflows], tolerance=1.0,
                               max_cycles=100)
    assert result.failures == 0
    assert np.all(result.periodic_distance < 1.0)
    assert np.all(result.periodic_change <= result.periodic_distance)
    assert "d1/outlet" in result.probe_names and len(result.probe_names) == 9
    k = result.probe_names.index("d1/outlet")
    for i, w in enumerate(inflows):
        # half the mean inflow through each daughter's RCR
        assert result.q_mean[i, k] == pytest.approx(w.mean / 2, rel=1e-3)
        assert result.p_mean[i, k] == pytest.approx((R1 + R2) * result.q_mean[i, k], rel=1e-3)


def test_a_case_of_the_wrong_type_is_refused():
    with pytest.raises(bf.ConfigurationError, match="case 0"):
        bf.sweep_periodic([1.0])


def bifurcation_spec(inflow):
    return bifurcation(inflow, build=False)
