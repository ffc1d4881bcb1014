//! 2D (r, z) velocity data from the 1D steady state of a paper stenosis
//! case (the paper's second contribution, post-processing the 1D result).
//!
//! ```text
//! cargo run --release --example radial_velocity -- [--case 23|40|50] [--model classical|extended]
//!     [--gamma G] [--nu NU] [--elements N] [--degree K] [--tolerance TOL] [--out DIR] [--quick]
//! ```
//!
//! Defaults: 50 % case, extended model, out/radial_velocity. Writes
//! `field.csv` (z,r,u_z,u_r) and `field.vtk` (ParaView) on a 301 × 41 grid
//! that follows the wall, `profiles.csv` (z,r,u_z,u_r_kinematic,u_r_momentum:
//! 51 radii at the paper's probe lines z = 2.16 and z = 2.82), the 1D profile
//! `profile.csv` (z,A,Q,U,p), and SVG figures `radial_profiles.svg`,
//! `field_u_z.svg`, `field_u_r.svg`.

mod common;

use std::io::Write;
use std::path::Path;

use bloodflow1d::prelude::*;
use bloodflow1d::radial::{KinematicReconstruction, MomentumReconstruction, RadialField, Section};
use bloodflow1d::solver::write_samples_csv;
use common::{LENGTH, SAMPLES, SteadyVisitor};
use plotters::prelude::*;

const PROBES: [f64; 2] = [2.16, 2.82];
const FIELD_NZ: usize = 301;
const FIELD_NR: usize = 41;
const PROFILE_NR: usize = 51;

struct Output {
    samples: Vec<Sample<f64>>,
    field: RadialField<f64>,
    probes: RadialField<f64>,
    /// u_r from the radial momentum ODE at the probe lines (same radii).
    momentum: Vec<Vec<f64>>,
}

struct Reconstruct {
    gamma: f64,
    nu: f64,
}

impl SteadyVisitor for Reconstruct {
    type Output = Output;
    fn visit<M: Model<f64>>(
        &self,
        solver: &mut Solver<f64, M>,
        report: &SteadyReport<f64>,
    ) -> Result<Output, Error> {
        eprintln!(
            "steady state at t = {:.4} s after {} steps (residual {:.2e})",
            report.t, report.steps, report.residual
        );
        let recon = KinematicReconstruction::new(PowerLawProfile::from_gamma(self.gamma)?);
        let field_at = |solver: &mut Solver<f64, M>, z: &[f64], nr: usize| {
            let sections: Vec<Section<f64>> = solver.sections(z)?;
            let p = z
                .iter()
                .map(|&z| solver.evaluate(z).map(|s| s.pressure))
                .collect::<Result<Vec<_>, _>>()?;
            RadialField::from_sections(&recon, &sections, &p, nr)
        };
        let z: Vec<f64> = (0..FIELD_NZ)
            .map(|i| LENGTH * i as f64 / (FIELD_NZ - 1) as f64)
            .collect();
        let momentum =
            MomentumReconstruction::new(PowerLawProfile::from_gamma(self.gamma)?, self.nu, LENGTH)?
                .with_intervals(PROFILE_NR - 1)?;
        let probe_sections = solver.sections(&PROBES)?;
        let mut profiles = Vec::new();
        for s in &probe_sections {
            let p = momentum.solve(s)?;
            eprintln!(
                "momentum ODE at z = {}: {} Newton iterations, residual {:.1e}",
                s.z, p.iterations, p.residual
            );
            profiles.push(p.radial);
        }
        Ok(Output {
            samples: solver.sample(SAMPLES)?,
            field: field_at(solver, &z, FIELD_NR)?,
            probes: field_at(solver, &PROBES, PROFILE_NR)?,
            momentum: profiles,
        })
    }
}

/// Blue-white-red for signed data, white-to-dark-blue for positive data.
fn colour(v: f64, lo: f64, hi: f64) -> RGBColor {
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

fn colour_map(
    path: &Path,
    title: &str,
    f: &RadialField<f64>,
    values: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (1000, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let rmax = f.radius.iter().fold(0.0f64, |m, r| m.max(*r));
    let (lo, hi) = values
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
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

fn profiles_plot(
    path: &Path,
    probes: &RadialField<f64>,
    momentum: &[Vec<f64>],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let nr = probes.nr;
    let (lo, hi) = probes
        .radial
        .iter()
        .chain(momentum.iter().flatten())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let pad = 0.05 * (hi - lo).max(1e-12);
    let rmax = probes.radius.iter().fold(0.0f64, |m, r| m.max(*r));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Radial velocity u_r(r): kinematic and momentum-ODE reconstructions",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..rmax * 1.02, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("r [cm]")
        .y_desc("u_r [cm/s]")
        .draw()?;
    for (i, c) in [RGBColor(20, 90, 200), RGBColor(200, 60, 20)]
        .into_iter()
        .enumerate()
    {
        chart
            .draw_series(LineSeries::new(
                (0..nr).map(|j| (probes.r[i * nr + j], probes.radial[i * nr + j])),
                c.stroke_width(2),
            ))?
            .label(format!("kinematic, z = {} cm", probes.z[i]))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        let light = c.mix(0.5);
        chart
            .draw_series(
                (0..nr).map(|j| {
                    Circle::new((probes.r[i * nr + j], momentum[i][j]), 3, light.filled())
                }),
            )?
            .label(format!("momentum ODE, z = {} cm", probes.z[i]))
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, light.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let o = common::parse(&["50"], "extended", "out/radial_velocity");
    let several = o.cases.len() * o.models.len() > 1;
    for (case, severity) in &o.cases {
        for model in &o.models {
            let dir = if several {
                o.out.join(format!("{model}_{case}"))
            } else {
                o.out.clone()
            };
            std::fs::create_dir_all(&dir)?;
            eprintln!(
                "radial_velocity: {model} model, {case}% case -> {}",
                dir.display()
            );
            let out = common::run(
                model,
                case,
                *severity,
                &o,
                &Reconstruct {
                    gamma: o.gamma,
                    nu: o.nu,
                },
            )?;
            write_samples_csv(dir.join("profile.csv"), &out.samples)?;
            out.field.write_csv(dir.join("field.csv"))?;
            out.field.write_vtk(dir.join("field.vtk"))?;
            let mut w = std::io::BufWriter::new(std::fs::File::create(dir.join("profiles.csv"))?);
            writeln!(w, "z,r,u_z,u_r_kinematic,u_r_momentum")?;
            let p = &out.probes;
            for i in 0..p.nz {
                for j in 0..p.nr {
                    let k = i * p.nr + j;
                    writeln!(
                        w,
                        "{:e},{:e},{:e},{:e},{:e}",
                        p.z[i], p.r[k], p.axial[k], p.radial[k], out.momentum[i][j]
                    )?;
                }
            }
            w.flush()?;
            profiles_plot(&dir.join("radial_profiles.svg"), p, &out.momentum)?;
            colour_map(
                &dir.join("field_u_z.svg"),
                "u_z(z, r)",
                &out.field,
                &out.field.axial,
            )?;
            colour_map(
                &dir.join("field_u_r.svg"),
                "u_r(z, r)",
                &out.field,
                &out.field.radial,
            )?;
            for i in 0..p.nz {
                let ur = &p.radial[i * p.nr..(i + 1) * p.nr];
                let (j, m) = ur.iter().enumerate().fold((0, 0.0f64), |a, (j, v)| {
                    if v.abs() > a.1.abs() { (j, *v) } else { a }
                });
                println!(
                    "z = {:.2} cm: R = {:.5} cm, max |u_r| = {:.4e} cm/s at r = {:.5} cm, u_z(axis) = {:.4} cm/s",
                    p.z[i],
                    p.radius[i],
                    m.abs(),
                    p.r[i * p.nr + j],
                    p.axial[i * p.nr]
                );
            }
        }
    }
    Ok(())
}
