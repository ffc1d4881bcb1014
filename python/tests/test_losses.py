"""Stenosis pressure losses from Python (loss= of Solver, SolverSpec and a
network's vessel) against the Young-Tsai correlation itself."""

import math

import pytest

import bloodflow1d as bf

# svOneDSolver's tube_stenosis_r (CGS): area 10 -> 5 over 10 cm, Q = 100
# cm^3/s, mu = 0.04 P, rho = 1.06 g/cm^3; the correlation's steady drop
# Kv mu U/D0 + (Kt rho/2)(A0/A1 - 1)^2 U^2 with U = Q/A0 = 10 cm/s:
AREA, THROAT_AREA, LENGTH, FLOW, RHO, MU = 10.0, 5.0, 10.0, 100.0, 1.06, 0.04


def young_tsai_drop():
    d0 = math.sqrt(4.0 * AREA / math.pi)
    d1 = math.sqrt(4.0 * THROAT_AREA / math.pi)
    la = 0.83 * LENGTH + 1.64 * d1
    kv = 32.0 * la / d0 * (AREA / THROAT_AREA) ** 2
    u = FLOW / AREA
    return kv * MU * u / d0 + 1.52 * RHO / 2.0 * (AREA / THROAT_AREA - 1.0) ** 2 * u * u


def stiff_tube():
    # so stiff (c about 120 m/s) that the area, hence U, is constant to 1e-6
    radius = math.sqrt(AREA / math.pi)
    return bf.Vessel(bf.Geometry.uniform(LENGTH, radius), bf.Wall.from_beta(1e9, AREA),
                     bf.PowerLawProfile(2.0), bf.Fluid.with_dynamic_viscosity(RHO, MU))


def lesion(**kw):
    d0 = math.sqrt(4.0 * AREA / math.pi)
    d1 = math.sqrt(4.0 * THROAT_AREA / math.pi)
    return bf.Loss.young_tsai(d0, d1, LENGTH, **kw)


def spec(**kw):
    return dict(model="classical", elements=10, degree=2, **kw)


def test_the_young_tsai_loss_over_a_tube_is_the_correlations_drop():
    assert young_tsai_drop() == pytest.approx(130.5759137, rel=1e-9)
    s = bf.Solver(stiff_tube(), loss=lesion(), inlet=bf.Boundary.flow(FLOW),
                  outlet=bf.Boundary.pressure(0.0), **spec())
    s.steady()
    # the loss replaces the wall friction: the whole drop is the lesion's
    assert s.evaluate(0.0)["pressure"] == pytest.approx(young_tsai_drop(), rel=1e-5)
    assert s.spec.loss.name == "young-tsai"


def test_a_network_vessel_carries_its_loss():
    net = bf.Network()
    a = net.add_vessel("a", bf.SolverSpec(stiff_tube(), inlet=bf.Boundary.flow(FLOW), **spec()))
    b = net.add_vessel("b", bf.SolverSpec(stiff_tube(), loss=lesion(keep_wall_friction=True),
                                          outlet=bf.Boundary.pressure(0.0), **spec()))
    net.join([(a, "outlet"), (b, "inlet")])
    solver = net.build()
    solver.steady()
    drop = lambda v: solver.evaluate(v, 0.0)["pressure"] - solver.evaluate(v, LENGTH)["pressure"]
    # b keeps the friction of a (Poiseuille: 8 pi mu L Q / A^2) and adds the lesion's
    friction = 8.0 * math.pi * MU * LENGTH * FLOW / AREA**2
    assert drop(a) == pytest.approx(friction, rel=1e-4)
    assert drop(b) == pytest.approx(friction + young_tsai_drop(), rel=1e-4)


def test_a_loss_over_part_of_the_vessel_and_the_refusals():
    s = bf.Solver(stiff_tube(), loss=lesion(z0=2.0, z1=4.0), inlet=bf.Boundary.flow(FLOW),
                  outlet=bf.Boundary.pressure(0.0), **spec())
    s.steady()
    friction = 8.0 * math.pi * MU * LENGTH * FLOW / AREA**2
    # friction outside [2, 4] (8 of 10 cm), the lesion inside
    expected = 0.8 * friction + young_tsai_drop()
    assert s.evaluate(0.0)["pressure"] == pytest.approx(expected, rel=1e-4)
    with pytest.raises(bf.ConfigurationError, match="z0 and z1"):
        lesion(z0=2.0)
    with pytest.raises(bf.ParameterError) as e:
        bf.Loss.expansion(-1.0)
    assert e.value.parameter == "coefficient"
    with pytest.raises(bf.ParameterError):
        bf.Solver(stiff_tube(), loss=lesion(z0=2.0, z1=40.0), inlet=bf.Boundary.flow(FLOW),
                  outlet=bf.Boundary.pressure(0.0), **spec())


def test_the_expansion_loss_raises_the_drop_of_the_papers_stenosis():
    vessel = bf.Vessel(bf.Geometry.paper_stenosis(6.0, 0.18, 0.5),
                       bf.Wall.thin_shell(0.06, 5.02e6, 0.5, 0.18),
                       bf.PowerLawProfile(gamma=9.0), bf.Fluid(1.055, 0.04))
    drops = []
    for loss in (None, bf.Loss.expansion()):
        s = bf.Solver(vessel, model="extended", elements=100, degree=2, loss=loss,
                      inlet=bf.Boundary.poiseuille_peak_velocity(45.0),
                      outlet=bf.Boundary.pressure(0.0))
        s.steady()
        drops.append(s.evaluate(0.0)["pressure"])
    # the throat's jet (U_t about 4 U) loses K (rho/2)(U_t - U_d)^2 more
    assert drops[1] > 1.2 * drops[0]
