//! Reproduces section 4 of Canic et al.: steady flow through the paper's
//! 23 %, 40 % and 50 % stenoses with the classical and the extended 1D
//! models (and, for the paper's "established" curve, a user-defined variant
//! that drops the geometric source term).
//!
//! ```text
//! cargo run --release --example paper_stenosis -- [--case 23|40|50 | --severity S]
//!     [--model classical|extended|extended-consistent|established|both|all] [--gamma G] [--nu NU]
//!     [--elements N] [--degree K] [--method newton|march] [--tolerance TOL]
//!     [--stenosis-loss none|young-tsai|expansion] [--out DIR] [--quick]
//!
//! The steady state is found by Newton's method (`SteadySolver`, default) or
//! by explicit time marching from rest (`--method march`, the paper's way).
//! ```
//!
//! Writes `DIR/<model>_<case>.csv` (z,area,flow,velocity,pressure at 601 points, CGS),
//! `DIR/summary.csv`, and `DIR/velocity_<case>.svg`, `DIR/pressure_<case>.svg`
//! (classical and extended) and `DIR/pressure_established_<case>.svg`;
//! prints `<model>_<case>_p0=...`, `_max_U`, `_z_max_U`, `_max_abs_p2`,
//! `_steps` and `_wall_seconds` lines on stdout (a table on stderr).

mod common;
#[path = "common/legend.rs"]
mod legend;

use std::path::Path;

use bloodflow1d::physics::loss::LossKind;
use bloodflow1d::prelude::*;
use bloodflow1d::solver::write_samples_csv;
use common::{LENGTH, Options, SAMPLES, Visit};
use plotters::prelude::*;

struct RunResult {
    model: String,
    loss: LossKind,
    case: String,
    steps: usize,
    wall: f64,
    residual: f64,
    samples: Vec<Sample<f64>>,
    /// max |p2| along the vessel (0 for the models without it).
    p2: f64,
}

/// Keeps the steady profile and the run's statistics.
struct Profile<'a>(&'a str, f64, f64, LossKind);

impl Visit for Profile<'_> {
    type Output = RunResult;
    fn visit<M: Model<f64>>(
        &self,
        solver: &mut Solver<f64, M>,
        report: &RunReport<f64>,
    ) -> Result<RunResult, Error> {
        let samples = solver.sample(SAMPLES)?;
        // the viscous pressure correction p2 = s ρ ν U ∂z ln R0 of the
        // extended model, written out here from the model's definition
        let model = solver.model();
        let p2 = if model.name().starts_with("extended") {
            let shear = self.1 + 2.0;
            samples
                .iter()
                .map(|s| {
                    let pt = model.point(s.z);
                    let dln = model.reference_radius_derivative(&pt) / model.reference_radius(&pt);
                    (shear * common::RHO * self.2 * s.velocity * dln).abs()
                })
                .fold(0.0, f64::max)
        } else {
            0.0
        };
        Ok(RunResult {
            model: model.name().to_string(),
            loss: self.3,
            case: self.0.to_string(),
            steps: report.steps,
            wall: report.wall.as_secs_f64(),
            residual: report.residual.unwrap_or(f64::NAN),
            samples,
            p2,
        })
    }
}

fn colour(model: &str, loss: LossKind) -> RGBColor {
    let RGBColor(r, g, b) = match model {
        "classical" => RGBColor(200, 30, 30),
        "extended" => RGBColor(20, 140, 40),
        "extended-consistent" => RGBColor(200, 140, 20),
        _ => RGBColor(90, 90, 200),
    };
    // the losses as darker (lumped) and lighter (distributed) shades
    match loss {
        LossKind::None => RGBColor(r, g, b),
        LossKind::YoungTsai => RGBColor(r / 2, g / 2, b / 2),
        LossKind::Expansion => {
            RGBColor(r / 2 + 110, (g / 2 + 110).min(230), (b / 2 + 110).min(230))
        }
    }
}

impl RunResult {
    /// "classical", or "classical + expansion" with a loss.
    fn label(&self) -> String {
        common::with_loss(&self.model, self.loss, " + ")
    }
    /// The file and key stem: "classical_50", "classical_expansion_50".
    fn stem(&self) -> String {
        format!(
            "{}_{}",
            common::with_loss(&self.model, self.loss, "_"),
            self.case
        )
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
        let c = colour(&r.model, r.loss);
        chart
            .draw_series(LineSeries::new(
                r.samples.iter().map(|s| (s.z, value(s))),
                c.stroke_width(2),
            ))?
            .label(r.label())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    legend::draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
    root.present()?;
    Ok(())
}

fn main() {
    let parse = || common::parse(&["23", "40", "50"], "all", "out/paper_stenosis", &[]);
    common::cli::main_with(parse, run);
}

fn run(o: &Options) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(&o.out)?;
    eprintln!(
        "paper_stenosis: cases {:?}, models {:?}, gamma {}, nu {}, P{} on {} elements, tolerance {:e}, stenosis losses {:?}",
        o.cases.iter().map(|c| &c.0).collect::<Vec<_>>(),
        o.models,
        o.gamma,
        o.nu,
        o.degree,
        o.elements,
        o.tolerance,
        o.losses.iter().map(|l| l.name()).collect::<Vec<_>>()
    );
    let mut jobs: Vec<(String, String, f64, LossKind)> = Vec::new();
    for (c, s) in &o.cases {
        for m in &o.models {
            for l in &o.losses {
                jobs.push((m.clone(), c.clone(), *s, *l));
            }
        }
    }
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
                    let (m, c, s, l) = &jobs[i];
                    let r = common::steady(m, c, *s, *l, o, &Profile(c, o.gamma, o.nu, *l));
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
                eprintln!("{} {}% ({} loss): {e}", job.0, job.1, job.3.name());
                return Err(e.into());
            }
        }
    }
    let mut summary = String::from(
        "model,case,gamma,elements,degree,method,steps,wall_seconds,residual,p0,max_U,z_max_U,max_abs_p2,stenosis_loss,pressure_drop\n",
    );
    // a table for people on stderr, key=value lines for scripts on stdout
    eprintln!(
        "{:<24} {:>6} {:>5} {:>4} {:>2} {:>6} {:>9} {:>8} {:>10} {:>12} {:>9} {:>7}",
        "model",
        "case",
        "gamma",
        "N",
        "k",
        "method",
        "steps",
        "wall[s]",
        "residual",
        "p(0)",
        "max U",
        "at z"
    );
    for r in &done {
        write_samples_csv(o.out.join(format!("{}.csv", r.stem())), &r.samples)?;
        let max = r
            .samples
            .iter()
            .max_by(|a, b| a.velocity.total_cmp(&b.velocity))
            .expect("samples");
        let p0 = r.samples[0].pressure;
        let drop = p0 - r.samples[r.samples.len() - 1].pressure;
        summary += &format!(
            "{},{},{},{},{},{},{},{:.4},{:e},{:e},{:e},{:e},{:e},{},{:e}\n",
            r.model,
            r.case,
            o.gamma,
            o.elements,
            o.degree,
            o.method.name(),
            r.steps,
            r.wall,
            r.residual,
            p0,
            max.velocity,
            max.z,
            r.p2,
            r.loss.name(),
            drop
        );
        let key = r.stem().replace('-', "_");
        println!("{key}_p0={p0:.10e}");
        println!("{key}_max_U={:.10e}", max.velocity);
        println!("{key}_z_max_U={}", max.z);
        println!("{key}_max_abs_p2={:.6e}", r.p2);
        println!("{key}_pressure_drop={drop:.10e}");
        println!("{key}_steps={}", r.steps);
        println!("{key}_wall_seconds={:.4}", r.wall);
        eprintln!(
            "{:<24} {:>6} {:>5} {:>4} {:>2} {:>6} {:>9} {:>8.3} {:>10.2e} {:>12.4} {:>9.4} {:>7.3}",
            r.label(),
            r.case,
            o.gamma,
            o.elements,
            o.degree,
            o.method.name(),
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
        // The established variant's pressure is orders of magnitude larger
        // (it mirrors the stenosis shape), so it gets a figure of its own,
        // as in the paper's figure 4(d).
        let (established, others): (Vec<&RunResult>, Vec<&RunResult>) =
            runs.iter().partition(|r| r.model == "established");
        for (group, name) in [(others, "pressure"), (established, "pressure_established")] {
            if !group.is_empty() {
                plot(
                    &o.out.join(format!("{name}_{case}.svg")),
                    &format!("Pressure p(z), {case}% stenosis, gamma = {}", o.gamma),
                    "p [dyn/cm^2]",
                    &group,
                    |s| s.pressure,
                )?;
            }
        }
    }
    eprintln!("wrote {}", o.out.display());
    Ok(())
}
