"""Networks from Python (built and from openBF files) and the radial field."""

import math

import numpy as np
import pytest

import bloodflow1d as bf
from conftest import OPENBF

R1, R2, C = 6.8e7, 3.1e9, 3.7e-10


def sqrt_wall_vessel(length, radius, young, thickness, gamma=9.0):
    return bf.Vessel(
        bf.Geometry.uniform(length, radius),
        bf.Wall.thin_shell(thickness, young, 0.5, radius),
        bf.PowerLawProfile(gamma),
        bf.Fluid.with_dynamic_viscosity(1060.0, 4e-3),
    )


def bifurcation(inflow, build=True, daughter_gamma=9.0):
    net = bf.Network()
    parent = net.add_vessel("parent", bf.SolverSpec(
        sqrt_wall_vessel(0.086, 7.6e-3, 5e5, 9e-4), model="classical", elements=8,
        inlet=bf.Boundary.flow(inflow)))
    daughters = [
        net.add_vessel(name, bf.SolverSpec(
            sqrt_wall_vessel(0.085, 5.5e-3, 7e5, 6.8e-4, daughter_gamma), model="extended", elements=8,
            outlet=bf.Boundary.windkessel(R1, R2, C)))
        for name in ("d1", "d2")
    ]
    net.join([(parent, "outlet"), (daughters[0], "inlet"), (daughters[1], "inlet")])
    return net.build() if build else net


def test_built_bifurcation_steady_state_is_the_windkessel_law():
    q = 1e-5
    solver = bifurcation(q)
    assert solver.vessel_names == ["parent", "d1", "d2"]
    solver.steady()
    for name in ("d1", "d2"):
        out = solver.evaluate(name, 0.085)
        # symmetric daughters carry half the inflow; a steady RCR has p = Q (R1 + R2)
        assert out["flow"] == pytest.approx(q / 2, rel=1e-8)
        assert out["pressure"] == pytest.approx(q / 2 * (R1 + R2), rel=1e-6)


def test_unknown_vessel_and_bad_topology_raise():
    solver = bifurcation(1e-5)
    with pytest.raises(bf.ConfigurationError, match="no vessel `d3`"):
        solver.evaluate("d3", 0.0)
    net = bf.Network()
    net.add_vessel("a", bf.SolverSpec(sqrt_wall_vessel(0.1, 5e-3, 5e5, 5e-4), elements=4,
                                      inlet=bf.Boundary.flow(1e-6)))
    with pytest.raises(bf.BloodflowError):
        net.build()  # the outlet has neither a condition nor a junction


def test_openbf_bifurcation_to_the_periodic_state():
    solver = bf.NetworkSolver.from_openbf(OPENBF / "ibif.yaml", from_steady=True)
    assert solver.warnings == []
    report = solver.run_periodic()
    assert report["periodic_distance"] < 133.322 and report["cycles"] <= 10
    assert report["periodic_change"] <= report["periodic_distance"]
    probes = solver.probes()
    assert {"parent/inlet", "d1/mid", "d2/outlet"} <= set(probes)
    p = probes["d1/outlet"].pressure
    assert 5e3 < p.min() < p.max() < 2e4  # Pa


def test_radial_field_of_a_uniform_vessel_has_the_power_law_profile():
    gamma = 9.0
    vessel = bf.Vessel(bf.Geometry.uniform(6.0, 0.18), bf.Wall.thin_shell(0.06, 5.02e6, 0.5, 0.18),
                       bf.PowerLawProfile(gamma), bf.Fluid(1.055, 0.04))
    solver = bf.Solver(vessel, model="extended", elements=20, degree=2,
                       initial=bf.Initial.uniform_flow(2.0),
                       inlet=bf.Boundary.flow(2.0), outlet=bf.Boundary.pressure(0.0))
    solver.steady()
    field = solver.radial_field(nz=7, nr=11)
    assert field.axial.shape == (7, 11) and field.r.shape == (7, 11)
    assert field.gaps == []
    for i in range(7):
        s = solver.evaluate(float(field.z[i]))
        radius = math.sqrt(s["area"] / math.pi)
        r = field.r[i]
        expected = s["velocity"] * (gamma + 2) / gamma * (1 - (r / radius) ** gamma)
        np.testing.assert_allclose(field.axial[i], expected, rtol=0, atol=1e-10 * s["velocity"])
    # the pressure falls along the compliant vessel, so it narrows and the
    # flow accelerates: continuity turns the flow inward (u_r <= 0), with
    # u_r = 0 on the axis and at the wall (no slip on a steady wall)
    scale = np.abs(field.axial).max()
    assert np.abs(field.radial[:, 0]).max() < 1e-12 * scale
    assert np.abs(field.radial[:, -1]).max() < 1e-12 * scale
    assert (field.radial <= 1e-12 * scale).all() and field.radial.min() < 0


def test_one_driver_for_both_kinds():
    """Solver and NetworkSolver share Simulation's runs and state; a network
    gets what one vessel has: the state vector, the ends' unknowns, replaced
    ends and the radial field of any of its vessels."""
    q = 1e-5
    net = bifurcation(q, daughter_gamma=2.0)
    assert isinstance(net, bf.Simulation) and isinstance(
        bf.Solver(sqrt_wall_vessel(0.1, 5e-3, 5e5, 5e-4), elements=4,
                  inlet=bf.Boundary.flow(1e-6), outlet=bf.Boundary.pressure(0.0)),
        bf.Simulation)
    newton = bifurcation(q, daughter_gamma=2.0)
    newton.steady()
    u = newton.state_vector()
    assert u.shape == net.state_vector().shape
    net.set_state_vector(u)
    # the steady unknowns replaced; the flux integrals kept (zero in both:
    # neither has advanced in time)
    np.testing.assert_array_equal(net.state_vector(), u)
    # a steady RCR outlet: the capacitor at Q (R2) above the venous pressure 0
    assert newton.auxiliary("d1", "outlet", "capacitor_pressure") == pytest.approx(
        q / 2 * R2, rel=1e-6)
    newton.set_boundary("d2", "outlet", bf.Boundary.pressure(0.0))
    assert newton.auxiliary("d2", "outlet", "capacitor_pressure") is None
    field = newton.radial_field("d1", nz=5, nr=9)
    assert field.axial.shape == (5, 9) and field.gaps == []
    for i in range(5):
        s = newton.evaluate("d1", float(field.z[i]))
        # gamma 2 in the daughters (9 in the parent): the axis velocity is
        # (gamma + 2)/gamma = 2 times the mean
        assert field.axial[i, 0] == pytest.approx(2.0 * s["velocity"], rel=1e-10)
        assert field.radial[i, 0] == 0.0
    with pytest.raises(bf.ConfigurationError, match="no vessel `d3`"):
        newton.radial_field("d3")
