//! A stenotic vessel at rest ("man at eternal rest"): Q = 0 and a constant
//! pressure, which is a steady state of both models. The plain DG scheme
//! leaves the residual of its projection and starts spurious flows over
//! the stenosis; the well-balanced scheme keeps the state to round-off.
//!
//! ```text
//! cargo run --release --example at_rest -- [--case 23|40|50|steps] [--degree K]
//!     [--elements N] [--steps M] [--scheme plain|well-balanced|well-balanced-moving]
//!     [--model classical|extended|extended-consistent] [--pressure P]
//!     [--pulse] [--out DIR]
//! ```
//!
//! `--case steps` is a vessel of 10 cm whose properties jump inside it
//! (breakpoints): 2 cm at R0 = 0.18 cm, a step down to 0.12 cm for 2 cm, a
//! step up into the 50 % stenosis (6 cm), and the wall three times stiffer
//! from z = 4 to 7 cm (a stent whose far edge lies in the stenosis).
//!
//! The vessel starts from the projection of the state at rest at the
//! pressure P (dyn/cm², default 0), with Q = 0 at the inlet and p = P at
//! the outlet, and takes M steps at CFL 0.5. Prints `key=value` lines:
//! `max_abs_q=` (cm³/s) and `max_rel_q=` (over A0 c0 at the inlet), the
//! largest |Q| at 8 points per element after the steps; `max_rel_dp=`, the
//! largest change of the pressure there over ρ c0²; `max_velocity=`
//! (cm/s); `projection_rel_dp=`, how far the initial state's pressure, as
//! the scheme represents the state, is from P (for the plain scheme the
//! projection error of A(z) over the stenosis; the well-balanced schemes
//! represent a state at rest exactly);
//! `t_end=` (s) and `wall_s=`. Writes `DIR/at_rest.csv` (z, A, Q, U and the
//! change of p1 after the steps; default `out/at_rest`).
//!
//! `--pulse` instead sends a pressure pulse of 1e-5 ρ c0² from z = 1.5 cm
//! over the stenosis at rest (the vessel at rest at P, Q = 0 at the inlet,
//! p = P at the outlet) to t = 2.4 ms with both schemes on the chosen mesh
//! and a well-balanced P4, N = 400 reference; it prints
//! `pulse_error_plain=` and `pulse_error_well_balanced=` (the largest
//! difference from the reference over the amplitude), and writes
//! `DIR/pulse.csv` and `DIR/pulse.svg`.

mod common;

use std::path::{Path, PathBuf};
use std::time::Instant;

use bloodflow1d::physics::wall::Stiffness;
use bloodflow1d::prelude::*;
use common::cli;
use common::{E, H, LENGTH, RHO, RMAX, SIGMA};
use plotters::prelude::*;

type Paper = AnyModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;
/// The vessel with steps: geometry and wall in pieces.
type Pieces = Piecewise<std::sync::Arc<dyn Geometry<f64> + Send + Sync>, f64>;
type Steps = AnyModel<f64, Pieces, SegmentedWall<SqrtAreaWall<f64>, f64>, PowerLawProfile<f64>>;

const HELP: &str = "at_rest: a stenotic vessel at rest, plain versus well-balanced DG

flags:
  --case C          the paper's stenosis: 23, 40 or 50 (default 50), or steps:
                    steps in R0 and in the wall stiffness inside the vessel
  --degree K        polynomial degree (default 1)
  --elements N      elements (default 100, the paper's mesh)
  --steps M         time steps at CFL 0.5 (default 10000)
  --scheme S        plain, well-balanced or well-balanced-moving (default well-balanced)
  --model M         classical, extended or extended-consistent (default extended)
  --pressure P      the pressure at rest in dyn/cm^2 (default 0)
  --pulse           a pressure pulse of 1e-5 over the stenosis at rest, both schemes
                    against a fine reference (writes pulse.csv and pulse.svg)
  --out DIR         output directory (default out/at_rest)
  --help            this text";

struct Options {
    case: String,
    degree: usize,
    elements: usize,
    steps: usize,
    scheme: Scheme,
    model: ModelKind,
    pressure: f64,
    pulse: bool,
    out: PathBuf,
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        case: "50".into(),
        degree: 1,
        elements: 100,
        steps: 10_000,
        scheme: Scheme::WellBalanced,
        model: ModelKind::Extended,
        pressure: 0.0,
        pulse: false,
        out: PathBuf::from("out/at_rest"),
    };
    let mut args = cli::Args::from_env();
    while let Some(a) = args.next_flag() {
        match a.as_str() {
            "--case" => {
                o.case = args.text()?;
                if !["23", "40", "50", "steps"].contains(&o.case.as_str()) {
                    return Err(format!(
                        "--case must be 23, 40, 50 or steps, not `{}`",
                        o.case
                    ));
                }
            }
            "--degree" => o.degree = args.count()?,
            "--elements" => o.elements = args.count()?,
            "--steps" => o.steps = args.count()?,
            "--scheme" => o.scheme = args.parsed()?,
            "--model" => o.model = args.parsed()?,
            "--pressure" => o.pressure = args.number()?,
            "--pulse" => o.pulse = true,
            "--out" => o.out = PathBuf::from(args.text()?),
            "--help" | "-h" => {
                println!("{HELP}");
                std::process::exit(0)
            }
            _ => return Err(args.unknown()),
        }
    }
    cli::output_dir(&o.out)?;
    Ok(o)
}

fn main() {
    cli::main_with(parse, run);
}

/// The paper's stenosis of `--case`.
fn paper_model(o: &Options) -> Result<Paper, Error> {
    let severity = common::case_severity(&o.case).expect("parse checked --case");
    let vessel = Vessel::new(
        PaperStenosis::new(LENGTH, RMAX, severity)?,
        SqrtAreaWall::thin_shell(H, E, SIGMA, RMAX, 0.0)?,
        PowerLawProfile::from_gamma(9.0)?,
        Fluid::new(RHO, 0.04)?,
    )?;
    Ok(o.model.build(vessel))
}

/// The vessel with steps of `--case steps`.
fn steps_model(o: &Options) -> Result<Steps, Error> {
    let artery = SqrtAreaWall::thin_shell(H, E, SIGMA, RMAX, 0.0)?;
    let stiffness = match artery.stiffness() {
        Stiffness::Constant(g) => g,
        _ => unreachable!("the paper's wall has a constant stiffness"),
    };
    let stent = SqrtAreaWall::new(3.0 * stiffness, 0.0)?;
    let pieces: Vec<std::sync::Arc<dyn Geometry<f64> + Send + Sync>> = vec![
        std::sync::Arc::new(Uniform::new(2.0, RMAX)?),
        std::sync::Arc::new(Uniform::new(2.0, 0.12)?),
        std::sync::Arc::new(PaperStenosis::new(LENGTH, RMAX, 0.5)?),
    ];
    let vessel = Vessel::new(
        Piecewise::new(pieces)?,
        SegmentedWall::new(vec![(0.0, artery), (4.0, stent), (7.0, artery)])?,
        PowerLawProfile::from_gamma(9.0)?,
        Fluid::new(RHO, 0.04)?,
    )?;
    Ok(o.model.build(vessel))
}

/// The solver of the vessel at rest at `o.pressure`, started from `initial`.
fn solver<M: Model<f64> + Clone>(
    o: &Options,
    model: &M,
    scheme: Scheme,
    degree: usize,
    elements: usize,
    initial: InitialCondition<f64>,
) -> Result<Solver<f64, M>, Error> {
    SolverBuilder::new(model.clone())
        .elements(elements)
        .degree(degree)
        .scheme(scheme)
        .initial_condition(initial)
        .inlet(BoundaryCondition::flow(0.0))
        .outlet(BoundaryCondition::pressure(o.pressure))
        .build()
}

/// A0 and c0 at the inlet.
fn inlet_scales<M: Model<f64>>(m: &M) -> (f64, f64) {
    let inlet = m.point(0.0);
    let a0 = m.reference_area(&inlet);
    let [_, c0] = m.eigenvalues(&State::new(a0, 0.0), &inlet);
    (a0, c0)
}

fn run(o: &Options) -> Result<(), Error> {
    std::fs::create_dir_all(&o.out)?;
    if o.case == "steps" {
        run_with(o, &steps_model(o)?)
    } else {
        run_with(o, &paper_model(o)?)
    }
}

fn run_with<M: Model<f64> + Clone + Send + Sync + 'static>(
    o: &Options,
    model: &M,
) -> Result<(), Error> {
    if o.pulse {
        return pulse(o, model);
    }
    let mut solver = solver(
        o,
        model,
        o.scheme,
        o.degree,
        o.elements,
        InitialCondition::RestAt(o.pressure),
    )?;
    let points = 8 * o.elements;
    let before = solver.sample(points)?;
    let started = Instant::now();
    solver.advance_steps(o.steps)?;
    let wall = started.elapsed().as_secs_f64();
    let after = solver.sample(points)?;

    let (a0, c0) = inlet_scales(solver.model());
    let (mut q, mut dp, mut velocity, mut projection) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut csv = String::from("z,area,flow,velocity,pressure_change\n");
    for (b, a) in before.iter().zip(&after) {
        q = q.max(a.flow.abs());
        velocity = velocity.max(a.velocity.abs());
        dp = dp.max((a.pressure - b.pressure).abs());
        projection = projection.max((b.pressure - o.pressure).abs());
        csv += &format!(
            "{:.6},{:.12e},{:.6e},{:.6e},{:.6e}\n",
            a.z,
            a.area,
            a.flow,
            a.velocity,
            a.pressure - b.pressure
        );
    }
    std::fs::write(o.out.join("at_rest.csv"), csv)?;
    let pressure_scale = RHO * c0 * c0;
    println!("case={}", o.case);
    println!("model={}", solver.model().name());
    println!("scheme={}", o.scheme.name());
    println!("degree={}", o.degree);
    println!("elements={}", o.elements);
    println!("steps={}", o.steps);
    println!("t_end={:.6e}", solver.time());
    println!("max_abs_q={q:.3e}");
    println!("max_rel_q={:.3e}", q / (a0 * c0));
    println!("max_velocity={velocity:.3e}");
    println!("max_rel_dp={:.3e}", dp / pressure_scale);
    println!("projection_rel_dp={:.3e}", projection / pressure_scale);
    println!("wall_s={wall:.3}");
    Ok(())
}

/// The time the pulse runs to: its right-going half has crossed the throat.
const PULSE_END: f64 = 2.4e-3;
const PULSE_SAMPLES: usize = 601;

/// The pressure perturbation at `PULSE_END` over the same scheme's
/// projected state at rest, in units of the amplitude, at 601 points.
fn pulse_run<M: Model<f64> + Clone + Send + Sync + 'static>(
    o: &Options,
    model: &M,
    scheme: Scheme,
    degree: usize,
    elements: usize,
) -> Result<Vec<f64>, Error> {
    let shape = model.clone();
    let (_, c0) = inlet_scales(&shape);
    let amplitude = 1e-5 * RHO * c0 * c0;
    let p_rest = o.pressure;
    let initial = move |z: f64| {
        let dp = amplitude * (-((z - 1.5) / 0.25f64).powi(2)).exp();
        shape
            .equilibrium(p_rest + dp, 0.0, &shape.point(z))
            .map_or(State::new(f64::NAN, 0.0), |(u, _)| u)
    };
    let rest = solver(
        o,
        model,
        scheme,
        degree,
        elements,
        InitialCondition::RestAt(p_rest),
    )?;
    let mut s = solver(
        o,
        model,
        scheme,
        degree,
        elements,
        InitialCondition::Function(std::sync::Arc::new(initial)),
    )?;
    s.advance_to(PULSE_END)?;
    let length = s.model().length();
    (0..PULSE_SAMPLES)
        .map(|i| {
            let z = length * i as f64 / (PULSE_SAMPLES - 1) as f64;
            Ok((s.evaluate(z)?.pressure - rest.evaluate(z)?.pressure) / amplitude)
        })
        .collect()
}

fn pulse<M: Model<f64> + Clone + Send + Sync + 'static>(
    o: &Options,
    model: &M,
) -> Result<(), Error> {
    let started = Instant::now();
    let reference = pulse_run(o, model, Scheme::WellBalanced, 4, 400)?;
    let plain = pulse_run(o, model, Scheme::Plain, o.degree, o.elements)?;
    let balanced = pulse_run(o, model, Scheme::WellBalanced, o.degree, o.elements)?;
    let error = |a: &[f64]| {
        a.iter()
            .zip(&reference)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let length = model.length();
    let z = |i: usize| length * i as f64 / (PULSE_SAMPLES - 1) as f64;
    let mut csv = String::from("z,reference,plain,well_balanced\n");
    for i in 0..PULSE_SAMPLES {
        csv += &format!(
            "{:.4},{:.6e},{:.6e},{:.6e}\n",
            z(i),
            reference[i],
            plain[i],
            balanced[i]
        );
    }
    std::fs::write(o.out.join("pulse.csv"), csv)?;
    plot_pulse(
        &o.out.join("pulse.svg"),
        o,
        length,
        &[&reference, &plain, &balanced],
    )
    .map_err(|e| Error::Configuration(format!("could not draw pulse.svg: {e}")))?;
    println!("case={}", o.case);
    println!("degree={}", o.degree);
    println!("elements={}", o.elements);
    println!("pulse_error_plain={:.3e}", error(&plain));
    println!("pulse_error_well_balanced={:.3e}", error(&balanced));
    println!("wall_s={:.3}", started.elapsed().as_secs_f64());
    Ok(())
}

fn plot_pulse(
    path: &Path,
    o: &Options,
    length: f64,
    curves: &[&Vec<f64>; 3],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Pressure pulse of 1e-5 over the {} at rest, t = 2.4 ms (P{}, N = {})",
                if o.case == "steps" {
                    "vessel with steps".to_string()
                } else {
                    format!("{} % stenosis", o.case)
                },
                o.degree,
                o.elements
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..length, -0.6..1.1)?;
    chart
        .configure_mesh()
        .x_desc("z [cm]")
        .y_desc("p - p_rest over the amplitude")
        .draw()?;
    let labels = [
        "reference (well-balanced P4, N = 400)",
        "plain (drawn at the frame where it leaves it)",
        "well-balanced",
    ];
    // the reference wide and pale beneath the others
    let styles = [
        RGBColor(150, 150, 150).stroke_width(6),
        RGBColor(200, 30, 30).stroke_width(1),
        RGBColor(20, 110, 200).stroke_width(2),
    ];
    for ((curve, label), style) in curves.iter().zip(labels).zip(styles) {
        let points = curve.iter().enumerate().map(|(i, &v)| {
            (
                length * i as f64 / (PULSE_SAMPLES - 1) as f64,
                v.clamp(-0.6, 1.1),
            )
        });
        chart
            .draw_series(LineSeries::new(points, style))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
