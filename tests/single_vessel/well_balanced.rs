//! Issue 12: the well-balanced DG scheme. States at rest (Q = 0, p1
//! constant) stay at rest to round-off in the paper's stenoses, for both
//! models and k = 0..4, and at junctions of vessels with steps in R0 and in
//! wall stiffness; a small pulse over the stenosis at rest is computed on a
//! coarse mesh as on a fine one; the steady Newton solver converges with
//! the scheme. The plain scheme is run beside it to show what it fixes.

use crate::common;

use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver, TimeStepping};
use common::cases::{self, RHO};
use proptest::prelude::*;

/// The pressure at rest of most tests (dyn/cm²): p1 = 1e4, not p_ext, so
/// that the state is not simply A = A0.
const P_REST: f64 = 1.0e4;

/// Wave speed at the reference area of the paper's inlet.
fn inlet_wave_speed<M: Model<f64>>(m: &M) -> (f64, f64) {
    let p = m.point(0.0);
    let a0 = m.reference_area(&p);
    let [_, c0] = m.eigenvalues(&State::new(a0, 0.0), &p);
    (a0, c0)
}

/// How far a run moved from its initial steady state of flow `q`:
/// (max |Q - q| / (A0 c0), max |p1(t) - p1(0)| / (ρ c0²)) over the samples.
fn departure(
    before: &[Sample<f64>],
    after: &[Sample<f64>],
    a0: f64,
    c0: f64,
    q: f64,
) -> (f64, f64) {
    let (mut dq, mut dp) = (0.0f64, 0.0f64);
    for (b, a) in before.iter().zip(after) {
        dq = dq.max((a.flow - q).abs() / (a0 * c0));
        dp = dp.max((a.pressure - b.pressure).abs() / (RHO * c0 * c0));
    }
    (dq, dp)
}

/// The departure from rest at the pressure `p_rest` after `steps` steps
/// (Q = 0 at the inlet, p = p_rest at the outlet), at 8 points per element.
fn at_rest<M: Model<f64> + 'static>(
    model: M,
    degree: usize,
    elements: usize,
    steps: usize,
    scheme: Scheme,
    p_rest: f64,
) -> (f64, f64) {
    let solver = common::solvers::rest_builder(model, elements, degree, p_rest).scheme(scheme);
    departure_after(solver.build().unwrap(), steps, 0.0)
}

/// The departure of a solver's state from its initial one after `steps`
/// steps, at 8 points per element, for the steady flow `q`.
fn departure_after<M: Model<f64>>(mut solver: Solver<f64, M>, steps: usize, q: f64) -> (f64, f64) {
    let points = 8 * solver.system().operator().mesh().elements();
    let before = solver.sample(points).unwrap();
    solver.advance_steps(steps).unwrap();
    let after = solver.sample(points).unwrap();
    let (a0, c0) = inlet_wave_speed(solver.model());
    departure(&before, &after, a0, c0, q)
}

/// Acceptance: after 10⁴ steps on the paper's mesh (N = 100) the 23, 40 and
/// 50 % stenoses at rest keep max |Q| and max |Δp1| below 1e-12 of A0 c0
/// and ρ c0², for both models and k = 0..4. The plain scheme does not.
#[test]
fn the_papers_stenoses_stay_at_rest() {
    for severity in [0.2256, 0.4, 0.5] {
        let vessel = cases::stenosis(severity, 9.0);
        for k in 0..=4 {
            let models = [
                AnyModel::Classical(ClassicalModel::new(vessel.clone())),
                AnyModel::Extended(ExtendedModel::new(vessel.clone())),
            ];
            for model in models {
                let name = model.name().to_string();
                let (dq, dp) = at_rest(model, k, 100, 10_000, Scheme::WellBalanced, P_REST);
                eprintln!("{severity} {name} k={k}: |Q| {dq:.2e}, |dp| {dp:.2e}");
                assert!(
                    dq <= 1e-12 && dp <= 1e-12,
                    "{severity} {name} k={k}: {dq:e} {dp:e}"
                );
            }
        }
    }
    // the plain scheme at the paper's resolution: spurious flows of 1 %
    let plain = at_rest(
        ExtendedModel::new(cases::stenosis(0.5, 9.0)),
        1,
        100,
        10_000,
        Scheme::Plain,
        P_REST,
    );
    eprintln!(
        "plain 0.5 extended k=1: |Q| {:.2e}, |dp| {:.2e}",
        plain.0, plain.1
    );
    assert!(plain.0 > 1e-3, "{plain:?}");
}

/// Three vessels joined 1→1: a step down in R0 (0.18 → 0.12 cm), then a
/// step up into the paper's 50 % stenosis with a wall three times stiffer.
/// Returns the departure from rest after `steps` steps.
fn network_at_rest(
    extended: bool,
    degree: usize,
    steps: usize,
    scheme: Scheme,
    stepping: TimeStepping,
) -> (f64, f64) {
    let fluid = Fluid::new(RHO, 0.04).unwrap();
    let g = 1.0e6;
    let model = |geometry: Box<dyn Geometry<f64> + Send + Sync>, stiffness: f64| {
        let v = Vessel::new(
            geometry,
            SqrtAreaWall::new(stiffness, 0.0).unwrap(),
            PowerLawProfile::from_gamma(9.0).unwrap(),
            fluid,
        )
        .unwrap();
        if extended {
            AnyModel::Extended(ExtendedModel::new(v))
        } else {
            AnyModel::Classical(ClassicalModel::new(v))
        }
    };
    let vessel = |m, n| {
        SolverBuilder::new(m)
            .degree(degree)
            .elements(n)
            .scheme(scheme)
            .initial_condition(InitialCondition::RestAt(P_REST))
    };
    let mut net = NetworkBuilder::new();
    net.time_stepping(stepping);
    let wide = net.add_vessel(
        "wide",
        vessel(model(Box::new(Uniform::new(2.0, 0.18).unwrap()), g), 20)
            .inlet(BoundaryCondition::flow(0.0)),
    );
    let narrow = net.add_vessel(
        "narrow",
        vessel(model(Box::new(Uniform::new(2.0, 0.12).unwrap()), g), 20),
    );
    let stenosis = net.add_vessel(
        "stenosis",
        vessel(
            model(
                Box::new(PaperStenosis::new(6.0, 0.18, 0.5).unwrap()),
                3.0 * g,
            ),
            60,
        )
        .outlet(BoundaryCondition::pressure(P_REST)),
    );
    net.join([wide.outlet(), narrow.inlet()]);
    net.join([narrow.outlet(), stenosis.inlet()]);
    let mut solver = net.build().unwrap();
    let sample = |s: &NetworkSolver<f64, _>| {
        let lengths = [2.0, 2.0, 6.0];
        (0..3)
            .flat_map(|i| (0..=80).map(move |j| s.evaluate(i, lengths[i] * j as f64 / 80.0)))
            .collect::<Result<Vec<_>, _>>()
            .unwrap()
    };
    let before = sample(&solver);
    solver.advance_steps(steps).unwrap();
    let after = sample(&solver);
    let a0 = std::f64::consts::PI * 0.18 * 0.18;
    let c0 = (g * a0.sqrt() / (2.0 * RHO)).sqrt();
    departure(&before, &after, a0, c0, 0.0)
}

/// Acceptance: junctions of vessels with different A0 and stiffness at
/// rest stay at rest to 1e-12 (10⁴ steps, both models, k = 0..4).
#[test]
fn junctions_of_different_vessels_stay_at_rest() {
    for extended in [false, true] {
        for k in 0..=4 {
            let (dq, dp) = network_at_rest(
                extended,
                k,
                10_000,
                Scheme::WellBalanced,
                TimeStepping::Global,
            );
            eprintln!("network extended={extended} k={k}: |Q| {dq:.2e}, |dp| {dp:.2e}");
            assert!(dq <= 1e-12 && dp <= 1e-12, "k={k}: {dq:e} {dp:e}");
        }
    }
    // multirate stepping interpolates the junction traces between levels
    let multirate = TimeStepping::Multirate { max_levels: 4 };
    for k in [1, 3] {
        let (dq, dp) = network_at_rest(true, k, 2_000, Scheme::WellBalanced, multirate);
        eprintln!("network multirate k={k}: |Q| {dq:.2e}, |dp| {dp:.2e}");
        assert!(dq <= 1e-12 && dp <= 1e-12, "multirate k={k}: {dq:e} {dp:e}");
    }
    let plain = network_at_rest(false, 1, 10_000, Scheme::Plain, TimeStepping::Global);
    eprintln!(
        "network plain k=1: |Q| {:.2e}, |dp| {:.2e}",
        plain.0, plain.1
    );
    assert!(plain.0 > 1e-3, "{plain:?}");
}

/// The pressure perturbation over the state at rest, in units of the
/// pulse's amplitude 1e-5 ρ c0², at t = 2.4 ms (after the right-going half
/// of a pulse started at z = 1.5 cm has crossed the 50 % stenosis' throat),
/// at 601 points. The perturbation is measured against the same scheme's
/// projected state at rest.
fn pulse(scheme: Scheme, k: usize, n: usize) -> Vec<f64> {
    let model = ClassicalModel::new(cases::stenosis(0.5, 9.0));
    let (_, c0) = inlet_wave_speed(&model);
    let amplitude = 1e-5 * RHO * c0 * c0;
    let shape = model.clone();
    let initial = move |z: f64| {
        let dp = amplitude * (-((z - 1.5) / 0.25f64).powi(2)).exp();
        shape
            .equilibrium(P_REST + dp, 0.0, &shape.point(z))
            .unwrap()
            .0
    };
    let builder = |m| {
        SolverBuilder::new(m)
            .degree(k)
            .elements(n)
            .scheme(scheme)
            .inlet(BoundaryCondition::flow(0.0))
            .outlet(BoundaryCondition::pressure(P_REST))
    };
    let rest = builder(model.clone())
        .initial_condition(InitialCondition::RestAt(P_REST))
        .build()
        .unwrap();
    let mut s = builder(model).initial_state(initial).build().unwrap();
    s.advance_to(2.4e-3).unwrap();
    (0..=600)
        .map(|i| {
            let z = 0.01 * i as f64;
            (s.evaluate(z).unwrap().pressure - rest.evaluate(z).unwrap().pressure) / amplitude
        })
        .collect()
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Acceptance: a pressure pulse of 1e-5 over the 50 % stenosis at rest.
/// The fine reference (well-balanced, P4, N = 400) is confirmed by the
/// plain scheme on a finer mesh (P5, N = 800); on the coarse mesh (P2,
/// N = 50) the well-balanced run is within 1 % of the amplitude of it, the
/// plain run is off by more than the amplitude itself.
#[test]
fn a_small_pulse_over_the_stenosis_is_resolved_on_a_coarse_mesh() {
    let reference = pulse(Scheme::WellBalanced, 4, 400);
    let plain_fine = pulse(Scheme::Plain, 5, 800);
    let check = max_difference(&reference, &plain_fine);
    let peak = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let wb = max_difference(&pulse(Scheme::WellBalanced, 2, 50), &reference);
    let plain = max_difference(&pulse(Scheme::Plain, 2, 50), &reference);
    eprintln!(
        "pulse: peak {peak:.3}, fine references differ by {check:.2e}; \
         P2 N=50: well-balanced {wb:.2e}, plain {plain:.2e} (of the amplitude)"
    );
    // the pulse is there (about half of it travels each way)
    assert!(peak > 0.3, "{peak}");
    assert!(check <= 1e-6, "{check:e}");
    assert!(wb <= 1e-2, "{wb:e}");
    assert!(plain > 1.0, "{plain:e}");
}

/// Newton's method converges with the well-balanced schemes on the paper's
/// flowing 50 % case as fast as with the plain one, and the pressure they
/// represent is far more accurate on the paper's mesh: max |p - p_ref| /
/// (p(0) - p(L)) against a P5, N = 200 reference (computed with the plain
/// and with the moving well-balanced scheme, which agree far below the
/// bounds) is below 0.05 at k = 1 and 0.01 at k = 2 with the moving
/// scheme, where the plain scheme is at 1.8 and 0.13.
#[test]
fn newton_converges_with_the_well_balanced_schemes() {
    let solve = |extended: bool, k: usize, n: usize, scheme: Scheme| {
        let v = cases::stenosis(0.5, 9.0);
        let m = if extended {
            AnyModel::Extended(ExtendedModel::new(v))
        } else {
            AnyModel::Classical(ClassicalModel::new(v))
        };
        let mut s = SolverBuilder::new(m)
            .degree(k)
            .elements(n)
            .scheme(scheme)
            .inlet(BoundaryCondition::poiseuille_peak_velocity(
                cases::PEAK_VELOCITY,
            ))
            .outlet(BoundaryCondition::pressure(0.0))
            .build()
            .unwrap();
        let r = SteadySolver::default().solve(&mut s).unwrap();
        (s, r)
    };
    let zs: Vec<f64> = (0..=1200).map(|i| 6.0 * i as f64 / 1200.0).collect();
    let pressures = |s: &Solver<f64, _>| -> Vec<f64> {
        zs.iter()
            .map(|&z| s.evaluate(z).unwrap().pressure)
            .collect()
    };
    for extended in [false, true] {
        let (reference, _) = solve(extended, 5, 200, Scheme::Plain);
        let (check, _) = solve(extended, 5, 200, Scheme::WellBalancedMoving);
        let p_ref = pressures(&reference);
        let drop = p_ref[0] - p_ref[1200];
        let references = max_difference(&p_ref, &pressures(&check)) / drop;
        eprintln!("flowing 50 %: the two P5, N = 200 references differ by {references:.2e}");
        assert!(references <= 1e-4, "{references:e}");
        for (k, bound) in [(1, 0.05), (2, 0.01)] {
            let mut iterations = [0; 3];
            let mut errors = [0.0; 3];
            for (i, scheme) in Scheme::ALL.into_iter().enumerate() {
                let (s, r) = solve(extended, k, 100, scheme);
                errors[i] = max_difference(&pressures(&s), &p_ref) / drop;
                eprintln!(
                    "flowing 50 % {} k={k} N=100 {}: {} iterations, {:.1} ms, residual {:.2e} \
                     (floor {:.2e}), max |p - p_ref| / (p(0) - p(L)) = {:.3e}",
                    s.model().name(),
                    scheme.name(),
                    r.iterations,
                    r.wall.as_secs_f64() * 1e3,
                    r.residual,
                    r.floor,
                    errors[i]
                );
                iterations[i] = r.iterations;
            }
            assert!(
                iterations[1] <= iterations[0] + 2 && iterations[2] <= iterations[0] + 2,
                "{iterations:?}"
            );
            assert!(errors[0] > 0.1, "the plain scheme: {errors:?}");
            assert!(errors[2] <= bound, "k={k}: {errors:?}");
        }
    }
}

/// The well-balanced scheme needs a family of steady states; a model
/// without one is refused when the solver is built, by name.
#[test]
fn a_model_without_states_at_rest_is_refused() {
    let err = SolverBuilder::new(NoRest(ClassicalModel::new(cases::stenosis(0.5, 9.0))))
        .scheme(Scheme::WellBalanced)
        .inlet(BoundaryCondition::flow(0.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .err()
        .expect("refused");
    let text = err.to_string();
    assert!(matches!(err, Error::Configuration(_)), "{err:?}");
    assert!(
        text.contains("well-balanced") && text.contains("no-rest"),
        "{text}"
    );
    // the plain scheme runs it
    SolverBuilder::new(NoRest(ClassicalModel::new(cases::stenosis(0.5, 9.0))))
        .inlet(BoundaryCondition::flow(0.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap();
}

/// A user's model that does not say what its states at rest are (the
/// classical model with every other method forwarded).
#[derive(Clone)]
struct NoRest(ClassicalModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>);

type Inner = ClassicalModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

impl BalanceLaw<f64> for NoRest {
    type Point = <Inner as BalanceLaw<f64>>::Point;
    fn point(&self, z: f64) -> Self::Point {
        self.0.point(z)
    }
    fn length(&self) -> f64 {
        self.0.length()
    }
    fn flux(&self, u: &State<f64>, p: &Self::Point) -> State<f64> {
        self.0.flux(u, p)
    }
    fn flux_jacobian(&self, u: &State<f64>, p: &Self::Point) -> nalgebra::Matrix2<f64> {
        self.0.flux_jacobian(u, p)
    }
    fn source(&self, u: &State<f64>, du: &State<f64>, p: &Self::Point) -> State<f64> {
        self.0.source(u, du, p)
    }
    fn eigenvalues(&self, u: &State<f64>, p: &Self::Point) -> [f64; 2] {
        self.0.eigenvalues(u, p)
    }
    fn is_admissible(&self, u: &State<f64>, p: &Self::Point) -> bool {
        self.0.is_admissible(u, p)
    }
}

impl Model<f64> for NoRest {
    fn name(&self) -> &str {
        "no-rest"
    }
    fn pressure(&self, u: &State<f64>, p: &Self::Point) -> f64 {
        self.0.pressure(u, p)
    }
    fn pressure_gradient(&self, u: &State<f64>, p: &Self::Point) -> [f64; 2] {
        self.0.pressure_gradient(u, p)
    }
    fn reference_area(&self, p: &Self::Point) -> f64 {
        self.0.reference_area(p)
    }
    fn reference_radius(&self, p: &Self::Point) -> f64 {
        self.0.reference_radius(p)
    }
    fn reference_radius_derivative(&self, p: &Self::Point) -> f64 {
        self.0.reference_radius_derivative(p)
    }
    fn density(&self) -> f64 {
        self.0.density()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Any stenosis severity, pressure at rest, degree and mesh: the state
    /// at rest stays at rest (200 steps) to 1e-12.
    #[test]
    fn any_state_at_rest_stays_at_rest(
        severity in 0.05f64..0.7,
        pressure in -2.0e4f64..5.0e4,
        degree in 0usize..=5,
        elements in 5usize..80,
        extended in any::<bool>(),
    ) {
        let v = cases::stenosis(severity, 9.0);
        let model = if extended {
            AnyModel::Extended(ExtendedModel::new(v))
        } else {
            AnyModel::Classical(ClassicalModel::new(v))
        };
        // A mesh too coarse for the taper (a severe stenosis on a few P1
        // elements) projects the state at rest to A < 0 somewhere, which
        // `build` refuses with a typed error (tests/single_vessel/inputs.rs).
        // Such a state is not one the scheme can keep, so the case is not
        // counted.
        let built = common::solvers::rest_builder(model, elements, degree, pressure)
            .scheme(Scheme::WellBalanced)
            .build();
        if let Err(Error::UnresolvedInitialState { .. }) = built {
            prop_assume!(false, "under-resolved mesh");
        }
        let solver = built.unwrap();
        let (dq, dp) = departure_after(solver, 200, 0.0);
        prop_assert!(dq <= 1e-12 && dp <= 1e-12, "{dq:e} {dp:e}");
    }
}

/// Living man: the departure from an inviscid steady flow (ν = 0, Q = q,
/// p1 + ρ α U²/2 = θ) of the classical model in the paper's stenosis
/// after `steps` steps, started from its projection, with Q = q at the
/// inlet and the member's pressure at the outlet: (max |Q - q| / (A0 c0),
/// max |Δp1| / (ρ c0²)).
fn moving_steady(
    severity: f64,
    degree: usize,
    elements: usize,
    steps: usize,
    scheme: Scheme,
) -> (f64, f64) {
    let v = Vessel::new(
        PaperStenosis::new(cases::LENGTH, cases::RMAX, severity).unwrap(),
        SqrtAreaWall::thin_shell(cases::H, cases::E, cases::SIGMA, cases::RMAX, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(RHO, 0.0).unwrap(),
    )
    .unwrap();
    let model = ClassicalModel::new(v);
    let q = std::f64::consts::PI * cases::RMAX.powi(2) * 22.5;
    let theta = P_REST;
    let member = model.clone();
    let state = move |z: f64| member.equilibrium(theta, q, &member.point(z)).unwrap().0;
    let outlet = model.pressure(&state(cases::LENGTH), &model.point(cases::LENGTH));
    let inlet = BoundaryCondition::flow(q);
    let solver = common::solvers::builder(
        model,
        elements,
        degree,
        inlet,
        BoundaryCondition::pressure(outlet),
    );
    departure_after(
        solver.scheme(scheme).initial_state(state).build().unwrap(),
        steps,
        q,
    )
}

/// Acceptance (living man): inviscid steady flows of the classical model
/// with Q ≠ 0 in the paper's stenoses stay steady to 1e-10 with the moving
/// well-balanced scheme, k = 0..4 (10⁴ steps in the 50 % case, 2000 in the
/// others); the scheme at rest does not make them exact.
#[test]
fn inviscid_steady_flows_stay_steady() {
    for (severity, steps) in [(0.2256, 2_000), (0.4, 2_000), (0.5, 10_000)] {
        for k in 0..=4 {
            let (dq, dp) = moving_steady(severity, k, 100, steps, Scheme::WellBalancedMoving);
            eprintln!("living man {severity} k={k}: |Q - q| {dq:.2e}, |dp| {dp:.2e}");
            assert!(
                dq <= 1e-10 && dp <= 1e-10,
                "{severity} k={k}: {dq:e} {dp:e}"
            );
        }
    }
    let (dq, _) = moving_steady(0.5, 2, 100, 2_000, Scheme::WellBalanced);
    eprintln!("living man 0.5 k=2, the scheme at rest: |Q - q| {dq:.2e}");
    assert!(dq > 1e-8, "{dq:e}");
}

/// The members the schemes preserve are steady states of the equations,
/// checked with formulas written here from SPEC §3 and §6 rather than with
/// the crate's wall law: p1 = G (√A - √A0) with G = h E / ((1 - σ²) R0*² √π),
/// Q = q and, for the moving members of the inviscid classical model,
/// Bernoulli's p1 + ρ α U²/2 = θ with α = (γ + 2)/(γ + 1) (the exact first
/// integral of its steady momentum equation), on the subcritical branch.
/// (The schemes cancel a member's residual whatever the member is, so this
/// is what shows that they preserve physical steady states.)
#[test]
fn members_are_steady_states() {
    use std::f64::consts::PI;
    let model = ClassicalModel::new(cases::stenosis(0.5, 9.0));
    let g = cases::H * cases::E / ((1.0 - cases::SIGMA.powi(2)) * cases::RMAX.powi(2) * PI.sqrt());
    let alpha = 11.0 / 10.0;
    let theta = P_REST;
    for q in [0.0, 2.29, -2.29, 8.0] {
        for i in 0..=60 {
            let z = 0.1 * i as f64;
            let p = model.point(z);
            let (u, du) = model.equilibrium(theta, q, &p).unwrap();
            let (a, a0) = (u[0], model.reference_area(&p));
            let p1 = g * (a.sqrt() - a0.sqrt());
            let total = p1 + 0.5 * RHO * alpha * (q / a).powi(2);
            assert_eq!(u[1], q);
            assert!(
                (total - theta).abs() <= 1e-9 * theta,
                "q={q} z={z}: {total} vs {theta}"
            );
            // subcritical: α U² < c², c² = G √A / (2ρ)
            assert!(
                alpha * (q / a).powi(2) < g * a.sqrt() / (2.0 * RHO),
                "q={q} z={z}"
            );
            // ∂A/∂θ against a central difference of the relation above
            let h = 1e-3;
            let (up, _) = model.equilibrium(theta + h, q, &p).unwrap();
            let (dn, _) = model.equilibrium(theta - h, q, &p).unwrap();
            let fd = (up[0] - dn[0]) / (2.0 * h);
            assert!(
                (du[0] - fd).abs() <= 1e-6 * fd.abs(),
                "q={q} z={z}: {} vs {fd}",
                du[0]
            );
        }
    }
}
