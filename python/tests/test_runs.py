"""Run control from Python: replacing an end between runs, progress lines,
and Ctrl-C stopping a run with the solver's state kept."""

import _thread
import math
import signal
import threading

import pytest

import bloodflow1d as bf
from conftest import OPENBF
from test_periodic import cca_solver


def slow_cca(inflow):
    """The CCA with a ten times larger capacitor (R2 C = 3.3 s): from rest
    it takes many cycles to charge."""
    beta = 4.0 / 3.0 * math.sqrt(math.pi) * 7.0e5 * 3.0e-4
    vessel = bf.Vessel(bf.Geometry.uniform(0.126, 3.0e-3),
                       bf.Wall.from_beta(beta, math.pi * 3.0e-3**2, 10.9e3),
                       bf.PowerLawProfile(2.0), bf.Fluid.with_dynamic_viscosity(1060.0, 4.0e-3))
    return bf.Solver(vessel, model="classical", elements=24, degree=2,
                     inlet=bf.Boundary.flow(inflow),
                     outlet=bf.Boundary.windkessel(2.4875e8, 1.8697e9, 1.7529e-9))


def test_settling_at_the_mean_inflow_cuts_the_cycles():
    # each run ends within an estimated 1 Pa of the periodic state (the
    # capacitor's deficit shrinks by exp(-T / (R2 C)) = 0.72 a cycle)
    table = bf.PeriodicSpline.read(OPENBF / "cca_inlet.dat")
    from_rest = slow_cca(table)
    cold = from_rest.run_periodic(tolerance=1.0, max_cycles=200)
    settled = slow_cca(table.mean)
    settled.steady()
    settled.set_inlet(bf.Boundary.flow(table))
    warm = settled.run_periodic(tolerance=1.0, max_cycles=200)
    assert warm["cycles"] < cold["cycles"], (warm["cycles"], cold["cycles"])
    a, b = from_rest.probes()["outlet"].pressure, settled.probes()["outlet"].pressure
    assert abs(a.mean() - b.mean()) < 10.0  # Pa


def test_the_estimated_distance_does_not_stop_a_slow_outlet_short():
    # the change between cycles, at 1 mmHg, stops this outlet's charging
    # about 2.5 mmHg short of the periodic state; the estimated distance
    # stops within 1 mmHg of it. Truth: the same solver run to 0.1 Pa.
    table = bf.PeriodicSpline.read(OPENBF / "cca_inlet.dat")
    mmhg = 133.322

    def mean_outlet_pressure(**criterion):
        solver = slow_cca(table)
        report = solver.run_periodic(max_cycles=200, **criterion)
        return solver.probes()["outlet"].pressure.mean(), report

    truth, _ = mean_outlet_pressure(tolerance=0.1)
    by_change, change = mean_outlet_pressure(tolerance=mmhg, measure="change")
    by_distance, distance = mean_outlet_pressure(tolerance=mmhg)
    assert change["periodic_change"] < mmhg
    assert truth - by_change > mmhg, (truth, by_change)
    assert abs(truth - by_distance) < mmhg, (truth, by_distance)
    assert distance["periodic_distance"] < mmhg <= change["periodic_distance"]
    assert distance["cycles"] > change["cycles"]
    with pytest.raises(bf.ConfigurationError, match="periodic measure"):
        slow_cca(table).run_periodic(measure="rms")


def test_progress_lines_go_to_stderr(capfd):
    solver = cca_solver(bf.PeriodicSpline.read(OPENBF / "cca_inlet.dat"))
    solver.advance_to(0.01, progress=True)
    err = capfd.readouterr().err
    assert "[advance_to] t = " in err


def test_a_periodic_run_reports_every_cycle(capfd):
    solver = cca_solver(bf.PeriodicSpline.read(OPENBF / "cca_inlet.dat"))
    report = solver.run_periodic(progress=True)
    err = capfd.readouterr().err
    for c in range(2, report["cycles"] + 1):
        assert f", cycle {c}, change " in err, err
    assert ", distance " in err


def test_ctrl_c_stops_a_run_and_keeps_the_state():
    solver = cca_solver(bf.PeriodicSpline.read(OPENBF / "cca_inlet.dat"))
    # Python's own Ctrl-C handler, also where the suite was started with
    # SIGINT ignored (a background job), in which case interrupt_main would
    # do nothing
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(0.3, _thread.interrupt_main)
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            solver.advance_to(1e3)  # far longer than the test waits
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    t = solver.time
    assert 0.0 < t < 1e3
    solver.advance_steps(1)  # still usable
    assert solver.time > t


def test_the_csv_of_samples_has_the_tables_columns(tmp_path):
    s = slow_cca(1.0e-6)
    path = tmp_path / "samples.csv"
    s.write_csv(path, 5)
    header, *rows = path.read_text().splitlines()
    assert header.split(",") == s.sample(5).columns
    assert len(rows) == 5
