//! Runs an openBF model file (YAML, SI units) to the periodic state.
//!
//! ```sh
//! cargo run --release --example openbf -- tests/data/openbf/ibif.yaml
//! cargo run --release --example openbf -- tests/data/openbf/adan56.yaml --from-steady
//! cargo run --release --example openbf -- tests/data/openbf/invitro_model.yaml --lenient
//! ```
//!
//! Writes, per vessel, `DIR/<label>.csv` (`t,p_in,p_mid,p_out,q_in,q_mid,q_out,a_mid`,
//! SI, the last cycle) and `DIR/waveforms.svg` (pressure and flow at the middle of the
//! selected vessels), and prints `key=value` lines.

#[path = "common/cli.rs"]
mod cli;
#[path = "common/waveform_plot.rs"]
mod waveform_plot;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bloodflow1d::io::openbf::{
    Momentum, OpenBfModel, OpenBfOptions, OpenBfVesselModel, Strictness,
};
use bloodflow1d::network::PressureContinuity;
use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkSolver, TimeStepping};
use bloodflow1d::solver::report::MMHG_PA;

const HELP: &str = "openbf: run an openBF model file (YAML) to the periodic state

usage: openbf MODEL.yaml [flags]

flags:
  --model classical|extended   the model in every vessel (default classical)
  --degree K                   polynomial degree (default 2)
  --element-length H           longest element in metres (default 0.02)
  --cfl C                      CFL number of the time step, in (0, 1] (default 0.5)
  --cycles-max N               cycle limit (default: the file's `cycles`)
  --tolerance MMHG             periodicity tolerance at every vessel's inlet, middle and
                               outlet (default: the file's `convergence_tolerance`)
  --periodic distance|change   what the tolerance bounds: the estimated distance from the
                               periodic state (default) or the RMS pressure change between
                               the last two cycles (openBF's test)
  --from-steady                start from the steady state at the mean inflow
                               (Windkessel capacitors charged) instead of at rest
  --multirate LEVELS           multirate time stepping with up to LEVELS rates (1, 1/2, 1/4, ...);
                               default: the global step
  --static-pressure            junctions keep the static pressure continuous (default total)
  --alpha-profile              alpha = (gamma + 2)/(gamma + 1) (default 1, as openBF)
  --lenient                    warn about unknown keys and out-of-order inflow samples
                               instead of refusing them (openBF ignores them silently)
  --plot A,B,...               vessels to plot (default: the first, the middle and the last)
  --out DIR                    output directory (default out/openbf/<project>)
  --help                       this text";

struct Options {
    model_file: PathBuf,
    network: OpenBfOptions,
    cycles_max: Option<usize>,
    tolerance: Option<f64>,
    measure: PeriodicMeasure,
    from_steady: bool,
    multirate: Option<usize>,
    strictness: Strictness,
    plot: Option<Vec<String>>,
    out: Option<PathBuf>,
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        model_file: PathBuf::new(),
        network: OpenBfOptions::default(),
        cycles_max: None,
        tolerance: None,
        measure: PeriodicMeasure::Distance,
        from_steady: false,
        multirate: None,
        strictness: Strictness::Strict,
        plot: None,
        out: None,
    };
    let mut args = cli::Args::from_env();
    let mut file = None;
    while let Some(a) = args.next_flag() {
        match a.as_str() {
            "--model" => {
                o.network.model = args.parsed()?;
            }
            "--degree" => o.network.degree = args.count()?,
            "--element-length" => o.network.element_length = args.number()?,
            "--cfl" => o.network.cfl = args.number()?,
            "--cycles-max" => o.cycles_max = Some(args.count()?),
            "--tolerance" => o.tolerance = Some(args.number()?),
            "--periodic" => o.measure = args.parsed()?,
            "--from-steady" => o.from_steady = true,
            "--multirate" => o.multirate = Some(args.count()?),
            "--static-pressure" => o.network.continuity = PressureContinuity::Static,
            "--alpha-profile" => o.network.momentum = Momentum::Profile,
            "--lenient" => o.strictness = Strictness::Lenient,
            "--plot" => o.plot = Some(args.text()?.split(',').map(str::to_owned).collect()),
            "--out" => o.out = Some(PathBuf::from(args.text()?)),
            "--help" | "-h" => {
                println!("{HELP}");
                std::process::exit(0);
            }
            f if f.starts_with("--") => return Err(format!("unknown flag `{f}` (see --help)")),
            f => {
                if file.replace(PathBuf::from(f)).is_some() {
                    return Err("give one model file".into());
                }
            }
        }
    }
    o.model_file = file.ok_or("no model file given (see --help)")?;
    if let Some(out) = &o.out {
        cli::output_dir(out)?;
    }
    Ok(o)
}

fn run(o: &Options) -> Result<(), Box<dyn std::error::Error>> {
    let model = OpenBfModel::read(&o.model_file, o.strictness).map_err(|e| {
        // --lenient applies to unknown keys and out-of-order inflow samples only
        let text = e.to_string();
        let lenient_helps = text.contains("unknown key") || text.contains("must increase strictly");
        if o.strictness == Strictness::Strict && lenient_helps {
            format!("{text}\n(run with --lenient to warn about it instead, as openBF ignores it)")
        } else {
            text
        }
    })?;
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    let mut builder = model.network(&o.network)?;
    if let Some(max_levels) = o.multirate {
        builder.time_stepping(TimeStepping::Multirate { max_levels });
    }
    let mut net = builder.build()?;
    let n = net.vessel_count();
    // what the run's end needs, checked before the run
    let out = o
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/openbf").join(&model.project_name));
    cli::output_dir(&out)?;
    let selected: Vec<usize> = match &o.plot {
        Some(names) => names
            .iter()
            .map(|s| {
                net.vessel_index(s)
                    .ok_or(format!("--plot: no vessel `{s}`"))
            })
            .collect::<Result<_, _>>()?,
        None => {
            let mut v = vec![0, n / 2, n - 1];
            v.dedup();
            v
        }
    };
    eprintln!(
        "{}: {n} vessels, {} junctions, {} DOFs",
        model.project_name,
        net.topology().junctions().len(),
        net.degrees_of_freedom()
    );
    let start = Instant::now();
    let mut newton_iterations = 0;
    let mut newton_s = 0.0;
    if o.from_steady {
        let report = model.settle(&mut net, &SteadySolver::default())?;
        newton_iterations = report.iterations;
        newton_s = report.wall.as_secs_f64();
        eprintln!(
            "steady state at the mean inflow: {} Newton iterations, {:.3} s",
            report.iterations,
            report.wall.as_secs_f64()
        );
    }
    // probes at every vessel's inlet, middle and outlet, about 500 samples a cycle
    let period = model.inflow.as_ref().map_or(1.0, |w| w.period());
    net.step()?;
    let every = ((period / net.last_time_step()) / 500.0).ceil().max(1.0) as usize;
    net.add_standard_probes(every)?;
    let criterion = PeriodicCriterion::default()
        .tolerance(o.tolerance.unwrap_or(model.solver.convergence_tolerance) * MMHG_PA)
        .max_cycles(o.cycles_max.unwrap_or(model.solver.cycles))
        .measure(o.measure);
    let mut progress = ProgressPrinter::new(model.project_name.clone(), Duration::from_secs(5));
    let (dof_steps0, march) = (dof_steps(&net), Instant::now());
    let report = net.run_periodic_with(criterion, &mut progress)?;
    let march_s = march.elapsed().as_secs_f64();
    let wall = start.elapsed().as_secs_f64();
    let stages = 3.0; // SSP-RK3
    let ns_per_dof_stage = march_s * 1e9 / ((dof_steps(&net) - dof_steps0) * stages);

    let probes = net.probes();
    for (i, name) in net.vessel_names().iter().enumerate() {
        let [inlet, mid, outlet] = [0, 1, 2].map(|k| &probes[3 * i + k]);
        bloodflow1d::io::csv::write_columns(
            out.join(format!("{name}.csv")),
            &[
                "t", "p_in", "p_mid", "p_out", "q_in", "q_mid", "q_out", "a_mid",
            ],
            &[
                &inlet.t,
                &inlet.pressure,
                &mid.pressure,
                &outlet.pressure,
                &inlet.flow,
                &mid.flow,
                &outlet.flow,
                &mid.area,
            ],
        )?;
    }
    let mids: Vec<_> = selected.iter().map(|&i| &probes[3 * i + 1]).collect();
    let svg = out.join("waveforms.svg");
    waveform_plot::plot_waveforms(&svg, &model.project_name, &mids)?;

    let (_, junctions) = net.junction_report();
    println!("model={}", model.project_name);
    println!("vessels={n}");
    println!("junctions={}", net.topology().junctions().len());
    println!("dofs={}", net.degrees_of_freedom());
    println!("degree={}", o.network.degree);
    println!("from_steady={}", o.from_steady);
    println!("newton_iterations={newton_iterations}");
    println!("cycles={}", report.cycles.unwrap_or(0));
    println!(
        "periodic_change_pa={:.6e}",
        report.periodic_change.unwrap_or(f64::NAN)
    );
    println!("periodic_measure={}", o.measure.name());
    // inf: no estimate (a run stopped by the change after two cycles)
    println!(
        "periodic_distance_pa={:.6e}",
        report.periodic_distance.unwrap_or(f64::INFINITY)
    );
    println!("steps={}", net.steps());
    println!(
        "global_step_work_ratio={:.3}",
        net.system().global_step_work_ratio(o.network.cfl)
    );
    println!("junction_max_iterations={}", junctions.iterations);
    if let Some(m) = net.multirate() {
        println!("multirate_levels={}", m.most_levels());
        println!("multirate_work_fraction={:.3}", m.work_fraction());
    }
    println!("junction_max_mass_residual={:.3e}", junctions.mass_residual);
    println!("warnings={}", model.warnings.len());
    for &i in &selected {
        let p = &probes[3 * i + 1].pressure;
        let max = p.iter().cloned().fold(f64::MIN, f64::max);
        let min = p.iter().cloned().fold(f64::MAX, f64::min);
        let name = &net.vessel_names()[i];
        println!("systolic_mid_mmhg_{name}={:.3}", max / MMHG_PA);
        println!("diastolic_mid_mmhg_{name}={:.3}", min / MMHG_PA);
    }
    println!("newton_s={newton_s:.3}");
    println!("ns_per_dof_stage={ns_per_dof_stage:.1}");
    println!("wall_s={wall:.3}");
    eprintln!(
        "wrote {n} CSV files and {} in {}",
        svg.display(),
        out.display()
    );
    Ok(())
}

/// DOFs times vessel steps taken so far.
fn dof_steps(net: &NetworkSolver<f64, OpenBfVesselModel>) -> f64 {
    match net.multirate() {
        Some(m) => m.dof_steps(),
        None => (net.steps() * net.degrees_of_freedom()) as f64,
    }
}

fn main() {
    cli::main_with(parse, run);
}
