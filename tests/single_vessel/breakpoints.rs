//! Issue 12, steps inside one vessel: R0 and the wall stiffness jump at
//! breakpoints of a [`Piecewise`] geometry and a [`SegmentedWall`], and the
//! DG operator couples the two sides of each through the model's steady
//! states. States at rest stay at rest to round-off (both models, k =
//! 0..4, every scheme where the pieces are uniform), inviscid steady flows
//! stay steady, a small pulse is reflected and transmitted at a step as
//! linear acoustics predicts, the Newton Jacobian matches differences, and
//! a breakpoint that is not a mesh node is a typed error.

use crate::common;

use bloodflow1d::prelude::*;
use common::cases::{self, RHO};
use std::f64::consts::PI;

type Pieces = Piecewise<Box<dyn Geometry<f64> + Send + Sync>, f64>;
type Stepped = AnyModel<f64, Pieces, SegmentedWall<SqrtAreaWall<f64>, f64>, PowerLawProfile<f64>>;

/// The pressure at rest (dyn/cm²).
const P_REST: f64 = 1.0e4;

/// G of the paper's wall (SPEC §6), written out: h E / ((1 - σ²) R0*² √π).
fn paper_stiffness() -> f64 {
    cases::H * cases::E / ((1.0 - cases::SIGMA.powi(2)) * cases::RMAX.powi(2) * PI.sqrt())
}

/// 2 cm of R0 = 0.18 cm, a step down to 0.12 cm for 2 cm, a step up into
/// the paper's 50 % stenosis (6 cm; a uniform 0.18 cm if not `stenosis`),
/// with the wall three times stiffer from z = 4 to z = 7 (a stent whose
/// far edge lies inside the third piece, where R0 is smooth): breakpoints
/// at z = 2, 4 and 7, in a vessel of 10 cm.
fn stepped(extended: bool, nu: f64, stenosis: bool) -> Stepped {
    stepped_with(
        extended,
        nu,
        stenosis,
        PowerLawProfile::from_gamma(9.0).unwrap(),
    )
}

/// [`stepped`] with the given velocity profile.
fn stepped_with(extended: bool, nu: f64, stenosis: bool, profile: PowerLawProfile<f64>) -> Stepped {
    let third: Box<dyn Geometry<f64> + Send + Sync> = if stenosis {
        Box::new(PaperStenosis::new(6.0, 0.18, 0.5).unwrap())
    } else {
        Box::new(Uniform::new(6.0, 0.18).unwrap())
    };
    let geometry = Piecewise::new(vec![
        Box::new(Uniform::new(2.0, 0.18).unwrap()) as Box<dyn Geometry<f64> + Send + Sync>,
        Box::new(Uniform::new(2.0, 0.12).unwrap()),
        third,
    ])
    .unwrap();
    let g = paper_stiffness();
    let artery = SqrtAreaWall::new(g, 0.0).unwrap();
    let stent = SqrtAreaWall::new(3.0 * g, 0.0).unwrap();
    let wall = SegmentedWall::new(vec![(0.0, artery), (4.0, stent), (7.0, artery)]).unwrap();
    let v = Vessel::new(geometry, wall, profile, Fluid::new(RHO, nu).unwrap()).unwrap();
    if extended {
        AnyModel::Extended(ExtendedModel::new(v))
    } else {
        AnyModel::Classical(ClassicalModel::new(v))
    }
}

/// A0 and c0 at the inlet (R0 = 0.18 cm, the paper's wall), from SPEC's
/// tube law: c² = G √A0 / (2ρ).
fn inlet_scales() -> (f64, f64) {
    let a0 = PI * 0.18f64.powi(2);
    (a0, (paper_stiffness() * a0.sqrt() / (2.0 * RHO)).sqrt())
}

/// (max |Q - q| / (A0 c0), max |Δp1| / (ρ c0²)) between two samplings.
fn departure(before: &[Sample<f64>], after: &[Sample<f64>], q: f64) -> (f64, f64) {
    let (a0, c0) = inlet_scales();
    let (mut dq, mut dp) = (0.0f64, 0.0f64);
    for (b, a) in before.iter().zip(after) {
        dq = dq.max((a.flow - q).abs() / (a0 * c0));
        dp = dp.max((a.pressure - b.pressure).abs() / (RHO * c0 * c0));
    }
    (dq, dp)
}

/// The departure from rest at P_REST after `steps` steps on N = 100.
fn at_rest(model: Stepped, degree: usize, steps: usize, scheme: Scheme) -> (f64, f64) {
    let mut s = common::solvers::rest_builder(model, 100, degree, P_REST)
        .scheme(scheme)
        .build()
        .unwrap();
    // the builder put nodes at the three breakpoints
    assert_eq!(s.system().operator().breakpoint_nodes(), &[20, 40, 70]);
    let before = s.sample(800).unwrap();
    s.advance_steps(steps).unwrap();
    let after = s.sample(800).unwrap();
    departure(&before, &after, 0.0)
}

/// Acceptance: a stenosis with steps in R0 and a vessel with stiffness
/// jumps, at rest, after 10⁴ steps: max |Q| and max |Δp1| stay below 1e-12
/// of A0 c0 and ρ c0², for both models, k = 0..4, with the well-balanced
/// scheme. Where the pieces are uniform the plain scheme is exact too: the
/// coupling at the breakpoints is what keeps the state at rest there.
#[test]
fn steps_in_radius_and_stiffness_stay_at_rest() {
    for extended in [false, true] {
        for k in 0..=4 {
            let (dq, dp) = at_rest(
                stepped(extended, cases::NU, true),
                k,
                10_000,
                Scheme::WellBalanced,
            );
            eprintln!("steps + stenosis, extended={extended} k={k}: |Q| {dq:.2e}, |dp| {dp:.2e}");
            assert!(dq <= 1e-12 && dp <= 1e-12, "k={k}: {dq:e} {dp:e}");
            let (dq, dp) = at_rest(stepped(extended, cases::NU, false), k, 2_000, Scheme::Plain);
            eprintln!("steps, plain, extended={extended} k={k}: |Q| {dq:.2e}, |dp| {dp:.2e}");
            assert!(dq <= 1e-12 && dp <= 1e-12, "plain k={k}: {dq:e} {dp:e}");
        }
    }
}

/// The area of SPEC's tube law p1 = G (√A - √A0) at which the total
/// pressure p1 + ρ α q²/(2 A²) is `theta`, on the subcritical branch (by
/// bisection between the critical area and a large one).
fn bernoulli_area(g: f64, r0: f64, alpha: f64, q: f64, theta: f64) -> f64 {
    let sqrt_a0 = PI.sqrt() * r0;
    let total = |a: f64| g * (a.sqrt() - sqrt_a0) + 0.5 * RHO * alpha * (q / a).powi(2);
    // subcritical: α U² < c² = G √A / (2ρ), i.e. A^(5/2) > 2ρ α q² / G
    let critical = (2.0 * RHO * alpha * q * q / g).powf(0.4);
    let (mut lo, mut hi) = (critical, 100.0 * sqrt_a0 * sqrt_a0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if total(mid) < theta {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Living man across the steps: the inviscid classical flow with Q = q
/// and Bernoulli's total pressure θ, piecewise constant in the uniform
/// pieces (A from SPEC's tube law, written here), stays steady to 1e-10
/// after 10⁴ steps, for k = 0..4, with the plain scheme and the moving
/// well-balanced one (the coupling carries moving traces along Bernoulli).
#[test]
fn inviscid_flow_through_steps_stays_steady() {
    let alpha = 11.0 / 10.0; // (γ + 2)/(γ + 1) with γ = 9
    let g = paper_stiffness();
    let q = PI * 0.18f64.powi(2) * 22.5;
    let theta = P_REST;
    // (R0, G) of each stretch between breakpoints
    let stretch = move |z: f64| match z {
        z if z < 2.0 => (0.18, g),
        z if z < 4.0 => (0.12, g),
        z if z < 7.0 => (0.18, 3.0 * g),
        _ => (0.18, g),
    };
    let state = move |z: f64| {
        let (r0, g) = stretch(z);
        State::new(bernoulli_area(g, r0, alpha, q, theta), q)
    };
    let a_out = state(10.0)[0];
    let p_out = g * (a_out.sqrt() - PI.sqrt() * 0.18);
    for scheme in [Scheme::Plain, Scheme::WellBalancedMoving] {
        for k in 0..=4 {
            let mut s = SolverBuilder::new(stepped(false, 0.0, false))
                .degree(k)
                .elements(100)
                .scheme(scheme)
                .inlet(BoundaryCondition::flow(q))
                .outlet(BoundaryCondition::pressure(p_out))
                .initial_state(state)
                .build()
                .unwrap();
            let before = s.sample(800).unwrap();
            // the initial state is the exact one (constant in every element)
            for b in &before {
                let exact = state(b.z);
                let da = (b.area - exact[0]).abs() / exact[0];
                assert!(da <= 1e-14, "z = {}: {da:e}", b.z);
            }
            s.advance_steps(10_000).unwrap();
            let after = s.sample(800).unwrap();
            let (dq, dp) = departure(&before, &after, q);
            eprintln!(
                "living man through steps, {} k={k}: |Q - q| {dq:.2e}, |dp| {dp:.2e}",
                scheme.name()
            );
            assert!(dq <= 1e-10 && dp <= 1e-10, "k={k}: {dq:e} {dp:e}");
        }
    }
}

/// Linear acoustics at a junction of two uniform tubes (continuity of
/// pressure and flow): a pressure wave of amplitude P arriving from the
/// first is reflected with (Y1 - Y2)/(Y1 + Y2) P and transmitted with
/// 2 Y1/(Y1 + Y2) P, Y = A/(ρ c) the admittance at rest. A right-going
/// pulse of 1e-5 ρ c0² over the step from R0 = 0.18 to 0.12 cm (inviscid,
/// at rest at P_REST) has, once it has crossed, those two peaks to within
/// 2e-4 of its amplitude, for both models.
#[test]
fn a_pulse_is_reflected_at_a_step_as_acoustics_predicts() {
    let g = paper_stiffness();
    // the state at rest and the admittance on each side (SPEC's tube law)
    let rest_area = |r0: f64| (PI.sqrt() * r0 + P_REST / g).powi(2);
    let speed = |a: f64| (g * a.sqrt() / (2.0 * RHO)).sqrt();
    let admittance = |r0: f64| {
        let a = rest_area(r0);
        a / (RHO * speed(a))
    };
    let (y1, y2) = (admittance(0.18), admittance(0.12));
    let reflected = (y1 - y2) / (y1 + y2);
    let transmitted = 2.0 * y1 / (y1 + y2);
    let (_, c0) = inlet_scales();
    let amplitude = 1e-5 * RHO * c0 * c0;
    let c1 = speed(rest_area(0.18));
    // a right-going simple wave: Q' = Y p' on the wide side
    let initial = move |z: f64| {
        let dp = amplitude * (-((z - 1.5) / 0.25f64).powi(2)).exp();
        let r0 = if z < 3.0 { 0.18 } else { 0.12 };
        let a = (PI.sqrt() * r0 + (P_REST + dp) / g).powi(2);
        State::new(a, y1 * dp)
    };
    for extended in [false, true] {
        let geometry = Piecewise::new(vec![
            Uniform::new(3.0, 0.18).unwrap(),
            Uniform::new(3.0, 0.12).unwrap(),
        ])
        .unwrap();
        let v = Vessel::new(
            geometry,
            SqrtAreaWall::new(g, 0.0).unwrap(),
            PowerLawProfile::from_gamma(9.0).unwrap(),
            Fluid::new(RHO, 0.0).unwrap(),
        )
        .unwrap();
        let model = if extended {
            AnyModel::Extended(ExtendedModel::new(v))
        } else {
            AnyModel::Classical(ClassicalModel::new(v))
        };
        let mut s = SolverBuilder::new(model)
            .degree(3)
            .elements(200)
            .inlet(BoundaryCondition::flow(0.0))
            .outlet(BoundaryCondition::pressure(P_REST))
            .initial_state(initial)
            .build()
            .unwrap();
        // the pulse (centre 1.5 cm) meets the step at 1.5/c1 and both parts
        // are then 1.5 cm or more from it
        let t = 1.5 / c1 + 1.6e-3;
        s.advance_to(t).unwrap();
        let perturbation = |z: f64| (s.evaluate(z).unwrap().pressure - P_REST) / amplitude;
        let peak = |from: f64, to: f64| {
            (0..=1000)
                .map(|i| perturbation(from + (to - from) * i as f64 / 1000.0))
                .fold(0.0f64, |m, p| if p.abs() > m.abs() { p } else { m })
        };
        let (back, through) = (peak(0.0, 3.0), peak(3.0, 6.0));
        eprintln!(
            "step, extended={extended}: reflected {back:.5} (theory {reflected:.5}), \
             transmitted {through:.5} (theory {transmitted:.5})"
        );
        assert!((back - reflected).abs() <= 2e-4, "{back} vs {reflected}");
        assert!(
            (through - transmitted).abs() <= 2e-4,
            "{through} vs {transmitted}"
        );
    }
}

/// The Newton Jacobian with breakpoints matches central differences of
/// the operator, for both models and every scheme, on a flowing viscous
/// state.
#[test]
fn jacobian_with_breakpoints_matches_finite_differences() {
    for extended in [false, true] {
        for scheme in Scheme::ALL {
            let mut s =
                common::solvers::flow_builder(stepped(extended, cases::NU, true), 30, 2, 2.29)
                    .scheme(scheme)
                    .initial_condition(InitialCondition::UniformFlow(2.0))
                    .build()
                    .unwrap();
            s.advance_steps(200).unwrap();
            let u = s.state_vector().to_vec();
            let n = s.degrees_of_freedom();
            let t = s.time();
            let (worst, scale) = common::jacobian::against_differences(s.system_mut(), t, &u, n);
            eprintln!(
                "breakpoints, extended={extended}, {}: Jacobian vs FD {worst:.2e} of {scale:.2e}",
                scheme.name()
            );
            assert!(worst <= 1e-4 * scale, "{worst:e} vs {scale:e}");
        }
    }
}

/// Newton's method reaches the viscous steady flow through the steps
/// (both models, plain and moving well-balanced), and it equals the one of
/// the same vessel cut at the breakpoints into four vessels joined 1→1 in
/// a network, whose junctions impose mass and total-pressure continuity
/// with their own Newton solve: the pressure along the vessel agrees to
/// 1e-8 of p(0). (The junctions' total pressure is p + ρ U²/2, the
/// breakpoints' the model's Bernoulli p + ρ α U²/2: the profile here has
/// α = 1, with the friction of γ = 9.)
#[test]
fn newton_through_steps_equals_a_network_of_joined_vessels() {
    use bloodflow1d::solver::network::NetworkBuilder;
    let q = PI * 0.18f64.powi(2) * 22.5;
    let g = paper_stiffness();
    let profile = PowerLawProfile::from_gamma(9.0)
        .unwrap()
        .with_momentum_coefficient(1.0)
        .unwrap();
    for extended in [false, true] {
        let model = |geometry: Box<dyn Geometry<f64> + Send + Sync>, stiffness: f64| {
            let v = Vessel::new(
                geometry,
                SqrtAreaWall::new(stiffness, 0.0).unwrap(),
                profile,
                Fluid::new(RHO, cases::NU).unwrap(),
            )
            .unwrap();
            if extended {
                AnyModel::Extended(ExtendedModel::new(v))
            } else {
                AnyModel::Classical(ClassicalModel::new(v))
            }
        };
        let pieces = [
            (2.0, 0.18, g),
            (2.0, 0.12, g),
            (3.0, 0.18, 3.0 * g),
            (3.0, 0.18, g),
        ];
        let mut net = NetworkBuilder::new();
        let mut ids = Vec::new();
        for (k, &(l, r0, stiffness)) in pieces.iter().enumerate() {
            let mut b =
                SolverBuilder::new(model(Box::new(Uniform::new(l, r0).unwrap()), stiffness))
                    .degree(2)
                    .elements(10 * l as usize)
                    .initial_condition(InitialCondition::UniformFlow(q));
            if k == 0 {
                b = b.inlet(BoundaryCondition::flow(q));
            }
            if k == pieces.len() - 1 {
                b = b.outlet(BoundaryCondition::pressure(0.0));
            }
            ids.push(net.add_vessel(format!("piece{k}"), b));
        }
        for w in ids.windows(2) {
            net.join([w[0].outlet(), w[1].inlet()]);
        }
        let mut network = net.build().unwrap();
        let network_report = SteadySolver::default().solve(&mut network).unwrap();
        let starts = [0.0, 2.0, 4.0, 7.0];
        let network_pressure = |z: f64| {
            let k = starts.iter().rposition(|&s| s <= z).unwrap().min(3);
            network.evaluate(k, z - starts[k]).unwrap().pressure
        };
        for scheme in [Scheme::Plain, Scheme::WellBalancedMoving] {
            let mut s = common::solvers::flow_builder(
                stepped_with(extended, cases::NU, false, profile),
                100,
                2,
                q,
            )
            .scheme(scheme)
            .initial_condition(InitialCondition::UniformFlow(q))
            .build()
            .unwrap();
            let report = SteadySolver::default().solve(&mut s).unwrap();
            let p0 = s.evaluate(0.0).unwrap().pressure;
            let worst = (0..=200)
                .map(|i| {
                    let z = 0.05 * i as f64;
                    (s.evaluate(z).unwrap().pressure - network_pressure(z)).abs()
                })
                .fold(0.0f64, f64::max);
            eprintln!(
                "Newton through steps, extended={extended}, {}: {} iterations ({:.1} ms; the \
                 network {}), p(0) = {p0:.4}, network p(0) = {:.4}, max |p - p_network| / p(0) \
                 = {:.2e}",
                scheme.name(),
                report.iterations,
                report.wall.as_secs_f64() * 1e3,
                network_report.iterations,
                network_pressure(0.0),
                worst / p0
            );
            // a real pressure drop along the vessel
            assert!(p0 > 100.0, "{p0}");
            assert!(worst <= 1e-8 * p0, "{worst:e} of {p0}");
        }
    }
}

/// A breakpoint that is not a node of a mesh given by nodes is refused by
/// name, with the nearest node.
#[test]
fn a_breakpoint_off_the_mesh_is_a_typed_error() {
    let nodes: Vec<f64> = (0..=31).map(|i| i as f64 * 10.0 / 31.0).collect();
    let Err(e) = SolverBuilder::new(stepped(false, cases::NU, true))
        .nodes(nodes)
        .inlet(BoundaryCondition::flow(0.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
    else {
        panic!("a mesh without a node at z = 2 was accepted");
    };
    eprintln!("{e}");
    match e {
        Error::BreakpointOffMesh { z, nearest_node } => {
            assert_eq!(z, 2.0);
            assert!((nearest_node - 2.0).abs() < 0.2, "{nearest_node}");
        }
        other => panic!("unexpected error {other:?}"),
    }
    // too few elements for the pieces
    let Err(e) = SolverBuilder::new(stepped(false, cases::NU, true))
        .elements(3)
        .inlet(BoundaryCondition::flow(0.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
    else {
        panic!("3 elements for 4 pieces were accepted");
    };
    assert!(
        matches!(e, Error::Parameter(ref p) if p.parameter == "elements"),
        "{e:?}"
    );
}

/// A step of R0 and a stiffness jump meant at the same place but a
/// rounding apart (the geometry's joint at 0.1 + 0.2, the wall's start at
/// 0.3) share one node, whose sides are the left limit of the first and
/// the right limit of the last: the state at rest stays at rest.
#[test]
fn breakpoints_a_rounding_apart_share_one_node() {
    let geometry = Piecewise::new(vec![
        Uniform::new(0.1, 0.18).unwrap(),
        Uniform::new(0.2, 0.18).unwrap(),
        Uniform::new(0.7, 0.12).unwrap(),
    ])
    .unwrap();
    assert_ne!(geometry.breakpoints()[1], 0.3);
    let g = paper_stiffness();
    let wall = SegmentedWall::new(vec![
        (0.0, SqrtAreaWall::new(g, 0.0).unwrap()),
        (0.3, SqrtAreaWall::new(3.0 * g, 0.0).unwrap()),
    ])
    .unwrap();
    let v = Vessel::new(
        geometry,
        wall,
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(RHO, cases::NU).unwrap(),
    )
    .unwrap();
    let mut s = SolverBuilder::new(ClassicalModel::new(v))
        .degree(2)
        .elements(20)
        .inlet(BoundaryCondition::flow(0.0))
        .outlet(BoundaryCondition::pressure(P_REST))
        .initial_condition(InitialCondition::RestAt(P_REST))
        .build()
        .unwrap();
    assert_eq!(s.operator().breakpoint_nodes(), &[2, 6]);
    // a sample at the shared node, from either of its two names, pairs
    // the state of the element after it with that element's coefficients
    for z in [0.3, 0.1 + 0.2] {
        let p = s.evaluate(z).unwrap().pressure;
        assert!((p - P_REST).abs() <= 1e-9 * P_REST, "p({z}) = {p}");
    }
    let before = s.sample(160).unwrap();
    s.advance_steps(2_000).unwrap();
    let (dq, dp) = departure(&before, &s.sample(160).unwrap(), 0.0);
    eprintln!("breakpoints a rounding apart: |Q| {dq:.2e}, |dp| {dp:.2e}");
    assert!(dq <= 1e-12 && dp <= 1e-12, "{dq:e} {dp:e}");
}
