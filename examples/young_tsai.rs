//! The translesional pressure drop of steady flow through axisymmetric
//! stenoses of 50 %, 75 % and 90 % area reduction at Reynolds numbers
//! 100–1000, from the classical 1D model with and without the distributed
//! expansion loss, beside the Young–Tsai / Seeley–Young correlation that
//! Young and Tsai (1973) and Seeley and Young (1976) fitted to their
//! measurements.
//!
//! ```text
//! cargo run --release --example young_tsai -- [--elements N] [--degree K]
//!     [--gamma G] [--coefficient K] [--lesion-length LS] [--out DIR]
//! ```
//!
//! A rigid tube (D0 = 1 cm, 15 cm long) with a cosine-shaped stenosis of
//! length Ls (default 2 D0) starting 5 D0 downstream of the inlet; by
//! default the fully developed (Poiseuille) profile, γ = 2, so α = 4/3, the
//! friction is 8 π μ Q/A² and the expansion loss has K = α (`--gamma 9`:
//! the paper's blunter profile, α = 1.1, friction 22 π μ Q/A²).
//! The stenosis' pressure drop is p(0) - p(L) less the drop of the
//! unobstructed tube, 2 π (γ + 2) μ U0 L/A0 (32 μ U0 L/D0² for Poiseuille
//! flow). Writes `DIR/young_tsai.csv` and
//! `DIR/young_tsai.svg` (ΔP/(ρ U0²) against Re0 = U0 D0/ν) and prints
//! `key=value` lines: `ratio_<loss>_ar<AR>_re<Re>=` (model over
//! correlation), `mesh_change=` (the largest relative change of a drop when
//! the mesh is halved) and `wall_s=`.

#[path = "common/cli.rs"]
mod cli;
#[path = "common/legend.rs"]
mod legend;

use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::Instant;

use bloodflow1d::physics::loss::{AnyLoss, ExpansionLoss, WithLoss};
use bloodflow1d::prelude::*;
use plotters::prelude::*;

const D0: f64 = 1.0;
const LENGTH: f64 = 15.0;
const LESION_START: f64 = 5.0;
const RHO: f64 = 1.0;
const NU: f64 = 0.04;
/// Wave speed of the near-rigid wall [cm/s], far above any flow speed here.
const WAVE_SPEED: f64 = 1.0e5;
const AREA_REDUCTIONS: [f64; 3] = [0.5, 0.75, 0.9];
const REYNOLDS: [f64; 7] = [100.0, 150.0, 200.0, 300.0, 500.0, 700.0, 1000.0];

const HELP: &str = "young_tsai: stenosis pressure drops, 1D model vs the Young-Tsai correlation

flags:
  --elements N        elements over the 15 cm tube (default 150)
  --degree K          polynomial degree (default 3)
  --gamma G           velocity profile exponent (default 2, Poiseuille)
  --coefficient K     the expansion loss coefficient (default alpha of the profile, 4/3 for gamma 2)
  --lesion-length LS  stenosis length in cm (default 2 = 2 D0)
  --out DIR           output directory (default out/young_tsai)
  --help              this text";

struct Options {
    elements: usize,
    degree: usize,
    gamma: f64,
    coefficient: Option<f64>,
    lesion_length: f64,
    out: PathBuf,
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        elements: 150,
        degree: 3,
        gamma: 2.0,
        coefficient: None,
        lesion_length: 2.0 * D0,
        out: PathBuf::from("out/young_tsai"),
    };
    let mut args = cli::Args::from_env();
    while let Some(a) = args.next_flag() {
        match a.as_str() {
            "--elements" => o.elements = args.count()?,
            "--degree" => o.degree = args.count()?,
            "--gamma" => o.gamma = args.number()?,
            "--coefficient" => o.coefficient = Some(args.number()?),
            "--lesion-length" => o.lesion_length = args.number()?,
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

/// R0 = R (1 - (δ/2)(1 + cos(2π (z - zc)/Ls))) over the lesion, R outside;
/// δ = 1 - sqrt(1 - area reduction).
#[derive(Clone, Copy, Debug)]
struct CosineStenosis {
    depth: f64,
    lesion_length: f64,
}

impl CosineStenosis {
    fn phase(&self, z: f64) -> Option<f64> {
        let centre = LESION_START + 0.5 * self.lesion_length;
        let x = (z - centre) / self.lesion_length;
        (x.abs() < 0.5).then_some(2.0 * PI * x)
    }
}

impl Geometry<f64> for CosineStenosis {
    fn length(&self) -> f64 {
        LENGTH
    }
    fn radius(&self, z: f64) -> f64 {
        let r = 0.5 * D0;
        match self.phase(z) {
            Some(t) => r * (1.0 - 0.5 * self.depth * (1.0 + t.cos())),
            None => r,
        }
    }
    fn radius_derivative(&self, z: f64) -> f64 {
        let k = 2.0 * PI / self.lesion_length;
        match self.phase(z) {
            Some(t) => 0.25 * D0 * self.depth * k * t.sin(),
            None => 0.0,
        }
    }
    fn radius_second_derivative(&self, z: f64) -> f64 {
        let k = 2.0 * PI / self.lesion_length;
        match self.phase(z) {
            Some(t) => 0.25 * D0 * self.depth * k * k * t.cos(),
            None => 0.0,
        }
    }
}

type Tube = WithLoss<
    ClassicalModel<f64, CosineStenosis, SqrtAreaWall<f64>, PowerLawProfile<f64>>,
    AnyLoss<f64>,
>;

fn tube(area_reduction: f64, loss: bool, o: &Options) -> Result<Tube, Error> {
    let geometry = CosineStenosis {
        depth: 1.0 - (1.0 - area_reduction).sqrt(),
        lesion_length: o.lesion_length,
    };
    // p = G (sqrt(A) - sqrt(A0)) with c^2 = G sqrt(A0)/(2 ρ) at the normal area
    let a0 = PI * D0 * D0 / 4.0;
    let g = 2.0 * RHO * WAVE_SPEED * WAVE_SPEED / a0.sqrt();
    let vessel = Vessel::new(
        geometry,
        SqrtAreaWall::new(g, 0.0)?,
        PowerLawProfile::from_gamma(o.gamma)?,
        Fluid::new(RHO, NU)?,
    )?;
    let loss = if loss {
        AnyLoss::Expansion(match o.coefficient {
            Some(k) => ExpansionLoss::new(k)?,
            None => ExpansionLoss::of_closure(&vessel.closure),
        })
    } else {
        AnyLoss::None
    };
    WithLoss::new(ClassicalModel::new(vessel), loss)
}

/// The stenosis' steady pressure drop at Re0 from the 1D model.
fn model_drop(
    area_reduction: f64,
    re: f64,
    loss: bool,
    elements: usize,
    o: &Options,
) -> Result<f64, Error> {
    let u0 = re * NU / D0;
    let a0 = PI * D0 * D0 / 4.0;
    let mut solver = SolverBuilder::new(tube(area_reduction, loss, o)?)
        .elements(elements)
        .degree(o.degree)
        .inlet(BoundaryCondition::flow(u0 * a0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()?;
    SteadySolver::default().solve(&mut solver)?;
    let drop = solver.evaluate(0.0)?.pressure - solver.evaluate(LENGTH)?.pressure;
    // the unobstructed tube's drop with the same friction, 2 π (γ + 2) μ U0 L/A0
    let mu = RHO * NU;
    Ok(drop - 2.0 * PI * (o.gamma + 2.0) * mu * u0 * LENGTH / a0)
}

/// The published correlation, written out: ΔP = Kv μ U0/D0 + (Kt ρ/2)
/// (A0/A1 - 1)^2 U0^2, Kv = 32 (0.83 Ls + 1.64 D1)/D0 (A0/A1)^2, Kt = 1.52.
fn correlation(area_reduction: f64, re: f64, o: &Options) -> f64 {
    let u0 = re * NU / D0;
    let ratio = 1.0 / (1.0 - area_reduction);
    let d1 = D0 * (1.0 - area_reduction).sqrt();
    let kv = 32.0 * (0.83 * o.lesion_length + 1.64 * d1) / D0 * ratio * ratio;
    kv * RHO * NU * u0 / D0 + 0.5 * 1.52 * RHO * (ratio - 1.0).powi(2) * u0 * u0
}

struct Row {
    area_reduction: f64,
    re: f64,
    correlation: f64,
    plain: f64,
    expansion: f64,
}

fn plot(rows: &[Row], o: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let path = o.out.join("young_tsai.svg");
    let root = SVGBackend::new(&path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let scale = |r: &Row, v: f64| v / (RHO * (r.re * NU / D0).powi(2));
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for r in rows {
        for v in [r.correlation, r.plain, r.expansion] {
            lo = lo.min(scale(r, v));
            hi = hi.max(scale(r, v));
        }
    }
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Stenosis pressure drop: 1D model vs Young-Tsai correlation",
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (90.0..1100.0).log_scale(),
            (0.5 * lo.max(1e-3)..60.0 * hi).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("Re0 = U0 D0 / nu")
        .y_desc("dP / (rho U0^2)")
        .draw()?;
    let colours = [
        RGBColor(200, 30, 30),
        RGBColor(20, 110, 200),
        RGBColor(20, 140, 40),
    ];
    for (ar, colour) in AREA_REDUCTIONS.iter().zip(colours) {
        let of = |f: fn(&Row) -> f64| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| r.area_reduction == *ar)
                .map(|r| (r.re, scale(r, f(r))))
                .collect()
        };
        let pct = (ar * 100.0).round();
        let light = colour.mix(0.45);
        chart
            .draw_series(LineSeries::new(
                of(|r| r.correlation),
                colour.stroke_width(1),
            ))?
            .label(format!("{pct} %: Young-Tsai correlation"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(1))
            });
        chart
            .draw_series(LineSeries::new(of(|r| r.expansion), colour.stroke_width(3)))?
            .label(format!("{pct} %: 1D + expansion loss"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
            });
        chart
            .draw_series(LineSeries::new(of(|r| r.plain), light.stroke_width(2)))?
            .label(format!("{pct} %: 1D, no loss"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], light.stroke_width(2))
            });
    }
    legend::draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

fn main() {
    cli::main_with(parse, run);
}

fn run(o: &Options) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(&o.out)?;
    let start = Instant::now();
    let mut rows = Vec::new();
    let mut mesh_change = 0.0f64;
    eprintln!(
        "{:>4} {:>6} {:>12} {:>12} {:>12} {:>8} {:>8}",
        "AR", "Re0", "correlation", "no loss", "expansion", "ratio", "ratio"
    );
    for &ar in &AREA_REDUCTIONS {
        for &re in &REYNOLDS {
            let plain = model_drop(ar, re, false, o.elements, o)?;
            let expansion = model_drop(ar, re, true, o.elements, o)?;
            let finer = model_drop(ar, re, true, 2 * o.elements, o)?;
            mesh_change = mesh_change.max((finer / expansion - 1.0).abs());
            let c = correlation(ar, re, o);
            eprintln!(
                "{:>4} {:>6} {:>12.4} {:>12.4} {:>12.4} {:>8.3} {:>8.3}",
                ar,
                re,
                c,
                plain,
                expansion,
                plain / c,
                expansion / c
            );
            let tag = format!("ar{}_re{}", (ar * 100.0).round(), re);
            println!("ratio_none_{tag}={:.4}", plain / c);
            println!("ratio_expansion_{tag}={:.4}", expansion / c);
            rows.push(Row {
                area_reduction: ar,
                re,
                correlation: c,
                plain,
                expansion,
            });
        }
    }
    let mut csv = String::from("area_reduction,re0,correlation,no_loss,expansion\n");
    for r in &rows {
        csv += &format!(
            "{},{},{:e},{:e},{:e}\n",
            r.area_reduction, r.re, r.correlation, r.plain, r.expansion
        );
    }
    std::fs::write(o.out.join("young_tsai.csv"), csv)?;
    plot(&rows, o)?;
    println!("mesh_change={mesh_change:.2e}");
    println!("wall_s={:.3}", start.elapsed().as_secs_f64());
    eprintln!("wrote {}", o.out.display());
    Ok(())
}
