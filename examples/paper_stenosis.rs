//! Reproduces section 4 of Canic et al.: steady flow through the paper's
//! 23 %, 40 % and 50 % stenoses with the classical and the extended 1D
//! models (and, for the paper's "established" curve, a user-defined variant
//! that drops the geometric source term).
//!
//! ```text
//! cargo run --release --example paper_stenosis -- [--case 23|40|50 | --severity S]
//!     [--model classical|extended|established|both|all] [--gamma G] [--nu NU]
//!     [--elements N] [--degree K] [--tolerance TOL] [--out DIR] [--quick]
//! ```
//!
//! Writes `DIR/<model>_<case>.csv` (z,A,Q,U,p at 601 points, CGS),
//! `DIR/summary.csv`, and `DIR/velocity_<case>.svg`, `DIR/pressure_<case>.svg`.

use std::path::{Path, PathBuf};
use std::time::Duration;

use bloodflow1d::prelude::*;
use bloodflow1d::solver::{ProgressPrinter, write_samples_csv};
use nalgebra::Matrix2;
use plotters::prelude::*;

const RHO: f64 = 1.055;
const LENGTH: f64 = 6.0;
const RMAX: f64 = 0.18;
const H: f64 = 0.06;
const E: f64 = 5.02e6;
const SIGMA: f64 = 0.5;
const PEAK_VELOCITY: f64 = 45.0;
const SAMPLES: usize = 601;

type PaperVessel = Vessel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// The paper's "established 1D" curve: the classical model with R0(z) in the
/// flux but *without* the geometric source (G/ρ) A ∂z√A0 (SPEC section 7).
/// This is not the classical model; it is defined here to show that a user
/// can plug a model of their own into the generic solver.
struct Established {
    inner: ClassicalModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>,
    friction: f64,
}

impl BalanceLaw<f64> for Established {
    type Point = <ClassicalModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>> as BalanceLaw<f64>>::Point;
    fn point(&self, z: f64) -> Self::Point {
        self.inner.point(z)
    }
    fn length(&self) -> f64 {
        self.inner.length()
    }
    fn flux(&self, u: &State<f64>, p: &Self::Point) -> State<f64> {
        self.inner.flux(u, p)
    }
    fn flux_jacobian(&self, u: &State<f64>, p: &Self::Point) -> Matrix2<f64> {
        self.inner.flux_jacobian(u, p)
    }
    fn source(&self, u: &State<f64>, _du: &State<f64>, _p: &Self::Point) -> State<f64> {
        State::new(0.0, -self.friction * u[1] / u[0])
    }
    fn eigenvalues(&self, u: &State<f64>, p: &Self::Point) -> [f64; 2] {
        self.inner.eigenvalues(u, p)
    }
    fn is_admissible(&self, u: &State<f64>, p: &Self::Point) -> bool {
        self.inner.is_admissible(u, p)
    }
}

impl Model<f64> for Established {
    fn name(&self) -> &str {
        "established"
    }
    fn pressure(&self, u: &State<f64>, p: &Self::Point) -> f64 {
        self.inner.pressure(u, p)
    }
    fn pressure_gradient(&self, u: &State<f64>, p: &Self::Point) -> [f64; 2] {
        self.inner.pressure_gradient(u, p)
    }
    fn reference_area(&self, p: &Self::Point) -> f64 {
        self.inner.reference_area(p)
    }
    fn reference_radius(&self, p: &Self::Point) -> f64 {
        self.inner.reference_radius(p)
    }
    fn density(&self) -> f64 {
        self.inner.density()
    }
}

#[derive(Clone, Debug)]
struct Options {
    cases: Vec<(String, f64)>,
    models: Vec<String>,
    gamma: f64,
    nu: f64,
    elements: usize,
    degree: usize,
    tolerance: f64,
    out: PathBuf,
}

fn usage() -> ! {
    eprintln!(
        "usage: paper_stenosis [--case 23|40|50 | --severity S] \
         [--model classical|extended|established|both|all] [--gamma G] [--nu NU] \
         [--elements N] [--degree K] [--tolerance TOL] [--out DIR] [--quick]"
    );
    std::process::exit(2)
}

fn parse() -> Options {
    let mut o = Options {
        cases: vec![],
        models: vec![],
        gamma: 9.0,
        nu: 0.04,
        elements: 100,
        degree: 5,
        tolerance: 1e-6,
        out: PathBuf::from("out/paper_stenosis"),
    };
    let mut quick = false;
    let mut model = "all".to_string();
    let mut args = std::env::args().skip(1);
    let num = |v: Option<String>, name: &str| -> f64 {
        v.and_then(|s| s.parse().ok()).unwrap_or_else(|| {
            eprintln!("--{name} needs a number");
            usage()
        })
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--case" => {
                let c = args.next().unwrap_or_else(|| usage());
                let s = match c.as_str() {
                    "23" => 1.0 - 0.1394 / RMAX,
                    "40" => 0.40,
                    "50" => 0.50,
                    _ => {
                        eprintln!("--case must be 23, 40 or 50");
                        usage()
                    }
                };
                o.cases.push((c, s));
            }
            "--severity" => {
                let s = num(args.next(), "severity");
                o.cases.push((format!("s{s}"), s));
            }
            "--model" => model = args.next().unwrap_or_else(|| usage()),
            "--gamma" => o.gamma = num(args.next(), "gamma"),
            "--nu" => o.nu = num(args.next(), "nu"),
            "--elements" => o.elements = num(args.next(), "elements") as usize,
            "--degree" => o.degree = num(args.next(), "degree") as usize,
            "--tolerance" => o.tolerance = num(args.next(), "tolerance"),
            "--out" => o.out = PathBuf::from(args.next().unwrap_or_else(|| usage())),
            "--quick" => quick = true,
            "--help" | "-h" => usage(),
            other => {
                eprintln!("unknown argument {other}");
                usage()
            }
        }
    }
    if o.cases.is_empty() {
        o.cases = vec![
            ("23".into(), 1.0 - 0.1394 / RMAX),
            ("40".into(), 0.40),
            ("50".into(), 0.50),
        ];
    }
    o.models = match model.as_str() {
        "both" => vec!["classical".into(), "extended".into()],
        "all" => vec!["classical".into(), "extended".into(), "established".into()],
        "classical" | "extended" | "established" => vec![model],
        _ => usage(),
    };
    if quick {
        // A smoke test of the whole pipeline (CI), not a converged answer.
        o.elements = 20;
        o.degree = 2;
        o.tolerance = 1e-3;
        eprintln!("--quick: coarse mesh and loose tolerance; results are NOT converged");
    }
    o
}

struct RunResult {
    model: String,
    case: String,
    steps: usize,
    wall: f64,
    residual: f64,
    samples: Vec<Sample<f64>>,
}

fn vessel(severity: f64, o: &Options) -> Result<PaperVessel, Error> {
    Vessel::new(
        PaperStenosis::new(LENGTH, RMAX, severity)?,
        SqrtAreaWall::thin_shell(H, E, SIGMA, RMAX, 0.0)?,
        PowerLawProfile::from_gamma(o.gamma)?,
        Fluid::new(RHO, o.nu)?,
    )
}

fn solve<M: Model<f64>>(model: M, case: &str, o: &Options) -> Result<RunResult, Error> {
    let name = model.name().to_string();
    let mut solver = SolverBuilder::new(model)
        .elements(o.elements)
        .degree(o.degree)
        .inlet(BoundaryCondition::poiseuille_peak_velocity(PEAK_VELOCITY))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()?;
    let mut progress = ProgressPrinter::new(format!("{name} {case}%"), Duration::from_secs(5));
    let report = solver.run_to_steady_with(
        SteadyCriterion {
            tolerance: o.tolerance,
            max_time: 20.0,
        },
        &mut progress,
    )?;
    Ok(RunResult {
        model: name,
        case: case.to_string(),
        steps: report.steps,
        wall: report.wall.as_secs_f64(),
        residual: report.residual,
        samples: solver.sample(SAMPLES)?,
    })
}

fn run(model: &str, case: &str, severity: f64, o: &Options) -> Result<RunResult, Error> {
    let v = vessel(severity, o)?;
    match model {
        "classical" => solve(ClassicalModel::new(v), case, o),
        "extended" => solve(ExtendedModel::new(v), case, o),
        _ => {
            let friction = v.friction_coefficient();
            solve(
                Established {
                    inner: ClassicalModel::new(v),
                    friction,
                },
                case,
                o,
            )
        }
    }
}

fn colour(model: &str) -> RGBColor {
    match model {
        "classical" => RGBColor(200, 30, 30),
        "extended" => RGBColor(20, 140, 40),
        _ => RGBColor(90, 90, 200),
    }
}

fn plot(
    path: &Path,
    title: &str,
    ylabel: &str,
    runs: &[&RunResult],
    value: impl Fn(&Sample<f64>) -> f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for r in runs {
        for s in &r.samples {
            lo = lo.min(value(s));
            hi = hi.max(value(s));
        }
    }
    let pad = 0.05 * (hi - lo).max(1e-12);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..LENGTH, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("z [cm]")
        .y_desc(ylabel)
        .draw()?;
    for r in runs {
        let c = colour(&r.model);
        chart
            .draw_series(LineSeries::new(
                r.samples.iter().map(|s| (s.z, value(s))),
                c.stroke_width(2),
            ))?
            .label(r.model.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let o = parse();
    std::fs::create_dir_all(&o.out)?;
    eprintln!(
        "paper_stenosis: cases {:?}, models {:?}, gamma {}, nu {}, P{} on {} elements, tolerance {:e}",
        o.cases.iter().map(|c| &c.0).collect::<Vec<_>>(),
        o.models,
        o.gamma,
        o.nu,
        o.degree,
        o.elements,
        o.tolerance
    );
    let jobs: Vec<(String, String, f64)> = o
        .cases
        .iter()
        .flat_map(|(c, s)| o.models.iter().map(move |m| (m.clone(), c.clone(), *s)))
        .collect();
    // The runs are independent: spread them over the available cores.
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(jobs.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<Option<Result<RunResult, Error>>> =
        (0..jobs.len()).map(|_| None).collect();
    let slots = std::sync::Mutex::new(&mut results);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= jobs.len() {
                        break;
                    }
                    let (m, c, s) = &jobs[i];
                    let r = run(m, c, *s, &o);
                    slots.lock().unwrap()[i] = Some(r);
                }
            });
        }
    });
    let mut done = Vec::new();
    for (job, r) in jobs.iter().zip(results) {
        match r.expect("every job ran") {
            Ok(r) => done.push(r),
            Err(e) => {
                eprintln!("{} {}%: {e}", job.0, job.1);
                return Err(e.into());
            }
        }
    }
    let mut summary = String::from(
        "model,case,gamma,elements,degree,steps,wall_seconds,residual,p0,max_U,z_max_U\n",
    );
    println!(
        "{:<12} {:>6} {:>5} {:>4} {:>2} {:>9} {:>8} {:>10} {:>12} {:>9} {:>7}",
        "model", "case", "gamma", "N", "k", "steps", "wall[s]", "residual", "p(0)", "max U", "at z"
    );
    for r in &done {
        write_samples_csv(
            o.out.join(format!("{}_{}.csv", r.model, r.case)),
            &r.samples,
        )?;
        let max = r
            .samples
            .iter()
            .max_by(|a, b| a.velocity.total_cmp(&b.velocity))
            .expect("samples");
        let p0 = r.samples[0].pressure;
        summary += &format!(
            "{},{},{},{},{},{},{:.3},{:e},{:e},{:e},{:e}\n",
            r.model,
            r.case,
            o.gamma,
            o.elements,
            o.degree,
            r.steps,
            r.wall,
            r.residual,
            p0,
            max.velocity,
            max.z
        );
        println!(
            "{:<12} {:>6} {:>5} {:>4} {:>2} {:>9} {:>8.2} {:>10.2e} {:>12.4} {:>9.4} {:>7.3}",
            r.model,
            r.case,
            o.gamma,
            o.elements,
            o.degree,
            r.steps,
            r.wall,
            r.residual,
            p0,
            max.velocity,
            max.z
        );
    }
    std::fs::write(o.out.join("summary.csv"), summary)?;
    for (case, _) in &o.cases {
        let runs: Vec<&RunResult> = done.iter().filter(|r| &r.case == case).collect();
        plot(
            &o.out.join(format!("velocity_{case}.svg")),
            &format!(
                "Mean axial velocity U(z), {case}% stenosis, gamma = {}",
                o.gamma
            ),
            "U [cm/s]",
            &runs,
            |s| s.velocity,
        )?;
        plot(
            &o.out.join(format!("pressure_{case}.svg")),
            &format!("Pressure p(z), {case}% stenosis, gamma = {}", o.gamma),
            "p [dyn/cm^2]",
            &runs,
            |s| s.pressure,
        )?;
    }
    eprintln!("wrote {}", o.out.display());
    Ok(())
}
