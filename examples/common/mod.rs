//! Set-up shared by the examples: the paper's parameters (Table 1, CGS),
//! the paper's "established" model variant, command-line flags and a
//! steady-state driver.

#![allow(dead_code)]

use std::path::PathBuf;
use std::time::Duration;

use bloodflow1d::physics::loss::{
    AnyLoss, ExpansionLoss, LossKind, SegmentLoss, WithLoss, YoungTsai,
};
use bloodflow1d::prelude::*;
use bloodflow1d::solver::ProgressPrinter;
use nalgebra::Matrix2;

pub mod cli;
mod table1;
pub use table1::*;

pub const SAMPLES: usize = 601;

/// The paper's "established 1D" curve: the classical model with R0(z) in the
/// flux but *without* the geometric source (G/ρ) A ∂z√A0 (SPEC section 7).
/// This is not the classical model; it is defined here to show that a user
/// can plug a model of their own into the generic solver.
pub struct Established {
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
    fn reference_radius_derivative(&self, p: &Self::Point) -> f64 {
        self.inner.reference_radius_derivative(p)
    }
    fn density(&self) -> f64 {
        self.inner.density()
    }
    fn wall_friction(&self, u: &State<f64>, p: &Self::Point) -> Option<(f64, [f64; 2])> {
        self.inner.wall_friction(u, p)
    }
}

/// How the steady state is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Newton's method with pseudo-transient continuation ([`SteadySolver`]).
    Newton,
    /// Explicit time marching until the residual is below the tolerance.
    March,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Newton => "newton",
            Method::March => "march",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Options {
    /// Values of the example's own flags (see `parse`), by flag name.
    pub extra: std::collections::BTreeMap<String, String>,
    pub cases: Vec<(String, f64)>,
    pub models: Vec<String>,
    pub gamma: f64,
    pub nu: f64,
    pub elements: usize,
    pub degree: usize,
    pub tolerance: f64,
    pub method: Method,
    /// The stenosis pressure losses to run (`--stenosis-loss`).
    pub losses: Vec<LossKind>,
    pub out: PathBuf,
}

/// An example's own flag: name (without `--`), value placeholder, help.
pub type Flag = (&'static str, &'static str, &'static str);

fn usage_text(extra: &[Flag]) -> String {
    let mut s = format!(
        "usage: {} [--case 23|40|50 | --severity S] \
         [--model classical|extended|extended-consistent|established|both|all] [--gamma G] [--nu NU] \
         [--elements N] [--degree K] [--method newton|march] [--tolerance TOL] \
         [--stenosis-loss none|young-tsai|expansion|all] [--out DIR] [--quick]",
        std::env::args().next().unwrap_or_default()
    );
    for (name, value, _) in extra {
        s += &format!(" [--{name} {value}]");
    }
    s += "\n\n  --case C         the paper's case: 23, 40 or 50 (repeatable)\n\
          \x20 --severity S     any severity in (0, 1) instead\n\
          \x20 --model M        classical, extended, extended-consistent (p = p1 - p2),\n\
          \x20                  established, both (classical and extended) or all\n\
          \x20 --gamma G        profile exponent (default 9)\n\
          \x20 --nu NU          kinematic viscosity in cm^2/s (default 0.04)\n\
          \x20 --elements N     elements (default 100)\n\
          \x20 --degree K       polynomial degree (default 5)\n\
          \x20 --method M       newton (default) or march\n\
          \x20 --tolerance TOL  steady residual per second (default 1e-8 Newton, 1e-6 march)\n\
          \x20 --stenosis-loss L  none (default), young-tsai (the lumped Young–Tsai loss over\n\
          \x20                  the lesion), expansion (the distributed separation loss) or all\n\
          \x20 --out DIR        output folder\n\
          \x20 --quick          coarse mesh, for a smoke test (not converged)\n";
    for (name, value, help) in extra {
        s += &format!("  --{name} {value}  {help}\n");
    }
    s
}

/// Parses the flags shared by the examples and the example's own `extra`
/// flags; `cases`, `model` and `out` are the defaults when the flags are
/// absent.
pub fn parse(
    default_cases: &[&str],
    default_model: &str,
    default_out: &str,
    extra: &[Flag],
) -> Result<Options, String> {
    let mut o = Options {
        extra: Default::default(),
        cases: vec![],
        models: vec![],
        gamma: 9.0,
        nu: NU,
        elements: 100,
        degree: 5,
        tolerance: f64::NAN,
        method: Method::Newton,
        losses: vec![LossKind::None],
        out: PathBuf::from(default_out),
    };
    let mut quick = false;
    let mut model = default_model.to_string();
    let mut args = cli::Args::from_env();
    while let Some(a) = args.next_flag() {
        match a.as_str() {
            "--case" => {
                let c = args.text()?;
                o.cases.push((c.clone(), named_case(&c)?));
            }
            "--severity" => {
                let s = args.number()?;
                o.cases.push((format!("s{s}"), s));
            }
            "--model" => model = args.text()?,
            "--gamma" => o.gamma = args.number()?,
            "--nu" => o.nu = args.number()?,
            "--elements" => o.elements = args.count()?,
            "--degree" => o.degree = args.count()?,
            "--tolerance" => o.tolerance = args.number()?,
            "--method" => {
                o.method = match args.text()?.as_str() {
                    "newton" => Method::Newton,
                    "march" => Method::March,
                    other => {
                        return Err(format!("--method must be newton or march, not `{other}`"));
                    }
                }
            }
            "--stenosis-loss" => {
                o.losses = match args.text()?.as_str() {
                    "all" => LossKind::ALL.to_vec(),
                    v => vec![v.parse().map_err(|_| {
                        format!(
                            "--stenosis-loss must be none, young-tsai, expansion or all, not `{v}`"
                        )
                    })?],
                };
            }
            "--out" => o.out = PathBuf::from(args.text()?),
            "--quick" => quick = true,
            "--help" | "-h" => {
                println!("{}", usage_text(extra));
                std::process::exit(0)
            }
            other => match extra.iter().find(|f| other == format!("--{}", f.0)) {
                Some((name, _, _)) => {
                    let v = args.text()?;
                    o.extra.insert(name.to_string(), v);
                }
                None => return Err(args.unknown()),
            },
        }
    }
    if o.cases.is_empty() {
        for c in default_cases {
            o.cases.push((c.to_string(), named_case(c)?));
        }
    }
    o.models = match model.as_str() {
        "both" => vec!["classical".into(), "extended".into()],
        "all" => vec!["classical".into(), "extended".into(), "established".into()],
        "classical" | "extended" | "extended-consistent" | "established" => vec![model],
        other => {
            return Err(format!(
                "--model must be classical, extended, extended-consistent, established, both \
                 or all, not `{other}`"
            ));
        }
    };
    if o.tolerance.is_nan() {
        // residual (relative change per second) at which a run counts as steady
        o.tolerance = match o.method {
            Method::Newton => 1e-8,
            Method::March => 1e-6,
        };
    }
    if quick {
        // A smoke test of the whole pipeline (CI), not a converged answer.
        o.elements = 20;
        o.degree = 2;
        if o.method == Method::March {
            o.tolerance = 1e-3;
        }
        eprintln!(
            "--quick: coarse mesh (and for marching a loose tolerance); results are NOT converged"
        );
    }
    cli::output_dir(&o.out)?;
    Ok(o)
}

/// Severity of the paper's named cases ("23" means Rmin = 0.1394 cm).
pub fn case_severity(case: &str) -> Option<f64> {
    match case {
        "23" => Some(1.0 - 0.1394 / RMAX),
        "40" => Some(0.40),
        "50" => Some(0.50),
        _ => None,
    }
}

fn named_case(case: &str) -> Result<f64, String> {
    case_severity(case).ok_or_else(|| format!("--case must be 23, 40 or 50, not `{case}`"))
}

pub fn vessel(severity: f64, o: &Options) -> Result<PaperVessel, Error> {
    Vessel::new(
        PaperStenosis::new(LENGTH, RMAX, severity)?,
        SqrtAreaWall::thin_shell(H, E, SIGMA, RMAX, 0.0)?,
        PowerLawProfile::from_gamma(o.gamma)?,
        Fluid::new(RHO, o.nu)?,
    )
}

/// The models the examples choose from at run time: the shipped ones and
/// the paper's "established" variant. With a stenosis loss
/// (`--stenosis-loss`) they run as `WithLoss<BaseModel, AnyLoss>`; without
/// one as the `BaseModel` itself, whose right-hand side is evaluated in
/// vectorised batches (docs/performance.md).
pub type BaseModel = AnyModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// `model`, or `model<sep><loss>` with a stenosis loss: run labels, file
/// names and output keys.
pub fn with_loss(model: &str, loss: LossKind, sep: &str) -> String {
    match loss {
        LossKind::None => model.to_string(),
        l => format!("{model}{sep}{}", l.name()),
    }
}

/// Where the paper's stenosis narrows the lumen by more than 1 % of its
/// deepest narrowing: exp(-50 g^4) >= 0.01 (SPEC section 6), found by
/// bisection on either side of the throat.
pub fn lesion(severity: f64) -> Result<(f64, f64), Error> {
    let g = PaperStenosis::new(LENGTH, RMAX, severity)?;
    let narrowing = |z: f64| (RMAX - g.radius(z)) / (severity * RMAX) - 0.01;
    let (throat, _) = (0..=6000)
        .map(|i| i as f64 * LENGTH / 6000.0)
        .map(|z| (z, g.radius(z)))
        .fold((0.0, f64::MAX), |a, b| if b.1 < a.1 { b } else { a });
    let bisect = |mut inside: f64, mut outside: f64| {
        for _ in 0..60 {
            let m = 0.5 * (inside + outside);
            if narrowing(m) >= 0.0 {
                inside = m;
            } else {
                outside = m;
            }
        }
        0.5 * (inside + outside)
    };
    Ok((bisect(throat, 0.0), bisect(throat, LENGTH)))
}

/// The loss `kind` on the case of the given severity. The lumped
/// Young–Tsai loss takes D0 = 2 Rmax, D1 = 2 Rmin and the lesion of
/// [`lesion`] (spread over that range with its ends moved to the nearest
/// element interfaces, so that the quadrature integrates the whole ΔP);
/// the distributed loss has
/// K = α of the profile.
pub fn loss(kind: LossKind, severity: f64, o: &Options) -> Result<AnyLoss<f64>, Error> {
    let v = vessel(severity, o)?;
    Ok(match kind {
        LossKind::None => AnyLoss::None,
        LossKind::Expansion => AnyLoss::Expansion(ExpansionLoss::of_closure(&v.closure)),
        LossKind::YoungTsai => {
            let h = LENGTH / o.elements as f64;
            let (z0, z1) = lesion(severity)?;
            let law = YoungTsai::new(2.0 * RMAX, 2.0 * (1.0 - severity) * RMAX, z1 - z0)?;
            // the law keeps the lesion's length; only the range it is spread
            // over snaps to the mesh
            let (s0, s1) = ((z0 / h).round() * h, (z1 / h).round() * h);
            AnyLoss::Segment(SegmentLoss::new(law, &v.fluid).over(s0, s1.min(LENGTH))?)
        }
    })
}

/// The model `name` ("classical", "extended", "extended-consistent" or
/// "established") on the case of the given severity.
pub fn base_model(name: &str, severity: f64, o: &Options) -> Result<BaseModel, Error> {
    let v = vessel(severity, o)?;
    Ok(if name == "established" {
        let friction = v.friction_coefficient();
        AnyModel::Custom(std::sync::Arc::new(Established {
            inner: ClassicalModel::new(v),
            friction,
        }))
    } else {
        name.parse::<ModelKind>()?.build(v)
    })
}

/// What an example does with a solver at its steady state, for whichever
/// model type ran.
pub trait Visit {
    type Output;
    fn visit<M: Model<f64>>(
        &self,
        solver: &mut Solver<f64, M>,
        report: &RunReport<f64>,
    ) -> Result<Self::Output, Error>;
}

/// Runs `model_name` ("classical", "extended", "extended-consistent" or
/// "established") with the stenosis loss `loss` on the case of the given
/// severity to its steady state, and hands the solver to `visitor`.
pub fn steady<V: Visit>(
    model_name: &str,
    case: &str,
    severity: f64,
    loss: LossKind,
    o: &Options,
    visitor: &V,
) -> Result<V::Output, Error> {
    let base = base_model(model_name, severity, o)?;
    match loss {
        LossKind::None => run(base, case, loss, o, visitor),
        kind => run(
            WithLoss::new(base, self::loss(kind, severity, o)?)?,
            case,
            loss,
            o,
            visitor,
        ),
    }
}

fn run<M: Model<f64>, V: Visit>(
    model: M,
    case: &str,
    loss: LossKind,
    o: &Options,
    visitor: &V,
) -> Result<V::Output, Error> {
    let name = with_loss(model.name(), loss, " + ");
    let mut solver = SolverBuilder::new(model)
        .elements(o.elements)
        .degree(o.degree)
        .inlet(BoundaryCondition::poiseuille_peak_velocity(PEAK_VELOCITY))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()?;
    let report = match o.method {
        Method::March => {
            let mut progress =
                ProgressPrinter::new(format!("{name} {case}%"), Duration::from_secs(5));
            solver.run_to_steady_with(
                SteadyCriterion::default()
                    .tolerance(o.tolerance)
                    .max_time(20.0),
                &mut progress,
            )?
        }
        Method::Newton => {
            let r = SteadySolver::with_tolerance(o.tolerance)?.solve(&mut solver)?;
            eprintln!(
                "[{name} {case}%] Newton: {} iterations, residual {:.2e}, {:.1} ms",
                r.iterations,
                r.residual,
                r.wall.as_secs_f64() * 1e3
            );
            let mut report =
                RunReport::new(solver.time(), r.iterations, r.wall, StopReason::Reached);
            report.residual = Some(r.residual);
            report
        }
    };
    visitor.visit(&mut solver, &report)
}
