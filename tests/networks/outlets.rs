//! Outlet models and stateful ends: the Windkessel's capacitor pressure is
//! integrated by the Runge–Kutta stages at the scheme's order (against the
//! exact RC solution, and in the coupled vessel), the steady Newton solver
//! solves for it, outlets can be replaced between runs, and the reflection
//! coefficient reflects linear waves as it says.

use bloodflow1d::numerics::ends::{EndCondition, EndContext, EndValue};
use bloodflow1d::numerics::time::{NoHook, SemiDiscretization, TimeLoop, TimeStep};
use bloodflow1d::prelude::*;

type Model1 = ClassicalModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn model(friction: bool) -> Model1 {
    let nu = if friction { 0.035 } else { 0.0 };
    ClassicalModel::new(
        Vessel::new(
            Uniform::new(10.0, 0.5).unwrap(),
            SqrtAreaWall::new(2.0e5, 0.0).unwrap(),
            PowerLawProfile::poiseuille(),
            Fluid::new(1.06, nu).unwrap(),
        )
        .unwrap(),
    )
}

/// The Windkessel alone, driven by a prescribed outflow through the public
/// end-condition trait, as one ODE system for the time integrator.
struct PrescribedOutflow {
    model: Model1,
    windkessel: ThreeElementWindkessel<f64>,
}

const Q0: f64 = 5.0;
const Q1: f64 = 3.0;
const OMEGA: f64 = 7.0;

fn outflow(t: f64) -> f64 {
    Q0 + Q1 * (OMEGA * t).sin()
}

impl SemiDiscretization<f64> for PrescribedOutflow {
    fn len(&self) -> usize {
        1
    }
    fn rhs(
        &mut self,
        t: f64,
        u: &[f64],
        du: &mut [f64],
    ) -> Result<f64, bloodflow1d::error::NumericsError> {
        let point = self.model.point(10.0);
        let a0 = self.model.reference_area(&point);
        let state = State::new(a0, outflow(t));
        let end = EndContext {
            side: Side::Right,
            t,
            z: 10.0,
            interior: state,
            point: &point,
        };
        let value = EndValue {
            flux: self.model.flux(&state, &point),
            exterior: state,
            speed: 1.0,
        };
        self.windkessel
            .auxiliary_rate(&self.model, &end, u, &value, du)?;
        Ok(1.0)
    }
    fn stable_time_step(&self, cfl: f64, _: f64) -> f64 {
        cfl
    }
}

#[test]
fn capacitor_pressure_converges_at_third_order_against_the_exact_rc_solution() {
    let (r1, r2, c, pv, p0) = (50.0, 400.0, 2.5e-3, 10.0, 100.0);
    let tau = r2 * c;
    let exact = |t: f64| {
        let w = OMEGA;
        let y = tau / (1.0 + w * w * tau * tau)
            * ((w * t).sin() - w * tau * (w * t).cos() + w * tau * (-t / tau).exp());
        pv + (p0 - pv) * (-t / tau).exp() + r2 * Q0 * (1.0 - (-t / tau).exp()) + Q1 / c * y
    };
    let t_end = 1.0;
    let error = |n: usize| {
        let mut sd = PrescribedOutflow {
            model: model(false),
            windkessel: ThreeElementWindkessel::new(r1, r2, c, pv).unwrap(),
        };
        let mut clock = TimeLoop::new(SspRk3.into(), 1, TimeStep::Fixed(t_end / n as f64));
        let mut u = [p0];
        for _ in 0..n {
            clock.step(&mut sd, &mut u, None, &mut NoHook).unwrap();
        }
        (u[0] - exact(t_end)).abs()
    };
    let (e1, e2) = (error(100), error(200));
    let order = (e1 / e2).log2();
    eprintln!("RC: errors {e1:.3e}, {e2:.3e}, order {order:.3}");
    assert!(order >= 2.8, "order {order}");
}

fn windkessel_solver(dt: f64) -> Solver<f64, Model1> {
    SolverBuilder::new(model(true))
        .elements(8)
        .degree(2)
        .fixed_time_step(dt)
        .inlet(BoundaryCondition::flow(|t: f64| {
            5.0 + 3.0 * (7.0 * t).sin()
        }))
        .outlet(ThreeElementWindkessel::new(100.0, 2000.0, 2.0e-4, 0.0).unwrap())
        .build()
        .unwrap()
}

#[test]
fn capacitor_pressure_in_the_coupled_vessel_converges_at_the_stepper_order() {
    let t_end = 0.2;
    let pc = |n: usize| {
        let mut s = windkessel_solver(t_end / n as f64);
        s.advance_to(t_end).unwrap();
        s.auxiliary(Side::Right, "capacitor_pressure").unwrap()
    };
    // dt well below the CFL limit (about 1.7e-4 here)
    let reference = pc(16_000);
    let (e1, e2) = ((pc(2_000) - reference).abs(), (pc(4_000) - reference).abs());
    let order = (e1 / e2).log2();
    eprintln!("coupled: errors {e1:.3e}, {e2:.3e}, order {order:.3}");
    assert!(order >= 2.8, "order {order}");
}

#[test]
fn steady_newton_solves_for_the_capacitor_pressure() {
    let (r1, r2, pv) = (100.0, 2000.0, 50.0);
    let q = 5.0;
    let build = || {
        SolverBuilder::new(model(true))
            .elements(10)
            .degree(2)
            .inlet(BoundaryCondition::flow(q))
            .outlet(ThreeElementWindkessel::new(r1, r2, 2.0e-4, pv).unwrap())
            .build()
            .unwrap()
    };
    let mut newton = build();
    let report = SteadySolver::with_tolerance(1e-12)
        .unwrap()
        .solve(&mut newton)
        .unwrap();
    let end = newton.end_sample(Side::Right).unwrap();
    let expected = q * (r1 + r2) + pv;
    eprintln!(
        "Newton: {} iterations, residual {:.2e}; p_out {:.12e}, Q (R1 + R2) + p_v {expected:.12e}, Q_out {:.12e}",
        report.iterations, report.residual, end.pressure, end.flow
    );
    assert!((end.pressure / expected - 1.0).abs() < 1e-10);
    assert!((end.flow / q - 1.0).abs() < 1e-10);
    let pc = newton.auxiliary(Side::Right, "capacitor_pressure").unwrap();
    assert!((pc / (pv + r2 * q) - 1.0).abs() < 1e-10);

    let mut march = build();
    march
        .run_to_steady(SteadyCriterion::default().tolerance(1e-9).max_time(50.0))
        .unwrap();
    let (a, b) = (newton.coefficients(), march.coefficients());
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let pc_march = march.auxiliary(Side::Right, "capacitor_pressure").unwrap();
    eprintln!(
        "Newton vs march: {:.2e} relative; p_C {pc:.10e} vs {pc_march:.10e}",
        worst / scale
    );
    assert!(worst <= 1e-6 * scale);
    assert!((pc - pc_march).abs() <= 1e-6 * pc);
}

#[test]
fn an_outlet_can_be_replaced_between_runs() {
    let mut s = windkessel_solver(1e-4);
    s.advance_to(0.05).unwrap();
    let volume_in = s.boundary_flux_integrals().0[0];
    let coefficients = s.coefficients().to_vec();
    s.set_outlet(Resistance::new(2100.0, 0.0).unwrap()).unwrap();
    assert!(s.auxiliary(Side::Right, "capacitor_pressure").is_none());
    assert_eq!(s.coefficients(), &coefficients[..]);
    assert_eq!(s.boundary_flux_integrals().0[0], volume_in);
    s.advance_to(0.1).unwrap();
    s.set_outlet(ThreeElementWindkessel::new(100.0, 2000.0, 2.0e-4, 0.0).unwrap())
        .unwrap();
    let pc = s.auxiliary(Side::Right, "capacitor_pressure").unwrap();
    // it starts in balance with the vessel: p_C = p - R1 Q of the interior
    // trace at the outlet (independent of the state it then imposes)
    let trace = s.evaluate(10.0).unwrap();
    assert!((trace.pressure - 100.0 * trace.flow - pc).abs() < 1e-9 * pc.abs());
    s.advance_to(0.15).unwrap();
    assert!(s.advance_to(0.1).is_err(), "advancing backwards must fail");
}

/// A small pressure pulse reflects from an outlet of reflection coefficient
/// Rt with the amplitude Rt times the incident one (linear theory).
#[test]
fn reflection_coefficient_reflects_linear_waves() {
    for rt in [-0.5, 0.0, 0.5] {
        let m = model(false);
        let p = m.point(0.0);
        let a0 = m.reference_area(&p);
        let c0 = (a0 * m.pressure_gradient(&State::new(a0, 0.0), &p)[0] / m.density()).sqrt();
        let amplitude = 1e-4 * a0 * c0; // Q of the pulse
        let width = 0.004;
        let mut s = SolverBuilder::new(m)
            .elements(200)
            .degree(2)
            .inlet(BoundaryCondition::flow(move |t: f64| {
                amplitude * (-((t - 0.1) / width).powi(2)).exp()
            }))
            .outlet(BoundaryCondition::reflection(rt).unwrap())
            .build()
            .unwrap();
        s.add_probe("quarter", 2.5, 1).unwrap();
        // incident pulse passes z = 2.5 at 0.1 + 2.5/c0, the reflection at 0.1 + 17.5/c0,
        // its re-reflection from the inlet at 0.1 + 22.5/c0
        s.advance_to(0.1 + 21.0 / c0).unwrap();
        let probe = &s.probes()[0];
        let split = 0.1 + 10.0 / c0;
        let extreme = |late: bool| {
            probe
                .t
                .iter()
                .zip(&probe.pressure)
                .filter(|(t, _)| (**t > split) == late)
                .map(|(_, &p)| p)
                .fold(0.0f64, |m, p| if p.abs() > m.abs() { p } else { m })
        };
        let (incident, reflected) = (extreme(false), extreme(true));
        let observed = reflected / incident;
        eprintln!("Rt = {rt}: reflected/incident = {observed:.4}");
        assert!((observed - rt).abs() < 0.02, "Rt {rt}: observed {observed}");
    }
}

#[test]
fn inflow_tables_are_read_and_interpolated_periodically() {
    let table = PeriodicSpline::<f64>::read("tests/data/openbf/cca_inlet.dat").unwrap();
    assert!((table.period() - 1.1).abs() < 1e-12);
    let t = table.times().to_vec();
    let v = table.values().to_vec();
    for (&ti, &vi) in t.iter().zip(&v) {
        assert!((table.at(ti + 3.0 * table.period()) - vi).abs() < 1e-12 * vi.abs().max(1e-9));
    }
    // the trapezoid mean of the samples agrees with the spline's exact mean
    let trapezoid: f64 = t
        .windows(2)
        .zip(v.windows(2))
        .map(|(t, v)| 0.5 * (v[0] + v[1]) * (t[1] - t[0]))
        .sum::<f64>()
        / table.period();
    assert!((table.mean() / trapezoid - 1.0).abs() < 1e-3);
    let missing = PeriodicSpline::<f64>::read("tests/data/openbf/no_such_file.dat");
    // the error names the file
    match missing {
        Err(Error::InvalidInput { path, line: 0, .. }) => {
            assert!(path.ends_with("no_such_file.dat"))
        }
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn steady_newton_with_a_resistance_satisfies_its_relation() {
    let (r, p_out, q) = (2100.0, 30.0, 5.0);
    let mut s = SolverBuilder::new(model(true))
        .elements(10)
        .degree(2)
        .inlet(BoundaryCondition::flow(q))
        .outlet(Resistance::new(r, p_out).unwrap())
        .build()
        .unwrap();
    SteadySolver::with_tolerance(1e-12)
        .unwrap()
        .solve(&mut s)
        .unwrap();
    let end = s.end_sample(Side::Right).unwrap();
    assert!((end.flow / q - 1.0).abs() < 1e-10);
    assert!((end.pressure / (p_out + r * q) - 1.0).abs() < 1e-10);
}

#[test]
fn probes_record_every_nth_step_and_write_csv() {
    let mut s = windkessel_solver(1e-4);
    s.add_probe("mid", 5.0, 3).unwrap();
    s.advance_steps(30).unwrap();
    let series = &s.probes()[0];
    // the initial sample, then steps 3, 6, ..., 30
    assert_eq!(series.t.len(), 11);
    assert!((series.t[10] - 30.0e-4).abs() < 1e-15);
    let here = s.evaluate(5.0).unwrap();
    assert_eq!(series.pressure[10], here.pressure);
    assert_eq!(series.flow[10], here.flow);
    let path = std::env::temp_dir().join("bloodflow1d-test-probe.csv");
    series.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("t,pressure,flow,area,velocity\n"));
    assert_eq!(text.lines().count(), 12);
    // the samples' CSV names its columns as the Python tables do
    let path = std::env::temp_dir().join("bloodflow1d-test-samples.csv");
    s.write_csv(&path, 5).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with("z,area,flow,velocity,pressure\n"),
        "{text}"
    );
    assert_eq!(text.lines().count(), 6);
    assert!(s.add_probe("outside", 10.5, 1).is_err());
    assert!(s.add_probe("never", 1.0, 0).is_err());
}
