"""The paper's three stenosis cases from Python against the Rust example's
summary.csv (`cargo run --release --example paper_stenosis -- --model both`):
the same model, mesh, degree and Newton tolerance give the same numbers."""

import pytest

import bloodflow1d as bf
from conftest import CASES, PEAK_VELOCITY, paper_vessel, rust_csv


@pytest.fixture(scope="module")
def summary(rust_out):
    rows = rust_csv(rust_out / "paper_stenosis", "paper_stenosis", "summary.csv", "--model", "both")
    return {(r["model"], r["case"]): r for r in rows}


@pytest.mark.parametrize("model", ["classical", "extended"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_paper_case_equals_rust_example(summary, model, case):
    row = summary[(model, case)]
    # the example's defaults: P5 on 100 elements, Newton to 1e-8
    assert int(row["elements"]) == 100 and int(row["degree"]) == 5
    solver = bf.Solver(
        paper_vessel(bf, CASES[case]),
        model=model,
        elements=100,
        degree=5,
        inlet=bf.Boundary.poiseuille_peak_velocity(PEAK_VELOCITY),
        outlet=bf.Boundary.pressure(0.0),
    )
    solver.steady(tolerance=1e-8)
    s = solver.sample(601)
    k = int(s.velocity.argmax())
    ours = {
        "p0": s.pressure[0],
        "max_U": s.velocity[k],
        "z_max_U": s.z[k],
        "pressure_drop": s.pressure[0] - s.pressure[-1],
    }
    for key, value in ours.items():
        expected = float(row[key])
        assert value == pytest.approx(expected, rel=1e-12, abs=0.0), key
