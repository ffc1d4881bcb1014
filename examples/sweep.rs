//! A parameter sweep of steady stenosis cases on all cores
//! (`solver::sweep`): the paper's stenosis shape with severity s in
//! [0.2, 0.7], the lesion stretched by a factor f in [0.75, 1.25] (vessel
//! length 6 f cm) and the mean inflow velocity U in [10, 40] cm/s, on a
//! grid of cases with U varying fastest, each row run back on the next
//! (a serpentine), so that consecutive cases are close (warm starts).
//!
//! ```text
//! cargo run --release --example sweep -- [--cases N] [--threads T]
//!     [--degree K] [--elements E] [--model classical|extended]
//!     [--no-warm-start] [--no-reuse] [--compare M] [--out DIR]
//! ```
//!
//! Each case is built (vessel, solver from a uniform flow at A0) and solved
//! by Newton's method with the default settings; the sweep reports its
//! wall time and writes `DIR/sweep.csv` (severity, stretch, inflow, p(0),
//! p(L), Newton iterations, one line per case in input order). Prints
//! `key=value` lines: `cases=`, `failures=`, `threads=`, `wall_s=`,
//! `per_case_ms=` (wall time × threads / cases), `iterations_mean=`.
//!
//! `--compare M` also times the first M cases five ways (1 thread without
//! pattern reuse and warm starts, with reuse only, with warm starts only,
//! with both; 2 threads with both; the faster of two runs each) and prints `compare_<way>_s=`, `reuse_gain=`, `warm_start_gain=`
//! and `parallel_efficiency=` (the 1-thread time over twice the 2-thread
//! time).

#[path = "common/cli.rs"]
mod cli;

use std::path::PathBuf;
use std::time::Instant;

use bloodflow1d::prelude::*;
use bloodflow1d::solver::sweep::Sweep;

const HELP: &str = "sweep: steady stenosis cases in parallel

flags:
  --cases N         number of cases (default 10000; a grid of severity x stretch x inflow)
  --threads T       threads (default: all cores)
  --degree K        polynomial degree (default 1, the paper's)
  --elements E      elements (default 100, the paper's)
  --model M         classical or extended (default extended)
  --no-warm-start   start every case from its own initial condition
  --no-reuse        analyse the Jacobian's pattern afresh for every case
  --compare M       also time the first M cases with and without the savings
  --out DIR         output directory (default out/sweep)
  --help            this text";

struct Options {
    cases: usize,
    threads: Option<usize>,
    degree: usize,
    elements: usize,
    model: ModelKind,
    warm_start: bool,
    reuse: bool,
    compare: Option<usize>,
    out: PathBuf,
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        cases: 10_000,
        threads: None,
        degree: 1,
        elements: 100,
        model: ModelKind::Extended,
        warm_start: true,
        reuse: true,
        compare: None,
        out: PathBuf::from("out/sweep"),
    };
    let mut args = cli::Args::from_env();
    while let Some(a) = args.next_flag() {
        match a.as_str() {
            "--cases" => o.cases = args.count()?,
            "--threads" => o.threads = Some(args.count()?),
            "--degree" => o.degree = args.count()?,
            "--elements" => o.elements = args.count()?,
            "--model" => o.model = args.parsed()?,
            "--no-warm-start" => o.warm_start = false,
            "--no-reuse" => o.reuse = false,
            "--compare" => o.compare = Some(args.count()?),
            "--out" => o.out = PathBuf::from(args.text()?),
            "--help" | "-h" => {
                println!("{HELP}");
                std::process::exit(0)
            }
            _ => return Err(args.unknown()),
        }
    }
    if o.cases == 0 || o.compare == Some(0) || o.threads == Some(0) {
        return Err("--cases, --compare and --threads need at least 1".into());
    }
    cli::output_dir(&o.out)?;
    Ok(o)
}

/// One case: severity, lesion stretch, mean inflow velocity [cm/s].
#[derive(Debug, Clone, Copy)]
struct Case {
    severity: f64,
    stretch: f64,
    velocity: f64,
}

/// The grid sizes (stretches, severities, velocities) of `n` cases: the
/// factorisation of n into three sizes closest to a cube (25 × 20 × 20 for
/// 10⁴), or, where n has none near one, a cube of ⌈n^(1/3)⌉ whose last
/// plane is cut short.
fn sizes(n: usize) -> [usize; 3] {
    let mut best = None;
    for a in (1..=n).filter(|a| n.is_multiple_of(*a)) {
        for b in (1..=n / a).filter(|b| (n / a).is_multiple_of(*b)) {
            let c = n / (a * b);
            let spread = a.max(b).max(c) as f64 / a.min(b).min(c) as f64;
            if best.is_none_or(|(s, _)| spread < s) {
                best = Some((spread, [c, b, a]));
            }
        }
    }
    match best {
        Some((spread, sizes)) if spread <= 2.0 => sizes,
        _ => [(n as f64).cbrt().ceil() as usize; 3],
    }
}

/// `n` cases on a grid, the inflow varying fastest.
fn grid(n: usize) -> Vec<Case> {
    let [ns, nj, nk] = sizes(n);
    let at = |i: usize, side: usize, lo: f64, hi: f64| {
        if side == 1 {
            lo
        } else {
            lo + (hi - lo) * i as f64 / (side - 1) as f64
        }
    };
    // each inner loop runs back on the next row (a serpentine), so that
    // consecutive cases are always neighbours
    let mut cases = Vec::with_capacity(ns * nj * nk);
    for i in 0..ns {
        for jj in 0..nj {
            let j = if i.is_multiple_of(2) { jj } else { nj - 1 - jj };
            for kk in 0..nk {
                let k = if (i * nj + jj).is_multiple_of(2) {
                    kk
                } else {
                    nk - 1 - kk
                };
                cases.push(Case {
                    stretch: at(i, ns, 0.75, 1.25),
                    severity: at(j, nj, 0.2, 0.7),
                    velocity: at(k, nk, 10.0, 40.0),
                });
            }
        }
    }
    cases.truncate(n);
    cases
}

/// The model of every case, chosen with `--model`.
type Model = AnyModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// The solver of one case (SPEC §6 parameters, CGS).
fn build(c: &Case, o: &Options) -> Result<Solver<f64, Model>, Error> {
    let vessel = Vessel::new(
        PaperStenosis::with_length_scale(6.0 * c.stretch, 0.18, c.severity, c.stretch)?,
        SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
        PowerLawProfile::from_gamma(9.0)?,
        Fluid::new(1.055, 0.04)?,
    )?;
    let q = std::f64::consts::PI * 0.18f64.powi(2) * c.velocity;
    SolverBuilder::new(o.model.build(vessel))
        .elements(o.elements)
        .degree(o.degree)
        .initial_condition(InitialCondition::UniformFlow(q))
        .inlet(BoundaryCondition::flow(q))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
}

/// (p(0), p(L), Newton iterations) of a solved case.
type Row = (f64, f64, usize);

fn sweep(
    o: &Options,
    cases: &[Case],
    sweep: Sweep,
) -> Result<(Vec<Result<Row, Error>>, f64), Error> {
    let started = Instant::now();
    let results = sweep.steady(
        cases,
        |c| build(c, o),
        |c, s, report| {
            Ok((
                s.evaluate(0.0)?.pressure,
                s.evaluate(6.0 * c.stretch)?.pressure,
                report.iterations,
            ))
        },
    )?;
    Ok((results, started.elapsed().as_secs_f64()))
}

/// Chunks of 64 cases, or fewer for small sweeps (at least 4 chunks per
/// thread).
fn settings(cases: usize, threads: usize, warm: bool, reuse: bool) -> Sweep {
    Sweep::new()
        .warm_start(warm)
        .reuse_pattern(reuse)
        .threads(threads)
        .chunk((cases / (4 * threads)).clamp(1, 64))
}

fn run(o: &Options) -> Result<(), Error> {
    std::fs::create_dir_all(&o.out)?;
    let cases = grid(o.cases);
    let total = cases.len();
    let step = (total / 20).max(1);
    let progress = move |done: usize, total: usize| {
        if done.is_multiple_of(step) || done == total {
            eprint!("\r{done}/{total} cases");
            if done == total {
                eprintln!();
            }
        }
    };
    let threads = o
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let (results, wall) = sweep(
        o,
        &cases,
        settings(total, threads, o.warm_start, o.reuse).progress(progress),
    )?;
    let mut csv = String::from("severity,stretch,velocity,p_inlet,p_outlet,iterations\n");
    let (mut failures, mut iterations) = (0usize, 0usize);
    for (c, r) in cases.iter().zip(&results) {
        match r {
            Ok((p0, pl, its)) => {
                iterations += its;
                csv += &format!(
                    "{:.6},{:.6},{:.6},{p0:.10e},{pl:.10e},{its}\n",
                    c.severity, c.stretch, c.velocity
                );
            }
            Err(e) => {
                failures += 1;
                eprintln!("case {c:?}: {e}");
                csv += &format!("{:.6},{:.6},{:.6},,,\n", c.severity, c.stretch, c.velocity);
            }
        }
    }
    std::fs::write(o.out.join("sweep.csv"), csv)?;
    println!("cases={total}");
    println!("failures={failures}");
    println!("threads={threads}");
    println!("model={}", o.model.name());
    println!("degree={}", o.degree);
    println!("elements={}", o.elements);
    println!("warm_start={}", o.warm_start);
    println!("reuse_pattern={}", o.reuse);
    println!("wall_s={wall:.3}");
    println!(
        "per_case_ms={:.3}",
        wall * threads as f64 / total as f64 * 1e3
    );
    println!(
        "iterations_mean={:.2}",
        iterations as f64 / (total - failures).max(1) as f64
    );
    if let Some(m) = o.compare {
        let subset = &cases[..m.min(total)];
        // the faster of two runs: the first run of a process also pays for
        // warming the allocator and the caches
        let time = |threads: usize, warm: bool, reuse: bool| -> Result<f64, Error> {
            let once = || sweep(o, subset, settings(subset.len(), threads, warm, reuse));
            Ok(once()?.1.min(once()?.1))
        };
        let plain = time(1, false, false)?;
        let reuse = time(1, false, true)?;
        let both = time(1, true, true)?;
        let warm_only = time(1, true, false)?;
        let parallel = time(2, true, true)?;
        println!("compare_cases={}", subset.len());
        println!("compare_1_thread_s={plain:.3}");
        println!("compare_1_thread_reuse_s={reuse:.3}");
        println!("compare_1_thread_warm_s={warm_only:.3}");
        println!("compare_1_thread_reuse_warm_s={both:.3}");
        println!("compare_2_threads_reuse_warm_s={parallel:.3}");
        println!("reuse_gain={:.3}", plain / reuse);
        println!("warm_start_gain={:.3}", reuse / both);
        println!("parallel_efficiency={:.3}", both / (2.0 * parallel));
    }
    Ok(())
}

fn main() {
    cli::main_with(parse, run);
}
