"""Sweeps from Python: results in input order, per-case errors in place,
and the same answers as case-by-case solves."""

import numpy as np
import pytest

import bloodflow1d as bf
from conftest import paper_vessel

Q = 2.29  # cm^3/s


def spec(severity, stretch=1.0, flow=Q, elements=100):
    return bf.SolverSpec(
        paper_vessel(bf, severity, length=6.0 * stretch, scale=stretch),
        model="extended",
        elements=elements,
        degree=1,
        initial=bf.Initial.uniform_flow(flow),
        inlet=bf.Boundary.flow(flow),
        outlet=bf.Boundary.pressure(0.0),
    )


def test_sweep_equals_case_by_case_solves():
    severities = np.linspace(0.2, 0.7, 11)
    cases = [spec(s, stretch=1.0 + 0.1 * (i % 3)) for i, s in enumerate(severities)]
    result = bf.sweep_steady(cases, fractions=[0.0, 0.5, 1.0], threads=2, chunk=4)
    assert len(result) == 11 and result.failures == 0 and result.ok.all()
    assert result.pressure.shape == (11, 3)
    for i, c in enumerate(cases):
        solver = c.build()
        solver.steady()
        p0 = solver.evaluate(0.0)["pressure"]
        assert result.pressure[i, 0] == pytest.approx(p0, rel=1e-8)
        assert result.flow[i, 2] == pytest.approx(Q, rel=1e-8)
        for k, f in enumerate([0.0, 0.5, 1.0]):
            e = solver.evaluate(f * solver.spec.length)
            assert result.area[i, k] == pytest.approx(e["area"], rel=1e-8)
            assert result.velocity[i, k] == pytest.approx(e["velocity"], rel=1e-8)
    # with the pressure fixed at the outlet, the inlet pressure grows with the severity
    same = [i for i in range(11) if i % 3 == 0]
    assert np.all(np.diff(result.pressure[same, 0]) > 0)
    assert np.all(result.iterations > 0)


def test_a_failing_case_is_reported_in_its_place():
    cases = [spec(0.3), spec(0.4, elements=0), spec(0.5)]
    result = bf.sweep_steady(cases)
    assert result.ok.tolist() == [True, False, True]
    assert result.errors[0] is None and result.errors[2] is None
    e = result.errors[1]
    assert isinstance(e, bf.ParameterError) and e.parameter == "elements"
    assert np.isnan(result.pressure[1]).all() and np.isfinite(result.pressure[2]).all()


def test_progress_callable_sees_every_case():
    seen = []
    bf.sweep_steady([spec(s) for s in (0.3, 0.4, 0.5)], threads=1,
                    progress=lambda done, total: seen.append((done, total)))
    assert sorted(seen) == [(1, 3), (2, 3), (3, 3)]


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    result = bf.sweep_steady([spec(0.3), spec(0.5)], fractions=[0.0])
    df = result.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 2
    assert {"pressure_0", "flow_0", "iterations", "ok", "error"} <= set(df.columns)
    solver = spec(0.3).build()
    solver.steady()
    table = solver.sample(11).to_pandas()
    assert list(table.columns) == ["z", "area", "flow", "velocity", "pressure"]
    assert len(table) == 11


def test_a_callable_that_raises_fails_only_its_own_case():
    def bad(t):
        raise ZeroDivisionError("case 1's inflow")

    cases = [spec(0.3), spec(0.4), spec(0.5)]
    cases[1] = bf.SolverSpec(paper_vessel(bf, 0.4), elements=40, degree=1,
                             initial=bf.Initial.uniform_flow(Q), inlet=bf.Boundary.flow(bad),
                             outlet=bf.Boundary.pressure(0.0))
    result = bf.sweep_steady(cases, threads=2, chunk=1)
    assert result.ok.tolist() == [True, False, True]
    assert isinstance(result.errors[1], ZeroDivisionError)
    assert "case 1's inflow" in str(result.errors[1])


def test_conflicting_settings_are_refused():
    with pytest.raises(bf.ConfigurationError, match="elements.*nodes"):
        bf.SolverSpec(paper_vessel(bf, 0.3), elements=10, nodes=[0.0, 3.0, 6.0])
    with pytest.raises(bf.ConfigurationError, match="cfl.*time_step"):
        bf.SolverSpec(paper_vessel(bf, 0.3), cfl=0.4, time_step=1e-5)
    net = bf.Network()
    with pytest.raises(bf.ConfigurationError, match="belong to the network"):
        net.add_vessel("a", bf.SolverSpec(paper_vessel(bf, 0.3), cfl=0.4))
