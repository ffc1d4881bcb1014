//! The Boileau et al. (2015) benchmark cases: a single pulse in a 10 m
//! tube, the common carotid artery (cca), the upper thoracic aorta (uta) and
//! the aortic bifurcation (ibif) with three-element Windkessel outlets, in
//! SI units, and their comparison with the benchmark's 3D references.
//!
//! ```sh
//! cargo run --release --example boileau -- --case cca --compare-3d ../shared/benchmarks/boileau2015
//! ```
//!
//! Writes `DIR/<case>.csv`: the absolute time `t` (s since the inflow
//! started) and per site `p_<site>,q_<site>,a_<site>` (SI; sites in, mid,
//! out for the single vessels, aorta_mid, aorta_end, iliac_mid for ibif),
//! over the last cycle and, for the 3D comparison, the phase φ after it
//! (the 3D cycle is aligned at k T + φ); the whole run for the pulse.
//! `DIR/<case>.svg` shows pressure and flow at the sites. With a 3D
//! reference, `DIR/<case>_3d.csv` holds the aligned cycle (τ, and per
//! quantity the 1D result, the 3D reference and the benchmark's FVM code),
//! `DIR/<case>_3d.svg` draws it, and one `E_<RMS|MAX|SYS|DIAS>_<P|Q|dr|dP>
//! [_<site>]=<per cent>` line per error measure is printed (the paper's
//! Eqs. 10-13), beside the published errors of six 1D codes in
//! docs/validation.md §16.

#[path = "common/boileau.rs"]
mod boileau;
#[path = "common/boileau_reference.rs"]
mod boileau_reference;
#[path = "common/cli.rs"]
mod cli;
#[path = "common/waveform_plot.rs"]
mod waveform_plot;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bloodflow1d::network::PressureContinuity;
use bloodflow1d::prelude::*;
use bloodflow1d::solver::TimeSeries;
use bloodflow1d::solver::report::MMHG_PA;
use boileau::Case;
use boileau_reference::{Quantity3d, Reference, SiteRecords};

const HELP: &str =
    "boileau: Boileau et al. (2015) benchmark cases (SI units) and their 3D comparison

flags:
  --case pulse|cca|uta|ibif     the case (default cca)
  --model classical|extended    the model (default classical; identical on these uniform vessels)
  --degree K                    polynomial degree (default 2)
  --elements N                  elements per vessel (default: pulse 800, cca 12, uta 24, ibif 6)
  --cfl C                       CFL number of the time step, in (0, 1] (default 0.5)
  --periodic distance|change    cca/uta/ibif: what the tolerance bounds, the estimated distance
                                from the periodic state (default) or the RMS pressure change
                                between the last two cycles
  --tolerance MMHG              cca/uta/ibif: the periodic tolerance (default 0.01)
  --alpha-profile               alpha = (zeta + 2)/(zeta + 1) in the momentum flux (default 1,
                                the benchmark's)
  --zeta Z                      the velocity profile's exponent in every vessel (friction
                                2 (Z + 2) pi mu; default: cca 2, others 9)
  --printed-pd                  the diastolic pressures as the paper's table prints them
                                (cca 10.9 kPa, ibif 9.5 kPa) instead of the values of the
                                benchmark's FVM results (10.933, 9.4667 kPa)
  --openbf                      cca/uta/ibif: build the case from openBF's model file
                                (tests/data/openbf/<case>.yaml: its R0, h0 and inflow) instead
                                of the benchmark's published parameters
  --from-steady                 cca/uta/ibif: start from the steady state at the mean inflow
                                (Windkessel capacitors charged) instead of at rest
  --static-pressure             ibif: the junction keeps the static pressure continuous
                                (default the total pressure)
  --compare-3d DIR              the benchmark's data (3D references, FVM results); default
                                ../shared/benchmarks/boileau2015 when present, else the copy in
                                tests/data/boileau2015
  --no-compare                  no 3D comparison
  --out DIR                     output directory (default out/boileau)
  --help                        this text";

struct Options {
    case: String,
    model: ModelKind,
    degree: usize,
    elements: Option<usize>,
    cfl: f64,
    measure: PeriodicMeasure,
    tolerance_mmhg: f64,
    alpha_profile: bool,
    zeta: Option<f64>,
    printed_pd: bool,
    openbf: bool,
    from_steady: bool,
    continuity: PressureContinuity,
    compare: Option<PathBuf>,
    out: PathBuf,
}

impl Options {
    /// Elements per vessel: the given number, else the case's default
    /// (about 1 cm elements; docs/validation.md §16 shows the 3D measures
    /// converged there).
    fn elements(&self) -> usize {
        self.elements.unwrap_or(match self.case.as_str() {
            "pulse" => 800,
            "cca" => 12,
            "ibif" => 6,
            _ => 24,
        })
    }
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        case: "cca".into(),
        model: ModelKind::Classical,
        degree: 2,
        elements: None,
        cfl: 0.5,
        measure: PeriodicMeasure::Distance,
        tolerance_mmhg: 0.01,
        alpha_profile: false,
        zeta: None,
        printed_pd: false,
        openbf: false,
        from_steady: false,
        continuity: PressureContinuity::Total,
        compare: boileau_reference::default_dir(),
        out: PathBuf::from("out/boileau"),
    };
    let mut given = Vec::new();
    let mut args = cli::Args::from_env();
    while let Some(a) = args.next_flag() {
        if a.starts_with("--") {
            given.push(a.clone());
        }
        match a.as_str() {
            "--case" => {
                o.case = args.text()?;
                if !["pulse", "cca", "uta", "ibif"].contains(&o.case.as_str()) {
                    return Err(format!("unknown case `{}` (pulse, cca, uta, ibif)", o.case));
                }
            }
            "--model" => o.model = args.parsed()?,
            "--degree" => o.degree = args.count()?,
            "--elements" => o.elements = Some(args.count()?),
            "--cfl" => o.cfl = args.number()?,
            "--periodic" => o.measure = args.parsed()?,
            "--tolerance" => o.tolerance_mmhg = args.number()?,
            "--alpha-profile" => o.alpha_profile = true,
            "--from-steady" => o.from_steady = true,
            "--openbf" => o.openbf = true,
            "--zeta" => o.zeta = Some(args.number()?),
            "--printed-pd" => o.printed_pd = true,
            "--static-pressure" => o.continuity = PressureContinuity::Static,
            "--compare-3d" => {
                let dir = PathBuf::from(args.text()?);
                if !dir.join("cca/3D.txt").is_file() {
                    return Err(format!(
                        "--compare-3d: {} holds no cca/3D.txt (the benchmark's data folder)",
                        dir.display()
                    ));
                }
                o.compare = Some(dir);
            }
            "--no-compare" => o.compare = None,
            "--out" => o.out = PathBuf::from(args.text()?),
            "--help" | "-h" => {
                println!("{HELP}");
                std::process::exit(0);
            }
            _ => return Err(format!("unknown flag `{a}` (see --help)")),
        }
    }
    // a flag that cannot apply is refused, not ignored
    let refuse = |flags: &[&str], why: &str| -> Result<(), String> {
        match flags.iter().find(|f| given.iter().any(|g| g == *f)) {
            Some(f) => Err(format!("{f} {why}")),
            None => Ok(()),
        }
    };
    let periodic_flags = [
        "--periodic",
        "--tolerance",
        "--from-steady",
        "--openbf",
        "--compare-3d",
    ];
    match o.case.as_str() {
        "pulse" => {
            refuse(
                &periodic_flags,
                "does not apply to the pulse (no cycles, no 3D reference)",
            )?;
            refuse(
                &["--printed-pd", "--zeta"],
                "does not apply to the pulse (p_d = 0, no viscosity)",
            )?;
        }
        "uta" => refuse(
            &["--printed-pd"],
            "does not apply to the uta (the table prints no p_d)",
        )?,
        _ => {}
    }
    if o.case != "ibif" {
        refuse(
            &["--static-pressure"],
            "applies to ibif only (the junction)",
        )?;
    }
    if given.iter().any(|g| g == "--no-compare") {
        refuse(&["--compare-3d"], "contradicts --no-compare")?;
    }
    if o.openbf {
        refuse(
            &["--zeta", "--printed-pd"],
            "does not apply with --openbf (the file sets them)",
        )?;
    }
    cli::output_dir(&o.out)?;
    Ok(o)
}

/// What a run leaves: the sites' records and the diastolic radius of the
/// vessel at each site.
struct Outcome {
    sites: Vec<&'static str>,
    probes: Vec<TimeSeries<f64>>,
    diastolic_radius: Vec<f64>,
    report: Option<RunReport<f64>>,
    /// Time steps taken.
    steps: usize,
    wall: f64,
}

impl Outcome {
    fn records(&self) -> SiteRecords<'_> {
        SiteRecords {
            sites: &self.sites,
            probes: &self.probes,
            diastolic_radius: &self.diastolic_radius,
        }
    }
}

/// The case's parameters with the flags' changes.
fn adjust(case: Case, o: &Options) -> Case {
    Case {
        alpha: if o.alpha_profile { None } else { case.alpha },
        zeta: o.zeta.unwrap_or(case.zeta),
        diastolic_pressure: match (o.printed_pd, case.printed_diastolic_pressure) {
            (true, Some(p)) => p,
            _ => case.diastolic_pressure,
        },
        ..case
    }
}

fn criterion(o: &Options) -> PeriodicCriterion<f64> {
    PeriodicCriterion::default()
        .measure(o.measure)
        .tolerance(o.tolerance_mmhg * MMHG_PA)
}

/// The time after the periodic run's end that the 3D cycle's alignment
/// needs (the phase φ).
fn tail(case: &str) -> f64 {
    Reference::by_name(case).map_or(0.0, |r| r.phase)
}

fn run_vessel(case: Case, o: &Options) -> Result<Outcome, Box<dyn std::error::Error>> {
    let pulse = case.name == "pulse";
    let elements = o.elements();
    let mut solver = case
        .builder(o.model.build(case.vessel()?), o.degree, elements)?
        .cfl(o.cfl)
        .build()?;
    solver.add_standard_probes(1)?;
    let mut progress =
        ProgressPrinter::new(format!("boileau {}", case.name), Duration::from_secs(5));
    let start = Instant::now();
    let report = if pulse {
        // long enough for the pulse to leave the tube
        let t_end = case.length / case.wave_speed() + 0.2;
        solver.advance_to_with(t_end, &mut progress)?;
        None
    } else {
        if o.from_steady {
            let table = case.inflow()?;
            solver.set_inlet(BoundaryCondition::flow(
                table.mean().ok_or("the inflow has no mean")?,
            ))?;
            SteadySolver::default().solve(&mut solver)?;
            solver.set_inlet(BoundaryCondition::flow(table))?;
        }
        let report = solver.run_periodic_with(criterion(o), &mut progress)?;
        let t = solver.time();
        solver.advance_to(t + tail(case.name))?;
        Some(report)
    };
    Ok(Outcome {
        sites: vec!["in", "mid", "out"],
        probes: solver.probes().to_vec(),
        diastolic_radius: vec![case.radius; 3],
        report,
        steps: solver.steps(),
        wall: start.elapsed().as_secs_f64(),
    })
}

fn run_bifurcation(o: &Options) -> Result<Outcome, Box<dyn std::error::Error>> {
    let (parent, daughter) = (
        adjust(boileau::IBIF_PARENT, o),
        adjust(boileau::IBIF_DAUGHTER, o),
    );
    let elements = o.elements();
    let mut net = boileau::bifurcation(
        parent,
        daughter,
        &boileau::BifurcationSettings {
            kind: o.model,
            degree: o.degree,
            elements,
            cfl: o.cfl,
            continuity: o.continuity,
        },
    )?;
    net.add_probe(0, "aorta_mid", parent.length / 2.0, 1)?;
    net.add_probe(0, "aorta_end", parent.length, 1)?;
    net.add_probe(1, "iliac_mid", daughter.length / 2.0, 1)?;
    let mut progress = ProgressPrinter::new("boileau ibif", Duration::from_secs(5));
    let start = Instant::now();
    if o.from_steady {
        let mean =
            BoundaryCondition::flow(parent.inflow()?.mean().ok_or("the inflow has no mean")?);
        net.settle_with(
            &SteadySolver::default(),
            vec![(0, Side::Left, Box::new(mean))],
        )?;
    }
    let report = net.run_periodic_with(criterion(o), &mut progress)?;
    let t = net.time();
    net.advance_to(t + tail("ibif"))?;
    Ok(Outcome {
        sites: vec!["aorta_mid", "aorta_end", "iliac_mid"],
        probes: net.probes().to_vec(),
        diastolic_radius: vec![parent.radius, parent.radius, daughter.radius],
        report: Some(report),
        steps: net.steps(),
        wall: start.elapsed().as_secs_f64(),
    })
}

/// The case from openBF's model file (a network of one vessel for cca and
/// uta), the sites as for the published parameters.
#[cfg(feature = "serde")]
fn run_openbf(o: &Options) -> Result<Outcome, Box<dyn std::error::Error>> {
    use bloodflow1d::io::openbf::{Momentum, OpenBfModel, OpenBfOptions, Strictness};
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/openbf")
        .join(format!("{}.yaml", o.case));
    let model = OpenBfModel::read(&path, Strictness::Strict)?;
    let (first, elements) = match o.case.as_str() {
        "ibif" => (boileau::IBIF_PARENT, o.elements()),
        name => (Case::by_name(name).expect("a case"), o.elements()),
    };
    let options = OpenBfOptions::default()
        .model(o.model)
        .degree(o.degree)
        .element_length(first.length / elements as f64)
        .momentum(if o.alpha_profile {
            Momentum::Profile
        } else {
            Momentum::OpenBf
        })
        .continuity(o.continuity)
        .cfl(o.cfl);
    let mut net = model.network(&options)?.build()?;
    let start = Instant::now();
    if o.from_steady {
        model.settle(&mut net, &SteadySolver::default())?;
    }
    // dr from the radius that openBF's own tube law, p = (4/3)(E h0/R0)(R/R0 - 1),
    // gives at the benchmark's p_d
    let radius_at_pd = |k: usize| {
        let v = &model.vessels[k];
        let h0 = v.wall_thickness.expect("the benchmark's files give h0");
        let r0 = v.inlet_radius;
        r0 * (1.0 + first.diastolic_pressure * r0 / (4.0 / 3.0 * v.young_modulus * h0))
    };
    let (sites, radii) = if o.case == "ibif" {
        let (l0, l1) = (net.model(0)?.length(), net.model(1)?.length());
        net.add_probe(0, "aorta_mid", l0 / 2.0, 1)?;
        net.add_probe(0, "aorta_end", l0, 1)?;
        net.add_probe(1, "iliac_mid", l1 / 2.0, 1)?;
        let (parent, daughter) = (radius_at_pd(0), radius_at_pd(1));
        (
            vec!["aorta_mid", "aorta_end", "iliac_mid"],
            vec![parent, parent, daughter],
        )
    } else {
        let l = net.model(0)?.length();
        for (name, z) in [("in", 0.0), ("mid", l / 2.0), ("out", l)] {
            net.add_probe(0, name, z, 1)?;
        }
        (vec!["in", "mid", "out"], vec![radius_at_pd(0); 3])
    };
    let mut progress = ProgressPrinter::new(
        format!("boileau {} (openBF file)", o.case),
        Duration::from_secs(5),
    );
    let report = net.run_periodic_with(criterion(o), &mut progress)?;
    let t = net.time();
    net.advance_to(t + tail(&o.case))?;
    Ok(Outcome {
        sites,
        probes: net.probes().to_vec(),
        diastolic_radius: radii,
        report: Some(report),
        steps: net.steps(),
        wall: start.elapsed().as_secs_f64(),
    })
}

#[cfg(not(feature = "serde"))]
fn run_openbf(_: &Options) -> Result<Outcome, Box<dyn std::error::Error>> {
    Err("--openbf needs the `serde` feature (on by default)".into())
}

fn write_record(out: &Outcome, o: &Options) -> Result<PathBuf, Box<dyn std::error::Error>> {
    let mut header = vec!["t".to_string()];
    let mut columns: Vec<&[f64]> = vec![&out.probes[0].t];
    for (prefix, quantity) in [
        ("p", Quantity::Pressure),
        ("q", Quantity::Flow),
        ("a", Quantity::Area),
    ] {
        for (site, probe) in out.sites.iter().zip(&out.probes) {
            header.push(format!("{prefix}_{site}"));
            columns.push(probe.values(quantity));
        }
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let path = o.out.join(format!("{}.csv", o.case));
    bloodflow1d::io::csv::write_columns(&path, &header, &columns)?;
    Ok(path)
}

/// Compares with the 3D reference: writes the aligned cycle beside the 3D
/// reference and the FVM results (CSV and SVG), prints the distance from
/// the FVM's results; returns the measures.
fn compare_3d(
    out: &Outcome,
    reference: &Reference,
    dir: &Path,
    o: &Options,
) -> Result<Vec<boileau_reference::Line>, Box<dyn std::error::Error>> {
    let (lines, cycles) =
        boileau_reference::compare(reference, dir, |site, q| out.records().series(site.name, q))?;
    let missing = vec![f64::NAN; cycles[0].tau.len()];
    let mut names = vec!["tau".to_string()];
    let mut columns: Vec<&[f64]> = vec![&cycles[0].tau];
    for c in &cycles {
        if let Some(fvm) = &c.fvm {
            // how far from a participating code, by the same RMS measure
            let rms = boileau_reference::errors(c.quantity, &c.ours, fvm)[0];
            println!("rms_vs_fvm_{}={rms:.4}", c.label);
        }
        let fvm = c.fvm.as_deref().unwrap_or(&missing);
        for (suffix, v) in [("1d", &c.ours[..]), ("3d", &c.reference[..]), ("fvm", fvm)] {
            names.push(format!("{}_{suffix}", c.label));
            columns.push(v);
        }
    }
    let header: Vec<&str> = names.iter().map(String::as_str).collect();
    let csv = o.out.join(format!("{}_3d.csv", o.case));
    bloodflow1d::io::csv::write_columns(&csv, &header, &columns)?;
    let unit = |q: Quantity3d| match q {
        Quantity3d::P | Quantity3d::Dp => "kPa",
        Quantity3d::Q => "ml/s",
        Quantity3d::Dr => "mm",
    };
    let panels: Vec<waveform_plot::Panel<'_>> = cycles
        .iter()
        .map(|c| waveform_plot::Panel {
            title: format!("{} {}", o.case, c.label),
            x_label: "tau [s]",
            y_label: unit(c.quantity),
            x: &c.tau,
            lines: vec![
                ("bloodflow1d", &c.ours[..]),
                ("3D", &c.reference[..]),
                ("FVM", c.fvm.as_deref().unwrap_or(&missing)),
            ],
        })
        .collect();
    let columns_per_row = reference.sites[0].quantities.len();
    waveform_plot::plot_panels(
        &o.out.join(format!("{}_3d.svg", o.case)),
        &panels,
        columns_per_row,
    )?;
    Ok(lines)
}

/// The record up to `t_end`.
fn last_cycle(s: &TimeSeries<f64>, t_end: f64) -> TimeSeries<f64> {
    let n = s.t.partition_point(|&t| t <= t_end);
    let mut cut = s.clone();
    for v in [
        &mut cut.t,
        &mut cut.pressure,
        &mut cut.flow,
        &mut cut.area,
        &mut cut.velocity,
    ] {
        v.truncate(n);
    }
    cut
}

fn report(out: &Outcome, o: &Options) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(&o.out)?;
    let csv = write_record(out, o)?;
    let svg = o.out.join(format!("{}.svg", o.case));
    let title = format!("Boileau {}", o.case);
    waveform_plot::plot_waveforms(&svg, &title, &out.probes.iter().collect::<Vec<_>>())?;
    println!("case={}", o.case);
    println!("degree={}", o.degree);
    println!("elements={}", o.elements());
    println!("alpha={}", if o.alpha_profile { "profile" } else { "1" });
    println!(
        "parameters={}",
        if o.openbf { "openbf" } else { "published" }
    );
    if let Some(r) = &out.report {
        println!("cycles={}", r.cycles.unwrap_or(0));
        println!(
            "periodic_change_pa={:.6e}",
            r.periodic_change.unwrap_or(f64::NAN)
        );
        println!("periodic_measure={}", o.measure.name());
        println!("periodic_tolerance_pa={:.6e}", o.tolerance_mmhg * MMHG_PA);
        // inf: no estimate (a run stopped by the change after two cycles)
        println!(
            "periodic_distance_pa={:.6e}",
            r.periodic_distance.unwrap_or(f64::INFINITY)
        );
    }
    if o.case == "pulse" {
        let case = boileau::PULSE;
        let s = &out.probes[1];
        let (k, &peak) = s
            .pressure
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("samples");
        println!("arrival_mid_s={:.6e}", s.t[k]);
        println!(
            "expected_arrival_mid_s={:.6e}",
            0.05 + case.length / (2.0 * case.wave_speed())
        );
        println!("peak_p_mid_pa={peak:.6e}");
        println!(
            "expected_peak_p_pa={:.6e}",
            case.density * case.wave_speed() * boileau::PULSE_PEAK / case.area()
        );
    } else {
        // the means over the last cycle only (the record runs on by φ)
        let period = Reference::by_name(&o.case).expect("a 3D case").period;
        let last = |s: &TimeSeries<f64>, q: Quantity| last_cycle(s, s.t[0] + period).time_mean(q);
        let (inlet, outlet) = (&out.probes[0], &out.probes[out.probes.len() - 1]);
        if let Some(case) = Case::by_name(&o.case) {
            let (r1, r2, _) = case.windkessel.expect("an RCR case");
            let mean_q_in = last(inlet, Quantity::Flow);
            println!("mean_p_out_pa={:.6e}", last(outlet, Quantity::Pressure));
            println!("mean_q_in={mean_q_in:.6e}");
            println!("mean_q_out={:.6e}", last(outlet, Quantity::Flow));
            println!("windkessel_mean_p_out_pa={:.6e}", mean_q_in * (r1 + r2));
        }
        let mmhg = |p: f64| p / MMHG_PA;
        for (name, s) in out.sites.iter().zip(&out.probes) {
            let max = s.pressure.iter().cloned().fold(f64::MIN, f64::max);
            let min = s.pressure.iter().cloned().fold(f64::MAX, f64::min);
            println!("systolic_{name}_mmhg={:.3}", mmhg(max));
            println!("diastolic_{name}_mmhg={:.3}", mmhg(min));
        }
    }
    if let (Some(dir), Some(reference)) = (&o.compare, Reference::by_name(&o.case)) {
        println!("reference_dir={}", dir.display());
        let lines = compare_3d(out, &reference, dir, o)?;
        let mut above = Vec::new();
        for l in &lines {
            println!("{}={:.4}", l.key, l.value);
            if l.value > l.published_max() + 0.005 {
                above.push(l.key.as_str());
            }
        }
        println!("measures={}", lines.len());
        println!(
            "above_published_max={}",
            if above.is_empty() {
                "none".to_string()
            } else {
                above.join(",")
            }
        );
    }
    println!("steps={}", out.steps);
    println!("wall_s={:.3}", out.wall);
    eprintln!("wrote {} and {}", csv.display(), svg.display());
    Ok(())
}

fn main() {
    cli::main_with(parse, |o| -> Result<(), Box<dyn std::error::Error>> {
        let outcome = if o.openbf {
            run_openbf(o)?
        } else if o.case == "ibif" {
            run_bifurcation(o)?
        } else {
            let case = Case::by_name(&o.case).expect("checked by parse");
            run_vessel(adjust(case, o), o)?
        };
        report(&outcome, o)
    });
}
