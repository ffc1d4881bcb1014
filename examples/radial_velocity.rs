//! 2D (r, z) velocity data from the 1D steady state of a paper stenosis
//! case (the paper's second contribution, post-processing the 1D result),
//! with the three radial reconstructions side by side and, where the
//! paper's 3D FSI data are at hand, compared with them.
//!
//! ```text
//! cargo run --release --example radial_velocity -- [--case 23|40|50] [--model classical|extended]
//!     [--gamma G] [--nu NU] [--elements N] [--degree K] [--tolerance TOL] [--out DIR] [--quick]
//!     [--stenosis-loss none|young-tsai|expansion|all]
//!     [--reconstruction kinematic|momentum|paper-code] [--fsi3d FILE]
//! ```
//!
//! Defaults: 50 % case, extended model, kinematic reconstruction for the
//! field, out/radial_velocity, 3D data from
//! `../shared/benchmarks/fsi3d/velocity_planes.csv` if that file exists
//! (GPL data: read from there, never copied). Writes `field.csv`
//! (z,r,u_z,u_r) and `field.vtk` (ParaView) on a 301 × 41 grid that follows
//! the wall, with the chosen reconstruction (stations at a resonance of the
//! momentum ODE hold NaN and are listed); `profiles.csv`
//! (z,r,u_z,u_r_kinematic,u_r_momentum,u_r_paper_code: 51 radii at the
//! paper's planes z = 2.16 and 2.82 cm); `fsi3d.csv` (the 3D u_r binned in
//! r/R beside each reconstruction); the 1D profile `profile.csv`
//! (z,area,flow,velocity,pressure); `summary.csv` (case, model, stenosis loss, reconstruction,
//! p(0), p(0) - p(L)); and SVG figures `radial_profiles.svg`, `field_u_z.svg`,
//! `field_u_r.svg`. Headline numbers are printed as key=value lines.

mod common;
#[path = "common/legend.rs"]
mod legend;

use std::io::Write;
use std::path::{Path, PathBuf};

use bloodflow1d::prelude::*;
use bloodflow1d::radial::{
    KinematicReconstruction, MomentumReconstruction, RadialField, Reconstruction,
    ReconstructionMethod, Section, wall_following_radii,
};
use bloodflow1d::solver::write_samples_csv;
use common::{Flag, LENGTH, RMAX, SAMPLES, Visit};
use plotters::prelude::*;

const PROBES: [f64; 2] = [2.16, 2.82];
const FIELD_NZ: usize = 301;
const FIELD_NR: usize = 41;
const PROFILE_NR: usize = 51;
/// Radii at which the maximum of each profile is looked for.
const FINE_NR: usize = 401;
/// Bins in r/R of the 3D data.
const BINS: usize = 10;
const DEFAULT_FSI3D: &str = "../shared/benchmarks/fsi3d/velocity_planes.csv";

const FLAGS: [Flag; 2] = [
    (
        "reconstruction",
        "R",
        "kinematic (default), momentum or paper-code: the one that makes field.csv/vtk",
    ),
    (
        "fsi3d",
        "FILE",
        "the paper's 3D velocity at the two planes (default ../shared/benchmarks/fsi3d/velocity_planes.csv)",
    ),
];

/// A reconstruction's u_r at one plane, or why there is none.
type Radial = Result<Vec<f64>, String>;

struct Plane {
    section: Section<f64>,
    z: f64,
    radius: f64,
    /// u_z (closure profile) at the PROFILE_NR radii.
    axial: Vec<f64>,
    /// u_r of each method (in ReconstructionMethod::ALL order) at the
    /// PROFILE_NR radii and at the FINE_NR radii.
    coarse: Vec<Radial>,
    fine: Vec<Radial>,
}

struct Output {
    samples: Vec<Sample<f64>>,
    field: RadialField<f64>,
    gaps: Vec<Error>,
    planes: Vec<Plane>,
}

struct Reconstruct {
    gamma: f64,
    nu: f64,
    method: ReconstructionMethod,
}

impl Reconstruct {
    fn build(&self, method: ReconstructionMethod) -> Result<Box<dyn Reconstruction<f64>>, Error> {
        method.reconstruction(PowerLawProfile::from_gamma(self.gamma)?, self.nu, LENGTH)
    }

    /// u_r of the three reconstructions (in ReconstructionMethod::ALL order).
    fn all(&self, s: &Section<f64>, radii: &[f64]) -> Result<Vec<Radial>, Error> {
        ReconstructionMethod::ALL
            .iter()
            .map(|&m| Ok(evaluate(&self.build(m)?, s, radii)))
            .collect()
    }
}

fn evaluate(recon: &impl Reconstruction<f64>, s: &Section<f64>, radii: &[f64]) -> Radial {
    recon
        .profile(s, radii)
        .map(|p| p.radial)
        .map_err(|e| e.to_string())
}

impl Visit for Reconstruct {
    type Output = Output;
    fn visit<M: Model<f64>>(
        &self,
        solver: &mut Solver<f64, M>,
        report: &RunReport<f64>,
    ) -> Result<Output, Error> {
        eprintln!(
            "steady state at t = {:.4} s after {} steps (residual {:.2e})",
            report.t,
            report.steps,
            report.residual.unwrap_or(f64::NAN)
        );
        let closure = PowerLawProfile::from_gamma(self.gamma)?;
        let kinematic = KinematicReconstruction::new(closure);
        let momentum = MomentumReconstruction::new(closure, self.nu, LENGTH)?;
        let z: Vec<f64> = (0..FIELD_NZ)
            .map(|i| LENGTH * i as f64 / (FIELD_NZ - 1) as f64)
            .collect();
        let sections = solver.sections(&z)?;
        let pressure = z
            .iter()
            .map(|&z| solver.evaluate(z).map(|s| s.pressure))
            .collect::<Result<Vec<_>, _>>()?;
        let (field, gaps) = RadialField::from_sections_skipping_resonances(
            &self.build(self.method)?,
            &sections,
            &pressure,
            FIELD_NR,
        )?;
        let mut planes = Vec::new();
        for s in solver.sections(&PROBES)? {
            let radius = s.radius();
            let coarse_r = wall_following_radii(radius, PROFILE_NR);
            let fine_r = wall_following_radii(radius, FINE_NR);
            if let Ok(p) = momentum.solve(&s) {
                eprintln!(
                    "momentum ODE at z = {}: {} Newton iterations, residual {:.1e}, \
                     resonance margin {:.3} ({} passed)",
                    s.z, p.iterations, p.residual, p.resonance_margin, p.resonances_passed
                );
            }
            planes.push(Plane {
                section: s,
                z: s.z,
                radius,
                axial: kinematic.profile(&s, &coarse_r)?.axial,
                coarse: self.all(&s, &coarse_r)?,
                fine: self.all(&s, &fine_r)?,
            });
        }
        Ok(Output {
            samples: solver.sample(SAMPLES)?,
            field,
            gaps,
            planes,
        })
    }
}

/// The 3D u_r at one plane, binned in r/R0 (each node normalised by the
/// reference radius at its own z): mean u_r, mean r/R0 and nodes per bin.
struct Binned {
    mean: Vec<f64>,
    position: Vec<f64>,
    count: Vec<usize>,
}

/// Reads the rows of `severity` at `plane` from the 3D data file.
fn read_fsi3d(
    path: &Path,
    severity: &str,
    plane: f64,
    geometry: &PaperStenosis<f64>,
) -> Result<Binned, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty file")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{}: no column {name}", path.display()))
    };
    let (cs, cp, cz, cr, cur) = (
        col("severity")?,
        col("plane_z")?,
        col("z")?,
        col("r")?,
        col("u_r")?,
    );
    let mut sum = [0.0; BINS];
    let mut at = [0.0; BINS];
    let mut count = vec![0usize; BINS];
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < header.len() || f[cs] != severity {
            continue;
        }
        let pz: f64 = f[cp].parse()?;
        if (pz - plane).abs() > 1e-6 {
            continue;
        }
        let (z, r, ur): (f64, f64, f64) = (f[cz].parse()?, f[cr].parse()?, f[cur].parse()?);
        let xi = r / geometry.radius(z);
        let b = ((xi * BINS as f64) as usize).min(BINS - 1);
        sum[b] += ur;
        at[b] += xi;
        count[b] += 1;
    }
    let average = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .zip(&count)
            .map(|(s, &n)| if n > 0 { s / n as f64 } else { f64::NAN })
            .collect()
    };
    Ok(Binned {
        mean: average(&sum),
        position: average(&at),
        count,
    })
}

/// The largest |u| of a profile on radii j/(n-1) R and its r/R.
fn peak(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    let (j, v) =
        values.iter().enumerate().fold(
            (0, 0.0f64),
            |a, (j, v)| {
                if v.abs() > a.1.abs() { (j, *v) } else { a }
            },
        );
    (v, j as f64 / (n - 1) as f64)
}

/// Blue-white-red for signed data, white-to-dark-blue for positive data,
/// grey for missing values.
fn colour(v: f64, lo: f64, hi: f64) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(160, 160, 160);
    }
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round().clamp(0.0, 255.0) as u8;
    if lo < 0.0 && hi > 0.0 {
        let m = hi.max(-lo);
        let t = (v / m).clamp(-1.0, 1.0);
        if t >= 0.0 {
            RGBColor(255, lerp(255.0, 40.0, t), lerp(255.0, 40.0, t))
        } else {
            RGBColor(lerp(255.0, 40.0, -t), lerp(255.0, 40.0, -t), 255)
        }
    } else {
        let t = ((v - lo) / (hi - lo).max(1e-300)).clamp(0.0, 1.0);
        RGBColor(
            lerp(255.0, 10.0, t),
            lerp(255.0, 40.0, t),
            lerp(255.0, 140.0, t),
        )
    }
}

fn finite_range<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)))
}

fn colour_map(
    path: &Path,
    title: &str,
    f: &RadialField<f64>,
    values: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1000, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let rmax = f.radius.iter().fold(0.0f64, |m, r| m.max(*r));
    let (lo, hi) = finite_range(values.iter());
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{title}  (range {lo:.3e} .. {hi:.3e} cm/s)"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..LENGTH, 0.0..rmax * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("z [cm]")
        .y_desc("r [cm]")
        .draw()?;
    let nr = f.nr;
    for i in 0..f.nz - 1 {
        for j in 0..nr - 1 {
            let k = i * nr + j;
            let v = 0.25 * (values[k] + values[k + 1] + values[k + nr] + values[k + nr + 1]);
            let c = colour(v, lo, hi);
            chart.draw_series(std::iter::once(Polygon::new(
                vec![
                    (f.z[i], f.r[k]),
                    (f.z[i + 1], f.r[k + nr]),
                    (f.z[i + 1], f.r[k + nr + 1]),
                    (f.z[i], f.r[k + 1]),
                ],
                c.filled(),
            )))?;
        }
    }
    chart.draw_series(LineSeries::new(
        f.z.iter().zip(&f.radius).map(|(z, r)| (*z, *r)),
        BLACK.stroke_width(2),
    ))?;
    root.present()?;
    Ok(())
}

const METHOD_COLOURS: [RGBColor; 3] = [
    RGBColor(20, 90, 200),
    RGBColor(200, 60, 20),
    RGBColor(30, 150, 60),
];

fn profiles_plot(
    path: &Path,
    case: &str,
    planes: &[Plane],
    fsi: &[Option<Binned>],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1200, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(40);
    title.titled(
        &format!(
            "Radial velocity u_r(r), {case}% stenosis: three reconstructions and the 3D FSI data"
        ),
        ("sans-serif", 22),
    )?;
    let panels = body.split_evenly((1, planes.len()));
    for ((plane, area), data) in planes.iter().zip(&panels).zip(fsi) {
        let mut values: Vec<f64> = plane
            .fine
            .iter()
            .flat_map(|m| m.clone().unwrap_or_default())
            .collect();
        if let Some(b) = data {
            values.extend(b.mean.iter().filter(|v| v.is_finite()));
        }
        let (lo, hi) = finite_range(values.iter());
        let (lo, hi) = (lo.min(0.0), hi.max(0.0));
        let pad = 0.05 * (hi - lo).max(1e-12);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("z = {} cm (R = {:.4} cm)", plane.z, plane.radius),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("r/R")
            .y_desc("u_r [cm/s]")
            .draw()?;
        for ((method, radial), c) in ReconstructionMethod::ALL
            .iter()
            .zip(&plane.fine)
            .zip(METHOD_COLOURS)
        {
            if let Ok(v) = radial {
                let n = v.len();
                chart
                    .draw_series(LineSeries::new(
                        v.iter()
                            .enumerate()
                            .map(|(j, u)| (j as f64 / (n - 1) as f64, *u)),
                        c.stroke_width(2),
                    ))?
                    .label(method.name())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
        }
        if let Some(b) = data {
            chart
                .draw_series(
                    b.position
                        .iter()
                        .zip(&b.mean)
                        .filter(|(_, v)| v.is_finite())
                        .map(|(x, v)| Circle::new((*x, *v), 5, BLACK.filled())),
                )?
                .label("3D FSI (binned)")
                .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
        }
        // the empty corner: lower right below an inflow, upper left above
        // an outflow
        let corner = if -lo > hi {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperLeft
        };
        legend::draw_legend(&mut chart, corner)?;
    }
    root.present()?;
    Ok(())
}

fn main() {
    let parse = || {
        let o = common::parse(&["50"], "extended", "out/radial_velocity", &FLAGS)?;
        let method: ReconstructionMethod = match o.extra.get("reconstruction") {
            Some(name) => name.parse().map_err(|e| format!("--reconstruction: {e}"))?,
            None => ReconstructionMethod::Kinematic,
        };
        Ok((o, method))
    };
    common::cli::main_with(parse, |(o, method)| run(o, *method));
}

fn run(
    o: &common::Options,
    method: ReconstructionMethod,
) -> Result<(), Box<dyn std::error::Error>> {
    let fsi3d: Option<PathBuf> = match o.extra.get("fsi3d") {
        Some(p) => Some(PathBuf::from(p)),
        None => Some(PathBuf::from(DEFAULT_FSI3D)).filter(|p| p.exists()),
    };
    match &fsi3d {
        Some(p) => eprintln!("3D FSI data: {}", p.display()),
        None => eprintln!("3D FSI data: {DEFAULT_FSI3D} not found, no comparison"),
    }
    let several = o.cases.len() * o.models.len() * o.losses.len() > 1;
    for (case, severity) in &o.cases {
        for (model, loss) in o
            .models
            .iter()
            .flat_map(|m| o.losses.iter().map(move |l| (m, *l)))
        {
            let dir = if several {
                o.out
                    .join(format!("{}_{case}", common::with_loss(model, loss, "_")))
            } else {
                o.out.clone()
            };
            std::fs::create_dir_all(&dir)?;
            eprintln!(
                "radial_velocity: {model} model, {case}% case, {} field -> {}",
                method.name(),
                dir.display()
            );
            let recon = Reconstruct {
                gamma: o.gamma,
                nu: o.nu,
                method,
            };
            let out = common::steady(model, case, *severity, loss, o, &recon)?;
            let tag = |key: &str| {
                if several {
                    let loss = common::with_loss("", loss, "_").replace('-', "_");
                    format!("{model}{loss}_{case}_{key}")
                } else {
                    key.to_string()
                }
            };
            write_samples_csv(dir.join("profile.csv"), &out.samples)?;
            out.field.write_csv(dir.join("field.csv"))?;
            out.field.write_vtk(dir.join("field.vtk"))?;
            println!("{}={case}", tag("case"));
            println!("{}={model}", tag("model"));
            println!("{}={}", tag("reconstruction"), method.name());
            println!("{}={}", tag("field_stations"), out.field.nz);
            println!("{}={}", tag("field_resonances"), out.gaps.len());
            let p0 = out.samples[0].pressure;
            let drop = p0 - out.samples[out.samples.len() - 1].pressure;
            println!("{}={}", tag("stenosis_loss"), loss.name());
            println!("{}={drop:.10e}", tag("pressure_drop"));
            std::fs::write(
                dir.join("summary.csv"),
                format!(
                    "case,model,stenosis_loss,reconstruction,p0,pressure_drop\n{case},{model},{},{},{p0:e},{drop:e}\n",
                    loss.name(),
                    method.name()
                ),
            )?;
            for gap in &out.gaps {
                eprintln!("field station left out (NaN): {gap}");
            }
            // profiles.csv: one u_r column per reconstruction
            let mut w = std::io::BufWriter::new(std::fs::File::create(dir.join("profiles.csv"))?);
            writeln!(w, "z,r,u_z,u_r_kinematic,u_r_momentum,u_r_paper_code")?;
            for p in &out.planes {
                let radii = wall_following_radii(p.radius, PROFILE_NR);
                for j in 0..PROFILE_NR {
                    let v = |m: usize| p.coarse[m].as_ref().map(|v| v[j]).unwrap_or(f64::NAN);
                    writeln!(
                        w,
                        "{:e},{:e},{:e},{:e},{:e},{:e}",
                        p.z,
                        radii[j],
                        p.axial[j],
                        v(0),
                        v(1),
                        v(2)
                    )?;
                }
            }
            w.flush()?;
            // the 3D comparison
            let geometry = PaperStenosis::new(LENGTH, RMAX, *severity)?;
            let fsi: Vec<Option<Binned>> = out
                .planes
                .iter()
                .map(|p| {
                    let path = fsi3d.as_ref()?;
                    match read_fsi3d(path, case, p.z, &geometry) {
                        Ok(b) if b.count.iter().sum::<usize>() > 0 => Some(b),
                        Ok(_) => None,
                        Err(e) => {
                            eprintln!("{}: {e}", path.display());
                            None
                        }
                    }
                })
                .collect();
            let mut table = String::from(
                "z,bin,r_over_R,nodes,u_r_3d,u_r_kinematic,u_r_momentum,u_r_paper_code\n",
            );
            for (p, data) in out.planes.iter().zip(&fsi) {
                let zt = format!("z{}", p.z);
                let key = |m: &ReconstructionMethod| m.name().replace('-', "_");
                for (m, radial) in ReconstructionMethod::ALL.iter().zip(&p.fine) {
                    match radial {
                        Ok(v) => {
                            let (u, at) = peak(v);
                            println!("{}={u:.6e}", tag(&format!("ur_peak_{}_{zt}", key(m))));
                            println!(
                                "{}={at:.4}",
                                tag(&format!("ur_peak_r_over_R_{}_{zt}", key(m)))
                            );
                        }
                        Err(e) => {
                            eprintln!("{} at z = {}: {e}", m.name(), p.z);
                            println!("{}=NaN", tag(&format!("ur_peak_{}_{zt}", key(m))));
                        }
                    }
                }
                let Some(b) = data else { continue };
                let (j, u) = b.mean.iter().enumerate().fold((0, 0.0f64), |a, (j, v)| {
                    if v.is_finite() && v.abs() > a.1.abs() {
                        (j, *v)
                    } else {
                        a
                    }
                });
                println!("{}={u:.6e}", tag(&format!("ur_peak_3d_{zt}")));
                println!(
                    "{}={:.4}",
                    tag(&format!("ur_peak_r_over_R_3d_{zt}")),
                    b.position[j]
                );
                // the reconstructions where the nodes of each bin sit (the
                // outer bin's are mostly on the wall)
                let radii: Vec<f64> = b
                    .position
                    .iter()
                    .map(|x| {
                        if x.is_finite() {
                            x.min(1.0) * p.radius
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let at_bins = recon.all(&p.section, &radii)?;
                for (m, radial) in ReconstructionMethod::ALL.iter().zip(&at_bins) {
                    if let Ok(v) = radial {
                        // root-mean-square difference over the bins with data,
                        // relative to the 3D peak
                        let (sum, n) = v
                            .iter()
                            .zip(&b.mean)
                            .filter(|(_, d)| d.is_finite())
                            .fold((0.0, 0), |(s, n), (r, d)| (s + (r - d) * (r - d), n + 1));
                        println!(
                            "{}={:.4}",
                            tag(&format!("rms_vs_3d_{}_{zt}", key(m))),
                            (sum / n as f64).sqrt() / u.abs()
                        );
                    }
                }
                for k in 0..BINS {
                    let v = |m: usize| {
                        let x = at_bins[m].as_ref().map(|v| v[k]).unwrap_or(f64::NAN);
                        if b.count[k] > 0 { x } else { f64::NAN }
                    };
                    table += &format!(
                        "{},{:.1}-{:.1},{:.4},{},{:e},{:e},{:e},{:e}\n",
                        p.z,
                        k as f64 / BINS as f64,
                        (k + 1) as f64 / BINS as f64,
                        b.position[k],
                        b.count[k],
                        b.mean[k],
                        v(0),
                        v(1),
                        v(2)
                    );
                }
            }
            if fsi.iter().any(Option::is_some) {
                std::fs::write(dir.join("fsi3d.csv"), table)?;
            }
            profiles_plot(&dir.join("radial_profiles.svg"), case, &out.planes, &fsi)?;
            colour_map(
                &dir.join("field_u_z.svg"),
                "u_z(z, r)",
                &out.field,
                &out.field.axial,
            )?;
            colour_map(
                &dir.join("field_u_r.svg"),
                &format!("u_r(z, r), {} reconstruction", method.name()),
                &out.field,
                &out.field.radial,
            )?;
        }
    }
    Ok(())
}
