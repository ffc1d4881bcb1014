//! The Boileau et al. (2015) benchmark cases: a single pulse in a 10 m
//! tube, the common carotid artery (cca) and the upper thoracic aorta (uta)
//! with three-element Windkessel outlets, in SI units.
//!
//! ```sh
//! cargo run --release --example boileau -- --case cca
//! ```
//!
//! Writes `DIR/<case>.csv` (`t,p_in,p_mid,p_out,q_in,q_mid,q_out`, SI; the
//! last cycle for cca/uta, the whole run for the pulse) and `DIR/<case>.svg`
//! (pressure and flow at the three points), and prints `key=value` lines.

#[path = "common/boileau.rs"]
mod boileau;
#[path = "common/waveform_plot.rs"]
mod waveform_plot;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bloodflow1d::prelude::*;
use boileau::Case;

struct Options {
    case: Case,
    model: String,
    degree: usize,
    elements: Option<usize>,
    measure: PeriodicMeasure,
    tolerance_mmhg: f64,
    out: PathBuf,
}

const HELP: &str = "boileau: Boileau et al. (2015) benchmark cases (SI units)

flags:
  --case pulse|cca|uta          the case (default cca)
  --model classical|extended    the model (default classical; identical on these uniform vessels)
  --degree K                    polynomial degree (default 2)
  --elements N                  elements (default: pulse 800, cca 24, uta 24)
  --periodic distance|change    cca/uta: what the tolerance bounds, the estimated distance
                                from the periodic state (default) or the RMS pressure change
                                between the last two cycles
  --tolerance MMHG              cca/uta: the periodic tolerance (default 1)
  --out DIR                     output directory (default out/boileau)
  --help                        this text";

fn parse() -> Result<Options, String> {
    let mut o = Options {
        case: boileau::CCA,
        model: "classical".into(),
        degree: 2,
        elements: None,
        measure: PeriodicMeasure::Distance,
        tolerance_mmhg: 1.0,
        out: PathBuf::from("out/boileau"),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--case" => {
                let v = value()?;
                o.case =
                    Case::by_name(&v).ok_or(format!("unknown case `{v}` (pulse, cca, uta)"))?;
            }
            "--model" => {
                o.model = value()?;
                if o.model != "classical" && o.model != "extended" {
                    return Err(format!("unknown model `{}` (classical, extended)", o.model));
                }
            }
            "--degree" => o.degree = value()?.parse().map_err(|e| format!("--degree: {e}"))?,
            "--elements" => {
                o.elements = Some(value()?.parse().map_err(|e| format!("--elements: {e}"))?)
            }
            "--periodic" => o.measure = value()?.parse().map_err(|e| format!("--periodic: {e}"))?,
            "--tolerance" => {
                o.tolerance_mmhg = value()?.parse().map_err(|e| format!("--tolerance: {e}"))?
            }
            "--out" => o.out = PathBuf::from(value()?),
            "--help" | "-h" => {
                println!("{HELP}");
                std::process::exit(0);
            }
            _ => return Err(format!("unknown flag `{a}` (see --help)")),
        }
    }
    Ok(o)
}

fn run<M: Model<f64> + 'static>(model: M, o: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let case = o.case;
    let elements = o
        .elements
        .unwrap_or(if case.name == "pulse" { 800 } else { 24 });
    let mut solver = case.solver(model, o.degree, elements)?;
    solver.add_standard_probes(1)?;
    let label = format!("boileau {}", case.name);
    let mut progress = ProgressPrinter::new(label, Duration::from_secs(5));
    let start = Instant::now();
    let report = if case.name == "pulse" {
        // long enough for the pulse to leave the tube
        let t_end = case.length / case.wave_speed() + 0.2;
        solver.advance_to_with(t_end, &mut progress)?;
        None
    } else {
        let criterion = PeriodicCriterion {
            measure: o.measure,
            tolerance: o.tolerance_mmhg * bloodflow1d::solver::report::MMHG_PA,
            ..PeriodicCriterion::default()
        };
        Some(solver.run_periodic_with(criterion, &mut progress)?)
    };
    let wall = start.elapsed().as_secs_f64();
    let probes = solver.probes();
    let t = &probes[0].t;
    std::fs::create_dir_all(&o.out)?;
    let csv = o.out.join(format!("{}.csv", case.name));
    bloodflow1d::io::csv::write_columns(
        &csv,
        &["t", "p_in", "p_mid", "p_out", "q_in", "q_mid", "q_out"],
        &[
            t,
            &probes[0].pressure,
            &probes[1].pressure,
            &probes[2].pressure,
            &probes[0].flow,
            &probes[1].flow,
            &probes[2].flow,
        ],
    )?;
    let svg = o.out.join(format!("{}.svg", case.name));
    let title = format!("Boileau {}", case.name);
    waveform_plot::plot_waveforms(&svg, &title, &probes.iter().collect::<Vec<_>>())?;
    println!("case={}", case.name);
    println!("degree={}", o.degree);
    println!("elements={elements}");
    if let Some(r) = report {
        println!("cycles={}", r.cycles.unwrap_or(0));
        println!(
            "periodic_change_pa={:.6e}",
            r.periodic_change.unwrap_or(f64::NAN)
        );
        println!("periodic_measure={}", o.measure.name());
        // inf: no estimate (a run stopped by the change after two cycles)
        println!(
            "periodic_distance_pa={:.6e}",
            r.periodic_distance.unwrap_or(f64::INFINITY)
        );
    }
    let mean_p_out = probes[2].time_mean(Quantity::Pressure);
    let mean_q_in = probes[0].time_mean(Quantity::Flow);
    let mean_q_out = probes[2].time_mean(Quantity::Flow);
    println!("mean_p_out_pa={mean_p_out:.6e}");
    println!("mean_q_in={mean_q_in:.6e}");
    println!("mean_q_out={mean_q_out:.6e}");
    if let Some((r1, r2, _)) = case.windkessel {
        println!("windkessel_mean_p_out_pa={:.6e}", mean_q_in * (r1 + r2));
        let mmhg = |p: f64| p / 133.322;
        for (name, s) in [("in", &probes[0]), ("mid", &probes[1]), ("out", &probes[2])] {
            let max = s.pressure.iter().cloned().fold(f64::MIN, f64::max);
            let min = s.pressure.iter().cloned().fold(f64::MAX, f64::min);
            println!("systolic_{name}_mmhg={:.3}", mmhg(max));
            println!("diastolic_{name}_mmhg={:.3}", mmhg(min));
        }
    } else {
        let s = &probes[1];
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
    }
    println!("wall_s={wall:.3}");
    eprintln!("wrote {} and {}", csv.display(), svg.display());
    Ok(())
}

fn main() {
    let o = match parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let vessel = o.case.vessel()?;
        if o.model == "extended" {
            run(ExtendedModel::new(vessel), &o)
        } else {
            run(ClassicalModel::new(vessel), &o)
        }
    })();
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
