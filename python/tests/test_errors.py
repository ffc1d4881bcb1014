"""Errors raise Python exceptions of their kind that carry the Rust error's
fields."""

import pytest

import bloodflow1d as bf
from conftest import LENGTH, OPENBF, PEAK_VELOCITY, paper_vessel


def paper_solver(**kw):
    kw.setdefault("inlet", bf.Boundary.poiseuille_peak_velocity(PEAK_VELOCITY))
    kw.setdefault("outlet", bf.Boundary.pressure(0.0))
    return bf.Solver(paper_vessel(bf, 0.5), **kw)


def test_parameter_error_names_parameter_value_and_range():
    with pytest.raises(bf.ParameterError) as info:
        bf.Geometry.paper_stenosis(6.0, 0.18, 1.5)
    e = info.value
    assert isinstance(e, bf.BloodflowError)
    assert e.kind == "Parameter"
    assert e.parameter == "severity" and e.value == 1.5
    assert "(0, 1)" in e.expected
    assert e.fields == {"parameter": "severity", "value": 1.5, "expected": e.expected}


def test_builder_refuses_a_degree_out_of_range():
    with pytest.raises(bf.ParameterError) as info:
        paper_solver(degree=9)
    assert info.value.parameter == "degree" and info.value.value == 9.0


def test_unknown_names_are_configuration_errors():
    with pytest.raises(bf.ConfigurationError) as info:
        paper_solver(model="classic")
    assert "classic" in str(info.value) and "extended" in str(info.value)
    with pytest.raises(bf.ConfigurationError):
        paper_solver(time_stepper="rk45")


def test_non_physical_state_carries_time_position_and_state():
    # a fixed time step 100 times the stable one: the run blows up
    solver = paper_solver(elements=40, degree=1, time_step=2e-3)
    with pytest.raises(bf.NonPhysicalStateError) as info:
        solver.advance_steps(200)
    e = info.value
    assert e.kind == "NonPhysicalState"
    assert 0.0 < e.t <= 200 * 2e-3
    assert 0.0 <= e.z <= LENGTH
    assert set(e.fields) == {"t", "z", "area", "flow"}
    assert not (e.area > 0.0 and abs(e.flow) < float("inf"))


def test_newton_not_converged_carries_its_history():
    solver = paper_solver(elements=40, degree=1)
    with pytest.raises(bf.NotConvergedError) as info:
        solver.steady(max_iterations=2)
    e = info.value
    assert e.kind == "SteadyNewtonNotConverged"
    assert e.iterations == 2 and len(e.history) == 3
    assert e.residual > e.target


def test_misspelled_openbf_key_names_key_and_line(tmp_path):
    text = (OPENBF / "ibif.yaml").read_text().replace("gamma_profile: 9", "gamma profile: 9", 1)
    model = tmp_path / "ibif.yaml"
    model.write_text(text)
    (tmp_path / "ibif_inlet.dat").write_text((OPENBF / "ibif_inlet.dat").read_text())
    with pytest.raises(bf.InvalidInputError) as info:
        bf.NetworkSolver.from_openbf(model)
    e = info.value
    line = 1 + text.splitlines().index("    gamma profile: 9")
    assert e.line == line and e.path.endswith("ibif.yaml")
    assert "gamma profile" in e.reason and "gamma_profile" in e.reason
    lenient = bf.NetworkSolver.from_openbf(model, lenient=True)
    assert any("gamma profile" in w for w in lenient.warnings)


def test_a_callable_that_raises_raises_its_own_exception():
    def inflow(t):
        if t > 1e-3:
            raise ZeroDivisionError("from the inflow")
        return 2.0

    solver = paper_solver(
        elements=40, degree=1, inlet=bf.Boundary.flow(inflow), initial=bf.Initial.uniform_flow(2.0)
    )
    with pytest.raises(ZeroDivisionError, match="from the inflow"):
        solver.advance_to(0.01)
    # the solver keeps a usable state from before the failure
    assert solver.time <= 1e-3 + 1e-12


def test_a_callable_that_uses_its_own_solver_raises_instead_of_deadlocking():
    holder = {}

    def inflow(t):
        return 2.0 + 0.0 * holder["solver"].time  # the solver is running: refused

    solver = paper_solver(
        elements=40, degree=1, inlet=bf.Boundary.flow(inflow), initial=bf.Initial.uniform_flow(2.0)
    )
    holder["solver"] = solver
    with pytest.raises(bf.ConfigurationError, match="busy"):
        solver.advance_steps(1)


def test_probe_names_are_unique():
    solver = paper_solver(elements=20, degree=1)
    solver.add_probe("throat", 2.45)
    with pytest.raises(bf.ConfigurationError, match="throat"):
        solver.add_probe("throat", 3.0)
    with pytest.raises(bf.ParameterError) as info:
        solver.add_probe("outside", 7.0)
    assert info.value.parameter == "z" and info.value.value == 7.0


def test_an_error_in_a_vessel_of_a_network_names_it_and_its_index():
    from test_network_radial import sqrt_wall_vessel

    net = bf.Network()
    a = net.add_vessel("a", bf.SolverSpec(sqrt_wall_vessel(0.1, 5e-3, 5e5, 5e-4), elements=4,
                                          inlet=bf.Boundary.flow(1e-6)))
    b = net.add_vessel("b", bf.SolverSpec(sqrt_wall_vessel(0.1, 5e-3, 5e5, 5e-4), elements=4,
                                          degree=99, outlet=bf.Boundary.pressure(0.0)))
    net.join([(a, "outlet"), (b, "inlet")])
    with pytest.raises(bf.ParameterError) as e:
        net.build()
    assert (e.value.vessel, e.value.vessel_index, e.value.parameter) == ("b", b, "degree")


def test_a_mesh_beyond_the_limits_is_refused_before_allocating():
    with pytest.raises(bf.ConfigurationError) as info:
        paper_solver(elements=99_999_999_999)
    e = info.value
    assert e.kind == "TooManyElements"
    assert e.fields["elements"] == 99_999_999_999.0 and e.fields["limit"] == 1_000_000


def test_newton_refuses_a_state_swamped_by_rounding():
    # the paper's 50 % case on 10 P1 elements: once `Ok` with p(0) = 142,766
    solver = paper_solver(elements=10, degree=1)
    with pytest.raises(bf.NotConvergedError) as info:
        solver.steady()
    assert info.value.kind == "SteadyStateUntrusted"
    assert info.value.fields["rounding_units"] > 1e12
