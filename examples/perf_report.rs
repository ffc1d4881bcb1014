//! Performance figures as `key=value` lines (see docs/performance.md).
//!
//! `cargo run --release --example perf_report`
//!
//! * `ns_per_dof_stage`: wall time of one right-hand-side evaluation (one
//!   RK stage) of the extended model on the paper's 50 % stenosis, divided by
//!   the number of degrees of freedom N (k+1) 2, for k = 2, N = 1000; median of
//!   repeated runs, with the default quadrature (max(k + 2, ⌈3k/2⌉) Gauss
//!   points) and the instruction set detected at run time. Also printed per k
//!   for k = 1..4 (`ns_per_dof_stage_k1`, ...), for the baseline instruction
//!   set in the same process (`ns_per_dof_stage_baseline_k1`, ...; the
//!   results are bitwise the same), and with the former default of 2k + 3
//!   points (`ns_per_dof_stage_2k3_k1`, ...).
//! * `ns_per_dof_stage_<any_model|with_loss|vessel_model>` and
//!   `<..>_ratio`: the same (k = 2) with the model chosen at run time (an
//!   `AnyModel`), a `WithLoss` without a loss, and a `VesselModel` (both,
//!   and a shared geometry), and each one's ratio to the concrete
//!   `ExtendedModel`: the median of three runs of each, alternated.
//! * `paper_settings_ms`: the 50 % extended case at the settings of the
//!   paper's published code (P1, N = 100, 12 Gauss points, fixed dt = 1e-5,
//!   100 001 SSP-RK3 steps).
//! * `march_ms`: time-marching the 50 % extended case to its steady state
//!   (residual 1e-6 per second) at the example's default resolution (N = 100, P5).
//! * `newton_ms`: the Newton steady solve (`SteadySolver`) of the same case
//!   from rest to the same residual (fastest of 5 solves), and `speedup` =
//!   `march_ms / newton_ms`.
//! * `peak_rss_kib`: peak resident set size of this process (Linux).
//!
//! `cargo run --release --example perf_report -- --quick` skips the two long runs.

mod common;

use std::time::Instant;

use bloodflow1d::numerics::dg::InstructionSet;
use bloodflow1d::numerics::time::SemiDiscretization;
use bloodflow1d::physics::loss::{AnyLoss, WithLoss};
use bloodflow1d::prelude::*;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// How to set up the kernel timing.
#[derive(Clone, Copy)]
struct Kernel {
    degree: usize,
    quadrature_points: Option<usize>,
    instruction_set: InstructionSet,
}

impl Kernel {
    /// Default quadrature and the detected instruction set.
    fn new(degree: usize) -> Self {
        Self {
            degree,
            quadrature_points: None,
            instruction_set: InstructionSet::Detect,
        }
    }
}

/// Median wall time of one RHS evaluation per degree of freedom, in ns,
/// of the extended model.
fn ns_per_dof_stage(elements: usize, kernel: Kernel) -> Result<f64, Error> {
    ns_per_dof_stage_of(ExtendedModel::new(stenosis()?), elements, kernel)
}

/// The same for any model of the case.
fn ns_per_dof_stage_of<M: Model<f64> + Send + Sync>(
    model: M,
    elements: usize,
    kernel: Kernel,
) -> Result<f64, Error> {
    let builder = SolverBuilder::new(model)
        .elements(elements)
        .degree(kernel.degree)
        .initial_condition(InitialCondition::UniformFlow(2.29))
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0));
    let builder = match kernel.quadrature_points {
        Some(n) => builder.quadrature_points(n),
        None => builder,
    };
    let mut solver = builder.build()?;
    solver
        .system_mut()
        .operator_mut()
        .set_instruction_set(kernel.instruction_set);
    solver.advance_steps(10)?;
    let dofs = solver.degrees_of_freedom();
    let u = solver.coefficients().to_vec();
    let t = solver.time();
    let op = solver.system_mut();
    let mut full = vec![0.0; op.len()];
    full[..u.len()].copy_from_slice(&u);
    let mut du = vec![0.0; op.len()];
    let reps = (2_000_000 / dofs).max(5);
    let mut samples = Vec::new();
    for _ in 0..15 {
        let start = Instant::now();
        for _ in 0..reps {
            op.rhs(t, &full, &mut du)?;
        }
        samples.push(start.elapsed().as_nanos() as f64 / (reps * dofs) as f64);
    }
    std::hint::black_box(&du);
    Ok(median(samples))
}

fn stenosis() -> Result<common::PaperVessel, Error> {
    Vessel::new(
        PaperStenosis::new(6.0, 0.18, 0.5)?,
        SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
        PowerLawProfile::from_gamma(9.0)?,
        Fluid::new(1.055, 0.04)?,
    )
}

/// The paper's code settings: P1, N = 100, 12 Gauss points, dt = 1e-5, 100 001 steps.
fn paper_settings_ms() -> Result<(f64, f64), Error> {
    let mut s = SolverBuilder::new(ExtendedModel::new(stenosis()?))
        .elements(100)
        .degree(1)
        .quadrature_points(12)
        .fixed_time_step(1e-5)
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()?;
    let start = Instant::now();
    s.advance_steps(100_001)?;
    Ok((
        start.elapsed().as_secs_f64() * 1e3,
        s.evaluate(0.0)?.pressure,
    ))
}

type Extended = ExtendedModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// The 50 % extended case at the example's default resolution, at rest.
fn default_resolution() -> Result<Solver<f64, Extended>, Error> {
    SolverBuilder::new(ExtendedModel::new(stenosis()?))
        .elements(100)
        .degree(5)
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
}

/// Time-marching to the steady state at the example's default resolution.
fn march_ms() -> Result<(f64, f64), Error> {
    let mut s = default_resolution()?;
    let report = s.run_to_steady(SteadyCriterion::default().tolerance(1e-6).max_time(20.0))?;
    Ok((report.wall.as_secs_f64() * 1e3, s.evaluate(0.0)?.pressure))
}

/// The Newton steady solve of the same case, from rest, to the same
/// residual: the fastest of 5 solves.
fn newton_ms() -> Result<(f64, f64, usize), Error> {
    let mut best = f64::INFINITY;
    let mut result = (0.0, 0);
    for _ in 0..5 {
        let mut s = default_resolution()?;
        let r = SteadySolver::with_tolerance(1e-6)?.solve(&mut s)?;
        best = best.min(r.wall.as_secs_f64() * 1e3);
        result = (s.evaluate(0.0)?.pressure, r.iterations);
    }
    Ok((best, result.0, result.1))
}

fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

const HELP: &str = "perf_report: performance figures as key=value lines (docs/performance.md)

flags:
  --quick   the kernel timings only (skips the paper-settings, Newton and march runs)
  --help    this text";

fn parse() -> Result<bool, String> {
    let mut quick = false;
    let mut args = common::cli::Args::from_env();
    while let Some(a) = args.next_flag() {
        match a.as_str() {
            "--quick" => quick = true,
            "--help" | "-h" => {
                println!("{HELP}");
                std::process::exit(0)
            }
            _ => return Err(args.unknown()),
        }
    }
    Ok(quick)
}

fn main() {
    common::cli::main_with(parse, |&quick| report(quick));
}

fn report(quick: bool) -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "ns_per_dof_stage={:.2}",
        ns_per_dof_stage(1000, Kernel::new(2))?
    );
    for k in 1..=4 {
        let fast = ns_per_dof_stage(1000, Kernel::new(k))?;
        let baseline = ns_per_dof_stage(
            1000,
            Kernel {
                instruction_set: InstructionSet::Baseline,
                ..Kernel::new(k)
            },
        )?;
        let over = ns_per_dof_stage(
            1000,
            Kernel {
                quadrature_points: Some(2 * k + 3),
                ..Kernel::new(k)
            },
        )?;
        println!("ns_per_dof_stage_k{k}={fast:.2}");
        println!("ns_per_dof_stage_baseline_k{k}={baseline:.2}");
        println!("ns_per_dof_stage_2k3_k{k}={over:.2}");
    }
    // the cost of choosing the physics at run time: the same case as an
    // AnyModel (the model chosen), a WithLoss without a loss (the loss
    // chosen) and a VesselModel (both, and the geometry), each against the
    // concrete model, alternated
    let (mut concrete, mut chosen) = (Vec::new(), vec![Vec::new(); 3]);
    for _ in 0..3 {
        concrete.push(ns_per_dof_stage(1000, Kernel::new(2))?);
        let any = ModelKind::Extended.build(stenosis()?);
        chosen[0].push(ns_per_dof_stage_of(any, 1000, Kernel::new(2))?);
        let lossless = WithLoss::new(ExtendedModel::new(stenosis()?), AnyLoss::None)?;
        chosen[1].push(ns_per_dof_stage_of(lossless, 1000, Kernel::new(2))?);
        let vessel_model = VesselModel::extended(stenosis()?);
        chosen[2].push(ns_per_dof_stage_of(vessel_model, 1000, Kernel::new(2))?);
    }
    let concrete = median(concrete);
    for (name, times) in ["any_model", "with_loss", "vessel_model"]
        .iter()
        .zip(chosen)
    {
        let t = median(times);
        println!("ns_per_dof_stage_{name}={t:.2}");
        println!("{name}_ratio={:.3}", t / concrete);
    }
    if !quick {
        let (ms, p0) = paper_settings_ms()?;
        println!("paper_settings_ms={ms:.0}");
        println!("paper_settings_p0={p0:.4}");
        let (newton, p0n, its) = newton_ms()?;
        println!("newton_ms={newton:.1}");
        println!("newton_iterations={its}");
        println!("newton_p0={p0n:.4}");
        let (march, p0) = march_ms()?;
        println!("march_ms={march:.0}");
        println!("march_p0={p0:.4}");
        println!("speedup={:.0}", march / newton);
    }
    if let Some(kib) = peak_rss_kib() {
        println!("peak_rss_kib={kib}");
    }
    Ok(())
}
