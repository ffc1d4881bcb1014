//! Stenosis pressure losses (issue 11): svOneDSolver's `tube_stenosis_r`
//! against its analytic answer, and the properties of the distributed
//! expansion loss against formulas written out here from its definition
//! (docs/theory.md, section 16), not taken from the code under test.

use crate::common;

use crate::network_common;

use bloodflow1d::physics::loss::{
    AnyLoss, ExpansionLoss, LossKind, LumpedStenosis, PressureLoss, SegmentLoss, TwoPort, WithLoss,
    YoungTsai,
};
use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkBuilder, VesselId};
use proptest::prelude::*;
use std::f64::consts::PI;

use network_common::{Classical, sv_vessel};

/// The wave speed of [`sv_vessel`]'s near-rigid wall at area 10 cm²,
/// c^2 = β'/(2ρ).
fn sv_wave_speed() -> f64 {
    let r0 = (10.0 / PI).sqrt();
    let beta = 4.0 / 3.0 * (1.0e15 * (-20.0 * r0).exp() + 1.0e9);
    (beta / (2.0 * 1.06)).sqrt()
}

/// Two of [`sv_vessel`]'s 10 cm tubes of area 10 cm² on `elements`
/// elements of degree `degree`, `inlet` at the first one's inlet and a
/// resistance at the second one's outlet, joined through `element`: the
/// builder (not yet built) and the two vessels.
fn tubes_through(
    element: impl TwoPort<f64> + 'static,
    inlet: impl EndCondition<f64, Classical> + 'static,
    resistance: f64,
    elements: usize,
    degree: usize,
) -> (NetworkBuilder<f64, Classical>, VesselId, VesselId) {
    let mut net = NetworkBuilder::new();
    let a = net.add_vessel(
        "seg0",
        SolverBuilder::new(sv_vessel(10.0, 10.0))
            .elements(elements)
            .degree(degree)
            .inlet(inlet),
    );
    let b = net.add_vessel(
        "seg2",
        SolverBuilder::new(sv_vessel(10.0, 10.0))
            .elements(elements)
            .degree(degree)
            .outlet(Resistance::new(resistance, 0.0).unwrap()),
    );
    net.join_through(a.outlet(), b.inlet(), element);
    (net, a, b)
}

/// `tube_stenosis_r.in`: seg0 (area 10), seg1 (area 5, minor loss
/// STENOSIS), seg2 (area 10), each 10 cm, inflow 100 cm³/s, resistance 100
/// at the outlet. Its answer (README there): p_in = Q (R1 + R3 + R_BC) + ΔP
/// = 10150.68211, with R = 8 π μ L / A² and the Young–Tsai ΔP of seg1
/// replacing seg1's Poiseuille friction.
#[test]
fn sv_one_d_solver_tube_stenosis_matches_its_analytic_inlet_pressure() {
    let d = |area: f64| (4.0 * area / PI).sqrt();
    let fluid = Fluid::with_dynamic_viscosity(1.06, 0.04).unwrap();
    let law = YoungTsai::new(d(10.0), d(5.0), 10.0).unwrap();
    let plain = |m: Classical| WithLoss::new(m, AnyLoss::None).unwrap();
    let mut net = NetworkBuilder::new();
    let seg0 = net.add_vessel(
        "seg0",
        SolverBuilder::new(plain(sv_vessel(10.0, 10.0)))
            .elements(10)
            .inlet(BoundaryCondition::flow(100.0)),
    );
    let seg1 = net.add_vessel(
        "seg1",
        SolverBuilder::new(
            WithLoss::new(
                sv_vessel(10.0, 5.0),
                AnyLoss::Segment(SegmentLoss::new(law, &fluid)),
            )
            .unwrap(),
        )
        .elements(10),
    );
    let seg2 = net.add_vessel(
        "seg2",
        SolverBuilder::new(plain(sv_vessel(10.0, 10.0)))
            .elements(10)
            .outlet(Resistance::new(100.0, 0.0).unwrap()),
    );
    net.join([seg0.outlet(), seg1.inlet()]);
    net.join([seg1.outlet(), seg2.inlet()]);
    let mut solver = net.build().unwrap();
    let report = SteadySolver::default().solve(&mut solver).unwrap();
    let p_in = solver.evaluate(seg0.0, 0.0).unwrap().pressure;
    let p_out = solver.evaluate(seg2.0, 10.0).unwrap().pressure;
    // the drop across seg1 itself, static pressure just inside its ends
    // (the total-pressure junctions add and take back ρ ΔU²/2)
    let drop = solver.evaluate(seg1.0, 0.0).unwrap().pressure
        - solver.evaluate(seg1.0, 10.0).unwrap().pressure;
    eprintln!(
        "tube_stenosis_r: Newton {} iterations, residual {:.1e}; p_in {p_in:.5} (10150.68211), \
         p_out {p_out:.5} (10000), seg1 drop {drop:.5} (130.5759137)",
        report.iterations, report.residual
    );
    assert!(
        (p_in / 10150.68211 - 1.0).abs() < 1e-4,
        "inlet pressure {p_in}"
    );
    assert!(
        (p_out / 10000.0 - 1.0).abs() < 1e-4,
        "outlet pressure {p_out}"
    );
    assert!(
        (drop / 130.5759137 - 1.0).abs() < 1e-4,
        "stenosis drop {drop}"
    );
}

/// `tube_stenosis_r` again, with the lesion as a 0D two-port element between
/// seg0 and seg2 instead of a vessel: the same analytic inlet pressure,
/// with the element's inertance (its flow an unknown of the network) and
/// without it (solved at every stage).
#[test]
fn the_lumped_element_reproduces_tube_stenosis_r() {
    let d = |area: f64| (4.0 * area / PI).sqrt();
    let fluid = Fluid::with_dynamic_viscosity(1.06, 0.04).unwrap();
    for ku in [0.0, 1.2] {
        let law = YoungTsai::new(d(10.0), d(5.0), 10.0)
            .unwrap()
            .with_inertial_coefficient(ku)
            .unwrap();
        let (net, seg0, _) = tubes_through(
            LumpedStenosis::new(law, &fluid),
            BoundaryCondition::flow(100.0),
            100.0,
            10,
            2,
        );
        let mut solver = net.build().unwrap();
        let report = SteadySolver::default().solve(&mut solver).unwrap();
        let p_in = solver.evaluate(seg0.0, 0.0).unwrap().pressure;
        let q = solver.element_flow(0).unwrap();
        eprintln!(
            "element (Ku = {ku}): Newton {} iterations, residual {:.1e}; p_in {p_in:.5} \
             (10150.68211), q {q:.9}",
            report.iterations, report.residual
        );
        assert!(
            (p_in / 10150.68211 - 1.0).abs() < 1e-4,
            "inlet pressure {p_in}"
        );
        assert!((q / 100.0 - 1.0).abs() < 1e-9, "element flow {q}");
    }
}

/// With near-rigid vessels the flow through the element follows the
/// prescribed inflow Q(t) after the travel time of seg0, 10 cm / c, so the
/// pressure difference across it must be R(Q) + L dQ/dt at that retarded
/// time: the Young–Tsai ΔP with its inertance term, evaluated here from the
/// analytic Q(t); and the element conserves the
/// network's volume. The inflow starts smoothly and the outlet resistance
/// matches the vessels' characteristic impedance ρ c/A, so that no water
/// hammer rings in the near-rigid tubes.
#[test]
fn the_lumped_element_carries_its_inertance_through_the_stages() {
    let d = |area: f64| (4.0 * area / PI).sqrt();
    let fluid = Fluid::with_dynamic_viscosity(1.06, 0.04).unwrap();
    let law = YoungTsai::new(d(10.0), d(5.0), 10.0).unwrap();
    let element = LumpedStenosis::new(law, &fluid);
    // R(q) and L written out (SPEC / the svOneDSolver README): U = q/A0,
    // Kv = 32 (0.83 Ls + 1.64 D1)/D0 (A0/A1)^2, Kt = 1.52, Ku = 1.2
    let (mu, rho, a0) = (0.04, 1.06, 10.0);
    let kv = 32.0 * (0.83 * 10.0 + 1.64 * d(5.0)) / d(10.0) * 4.0;
    let r = move |q: f64| {
        let v = q / a0;
        kv * mu * v / d(10.0) + 0.5 * 1.52 * rho * v.abs() * v
    };
    let inertance = 1.2 * rho * 10.0 / a0;
    let period = 0.2;
    let w = 2.0 * PI / period;
    let inflow = move |t: f64| 100.0 + 25.0 * (1.0 - (w * t).cos());
    let rate = move |t: f64| 25.0 * w * (w * t).sin();
    // the outlet matched to ρ c / A
    let c = sv_wave_speed();
    let delay = 10.0 / c;
    let (net, seg0, seg2) = tubes_through(
        element,
        BoundaryCondition::flow(Waveform::function(inflow)),
        1.06 * c / 10.0,
        10,
        1,
    );
    let mut solver = net.build().unwrap();
    SteadySolver::default().solve(&mut solver).unwrap();
    let v0 = network_common::total_volume(&solver);
    let in0 = network_common::boundary_inflow(&solver);
    let total = |s: &bloodflow1d::solver::network::NetworkSolver<f64, Classical>, i, z| {
        let e = s.evaluate(i, z).unwrap();
        e.pressure + 0.5 * 1.06 * e.velocity * e.velocity
    };
    let mut worst = 0.0f64;
    for k in 1..=8 {
        let t = 0.05 + 0.025 * k as f64;
        solver.advance_to(t).unwrap();
        let dp = total(&solver, seg0.0, 10.0) - total(&solver, seg2.0, 0.0);
        let q = inflow(t - delay);
        let expected = r(q) + inertance * rate(t - delay);
        let scale = inertance * 25.0 * w;
        worst = worst.max((dp - expected).abs() / scale);
        eprintln!(
            "t {t:.3}: q {:.4} ({q:.4}), Δp {dp:.3}, R + L dq/dt {expected:.3}",
            solver.element_flow(0).unwrap()
        );
    }
    let dv = network_common::total_volume(&solver) - v0;
    let entered = network_common::boundary_inflow(&solver) - in0;
    eprintln!(
        "worst |Δp - ΔP| / (L max dq/dt) = {worst:.2e}; dV {dv:e}, entered {entered:e}, \
         through the element {:e}",
        network_common::junction_imbalance(&solver)
    );
    assert!(worst < 1e-2);
    // what leaves seg0 enters seg2 exactly
    assert_eq!(network_common::junction_imbalance(&solver), 0.0);
    // and the vessels' balance holds to the rounding of their volume over
    // the many small steps of near-rigid tubes
    let rounding = solver.steps() as f64 * v0 * f64::EPSILON;
    eprintln!("steps {}, rounding bound {rounding:e}", solver.steps());
    assert!((dv - entered).abs() <= rounding, "{dv:e} vs {entered:e}");
}

/// An inertial element cannot be combined with multirate stepping, and an
/// element needs a junction of two ends.
#[test]
fn a_lumped_element_refuses_what_it_cannot_do() {
    use bloodflow1d::solver::network::TimeStepping;
    let fluid = Fluid::with_dynamic_viscosity(1.06, 0.04).unwrap();
    let law = YoungTsai::new(3.0, 2.0, 5.0).unwrap();
    let inflow = || BoundaryCondition::flow(1.0);
    let (mut net, _, _) = tubes_through(LumpedStenosis::new(law, &fluid), inflow(), 100.0, 4, 1);
    net.time_stepping(TimeStepping::Multirate { max_levels: 4 });
    let e = net
        .build()
        .err()
        .expect("multirate with an inertial element")
        .to_string();
    assert!(e.contains("multirate") && e.contains("inertance"), "{e}");

    // an element built for other blood, and one with a negative inertance
    struct Negative;
    impl TwoPort<f64> for Negative {
        fn name(&self) -> &str {
            "negative"
        }
        fn pressure_drop(&self, q: f64) -> f64 {
            q
        }
        fn pressure_drop_derivative(&self, _q: f64) -> f64 {
            1.0
        }
        fn inertance(&self) -> f64 {
            -1.0
        }
    }
    let other = Fluid::with_dynamic_viscosity(1.0, 0.04).unwrap();
    let message = |net: NetworkBuilder<f64, Classical>| {
        net.build().err().expect("a refused element").to_string()
    };
    let e = message(tubes_through(LumpedStenosis::new(law, &other), inflow(), 100.0, 4, 1).0);
    assert!(e.contains("density"), "{e}");
    let e = message(tubes_through(Negative, inflow(), 100.0, 4, 1).0);
    assert!(e.contains("inertance"), "{e}");
}

/// A quasi-steady element (Ku = 0) in a transient: the flow it reports is
/// that of the current state, which in near-rigid tubes follows the
/// retarded inflow.
#[test]
fn a_quasi_steady_element_reports_the_flow_of_the_current_state() {
    let d = |area: f64| (4.0 * area / PI).sqrt();
    let fluid = Fluid::with_dynamic_viscosity(1.06, 0.04).unwrap();
    let law = YoungTsai::new(d(10.0), d(5.0), 10.0)
        .unwrap()
        .with_inertial_coefficient(0.0)
        .unwrap();
    let w = 2.0 * PI / 0.2;
    let inflow = move |t: f64| 100.0 + 25.0 * (1.0 - (w * t).cos());
    let c = sv_wave_speed();
    let (net, _, _) = tubes_through(
        LumpedStenosis::new(law, &fluid),
        BoundaryCondition::flow(Waveform::function(inflow)),
        1.06 * c / 10.0,
        10,
        1,
    );
    let mut solver = net.build().unwrap();
    SteadySolver::default().solve(&mut solver).unwrap();
    assert!((solver.element_flow(0).unwrap() / 100.0 - 1.0).abs() < 1e-10);
    solver.advance_to(0.1).unwrap();
    let q = solver.element_flow(0).unwrap();
    let expected = inflow(0.1 - 10.0 / c);
    eprintln!("quasi-steady element at t = 0.1: q {q:.6}, retarded inflow {expected:.6}");
    assert!((q / expected - 1.0).abs() < 1e-4);
}

/// A segment loss keeps the range it was given: without one it covers each
/// vessel it joins (reused on a shorter one, over that one), and a range
/// beyond a vessel's end is refused.
#[test]
fn a_segment_loss_keeps_its_own_range() {
    let fluid = Fluid::new(1.055, 0.04).unwrap();
    let law = YoungTsai::new(0.4, 0.2, 1.0).unwrap();
    let m = |l: f64| ClassicalModel::new(vessel_on(Uniform::new(l, 0.2).unwrap()));
    let whole = WithLoss::new(m(4.0), SegmentLoss::new(law, &fluid)).unwrap();
    assert_eq!(whole.loss().range(), None);
    let again = WithLoss::new(m(2.0), *whole.loss()).unwrap();
    // over the whole 2 cm vessel, replacing its friction
    let (u, du) = (State::new(0.12, 1.0), State::zeros());
    let plain = again.model();
    let s =
        again.source(&u, &du, &again.point(1.0))[1] - plain.source(&u, &du, &plain.point(1.0))[1];
    // written out: ΔP = Kv μ U/D0 + (Kt ρ/2)(A0/A1 - 1)^2 U^2 (U = Q/A0,
    // Kv = 32 (0.83 Ls + 1.64 D1)/D0 (A0/A1)^2, A0/A1 = 4), spread over
    // 2 cm, minus the γ = 9 friction -2π(γ + 2)ν Q/A it replaces
    let (nu, rho) = (0.04, 1.055);
    let v = 1.0 / (PI * 0.2 * 0.2);
    let kv = 32.0 * (0.83 + 1.64 * 0.2) / 0.4 * 16.0;
    let dp = kv * rho * nu * v / 0.4 + 0.5 * 1.52 * rho * 9.0 * v * v;
    let friction = -2.0 * PI * 11.0 * nu * 1.0 / 0.12;
    let expected = -0.12 / rho * dp / 2.0 - friction;
    assert!((s - expected).abs() < 1e-12 * s.abs(), "{s} vs {expected}");
    let ranged = SegmentLoss::new(law, &fluid).over(1.0, 3.0).unwrap();
    let e = WithLoss::new(m(2.0), ranged).unwrap_err().to_string();
    assert!(e.contains("z1"), "{e}");
}

/// A symmetric smooth stenosis R0 = R (1 - s exp(-((z - L/2)/w)^2)).
#[derive(Clone, Copy, Debug)]
struct Symmetric {
    length: f64,
    radius: f64,
    severity: f64,
    width: f64,
}

impl Symmetric {
    fn bump(&self, z: f64) -> f64 {
        let x = (z - 0.5 * self.length) / self.width;
        (-x * x).exp()
    }
}

impl Geometry<f64> for Symmetric {
    fn length(&self) -> f64 {
        self.length
    }
    fn radius(&self, z: f64) -> f64 {
        self.radius * (1.0 - self.severity * self.bump(z))
    }
    fn radius_derivative(&self, z: f64) -> f64 {
        let x = (z - 0.5 * self.length) / self.width;
        self.radius * self.severity * 2.0 * x / self.width * self.bump(z)
    }
    fn radius_second_derivative(&self, z: f64) -> f64 {
        let x = (z - 0.5 * self.length) / self.width;
        self.radius * self.severity * 2.0 * (1.0 - 2.0 * x * x) / (self.width * self.width)
            * self.bump(z)
    }
}

fn vessel_on<G: Geometry<f64>>(g: G) -> Vessel<f64, G, SqrtAreaWall<f64>, PowerLawProfile<f64>> {
    Vessel::new(
        g,
        SqrtAreaWall::new(2.0e5, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(1.055, 0.04).unwrap(),
    )
    .unwrap()
}

/// s at (A, Q) and z, through the model's source (the loss's share: the
/// model's own source at the same state taken out).
fn loss_share<M: Model<f64>, L: PressureLoss<f64>>(
    lossy: &WithLoss<M, L>,
    z: f64,
    a: f64,
    q: f64,
) -> f64 {
    let u = State::new(a, q);
    let du = State::zeros();
    let with = lossy.source(&u, &du, &lossy.point(z))[1];
    let without = lossy.model().source(&u, &du, &lossy.model().point(z))[1];
    with - without
}

#[test]
fn the_expansion_loss_vanishes_without_widening_and_at_rest() {
    let k = 1.1;
    let uniform = WithLoss::new(
        ClassicalModel::new(vessel_on(Uniform::new(4.0, 0.2).unwrap())),
        ExpansionLoss::new(k).unwrap(),
    )
    .unwrap();
    let converging = WithLoss::new(
        ExtendedModel::new(vessel_on(LinearTaper::new(4.0, 0.25, 0.15).unwrap())),
        ExpansionLoss::new(k).unwrap(),
    )
    .unwrap();
    for i in 0..=40 {
        let z = 0.1 * i as f64;
        for q in [-3.0, -0.1, 0.0, 0.1, 3.0] {
            assert_eq!(loss_share(&uniform, z, 0.12, q), 0.0);
        }
        for q in [0.1, 3.0] {
            // converging in the direction of the flow
            assert_eq!(loss_share(&converging, z, 0.1, q), 0.0, "z {z} q {q}");
        }
        // and at rest
        assert_eq!(loss_share(&converging, z, 0.1, 0.0), 0.0);
    }
    // the same taper widens for flow towards z = 0: there it acts, against
    // the flow, with the throat at the outlet (R0 = 0.15)
    let z = 1.0;
    let r0 = 0.25 - 0.1 * z / 4.0;
    let (a0, at, ad) = (PI * r0 * r0, PI * 0.15 * 0.15, PI * 0.25 * 0.25);
    let dlna = 2.0 * 0.025 / r0; // |∂z A0| / A0
    let (a, q) = (0.1, -2.0);
    let expected = k * a * (ad - at) / (ad + at) * dlna / (a0 * a0) * q * q;
    let got = loss_share(&converging, z, a, q);
    eprintln!("backward flow in a converging taper: s = {got:e}, expected {expected:e}");
    assert!(got > 0.0 && (got / expected - 1.0).abs() < 1e-12);
}

#[test]
fn the_expansion_loss_changes_sign_with_the_flow() {
    let g = Symmetric {
        length: 4.0,
        radius: 0.2,
        severity: 0.5,
        width: 0.5,
    };
    let model = WithLoss::new(
        ClassicalModel::new(vessel_on(g)),
        ExpansionLoss::new(1.3).unwrap(),
    )
    .unwrap();
    let mut acted = 0;
    for i in 1..200 {
        let z = 4.0 * i as f64 / 200.0;
        for q in [0.05, 0.7, 4.0] {
            let forward = loss_share(&model, z, 0.1, q);
            let mirrored = loss_share(&model, 4.0 - z, 0.1, -q);
            // decelerates the flow, and the mirror image of the flow sees
            // the mirror image of the loss
            assert!(forward * q <= 0.0);
            assert!(
                (forward + mirrored).abs() <= 1e-12 * forward.abs().max(1e-300),
                "z {z} q {q}: {forward:e} vs {mirrored:e}"
            );
            if forward != 0.0 {
                acted += 1;
            }
        }
    }
    // it acts downstream of the throat only
    assert!(acted > 250 && acted < 350, "acted at {acted} points");
}

/// The sink integrates to K (ρ/2)(U_t - U_d)^2 (Borda–Carnot) over the
/// widening part: checked by Gauss quadrature of the model's sink against
/// the throat and end areas of the geometry.
#[test]
fn the_expansion_loss_integrates_to_borda_carnot() {
    let g = Symmetric {
        length: 4.0,
        radius: 0.2,
        severity: 0.4,
        width: 0.4,
    };
    let k = 1.0;
    let model = WithLoss::new(
        ClassicalModel::new(vessel_on(g)),
        ExpansionLoss::borda_carnot(),
    )
    .unwrap();
    let rho = 1.055;
    let q = 1.5;
    let a = 0.1;
    // Δp = ∫ -(ρ/A) s dz with s = -K A ψ Q^2
    let (x, w) = bloodflow1d::numerics::basis::gauss_legendre(10);
    let n = 400;
    let mut dp = 0.0;
    for e in 0..n {
        let (z0, z1) = (4.0 * e as f64 / n as f64, 4.0 * (e + 1) as f64 / n as f64);
        for (xq, wq) in x.iter().zip(&w) {
            let z = 0.5 * (z0 + z1) + 0.5 * (z1 - z0) * xq;
            dp += 0.5 * (z1 - z0) * wq * (-rho / a) * loss_share(&model, z, a, q);
        }
    }
    let at = PI * (0.2 * 0.6_f64).powi(2);
    let ad = PI * g.radius(4.0).powi(2);
    let expected = k * 0.5 * rho * (q / at - q / ad).powi(2);
    eprintln!("Borda–Carnot: ∫ loss = {dp:.10e}, (ρ/2)(U_t - U_d)^2 = {expected:.10e}");
    assert!((dp / expected - 1.0).abs() < 1e-6);
}

#[test]
fn the_loss_jacobians_match_difference_quotients() {
    let g = Symmetric {
        length: 4.0,
        radius: 0.2,
        severity: 0.5,
        width: 0.5,
    };
    let fluid = Fluid::new(1.055, 0.04).unwrap();
    let losses = [
        AnyLoss::Expansion(ExpansionLoss::new(1.2).unwrap()),
        AnyLoss::Segment(
            SegmentLoss::new(YoungTsai::new(0.4, 0.2, 1.0).unwrap(), &fluid)
                .over(1.5, 2.5)
                .unwrap(),
        ),
    ];
    for loss in losses {
        let name = loss.name().to_string();
        let m = WithLoss::new(ExtendedModel::new(vessel_on(g)), loss).unwrap();
        for z in [1.7, 2.2, 2.4, 2.6, 3.1] {
            let p = m.point(z);
            for q in [-2.0, -0.3, 0.4, 2.5] {
                let u = State::new(0.08, q);
                let du = State::new(0.01, -0.2);
                let (j, _) = m.source_jacobian(&u, &du, &p);
                for c in 0..2 {
                    let h = 1e-6 * u[c].abs();
                    let (mut up, mut dn) = (u, u);
                    up[c] += h;
                    dn[c] -= h;
                    let fd = (m.source(&up, &du, &p)[1] - m.source(&dn, &du, &p)[1]) / (2.0 * h);
                    let scale = fd.abs().max(j[(1, c)].abs()).max(1e-8);
                    assert!(
                        (fd - j[(1, c)]).abs() < 1e-6 * scale,
                        "{name} z {z} q {q} column {c}: analytic {} vs difference {fd}",
                        j[(1, c)]
                    );
                }
            }
        }
    }
}

#[test]
fn loss_names_parse_and_unknown_ones_are_refused() {
    for k in LossKind::ALL {
        assert_eq!(k.name().parse::<LossKind>().unwrap(), k);
    }
    let e = "borda".parse::<LossKind>().unwrap_err().to_string();
    assert!(e.contains("borda") && e.contains("young-tsai"), "{e}");
}

#[test]
fn a_segment_loss_that_does_not_fit_its_vessel_is_refused() {
    let fluid = Fluid::new(1.055, 0.04).unwrap();
    let law = YoungTsai::new(0.4, 0.2, 1.0).unwrap();
    let m = || ClassicalModel::new(vessel_on(Uniform::new(4.0, 0.2).unwrap()));
    // beyond the vessel's end
    let e = WithLoss::new(m(), SegmentLoss::new(law, &fluid).over(3.0, 5.0).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("z1") && e.contains('5'), "{e}");
    // built for other blood
    let other = Fluid::new(1.0, 0.04).unwrap();
    let e = WithLoss::new(m(), SegmentLoss::new(law, &other))
        .unwrap_err()
        .to_string();
    assert!(e.contains("density"), "{e}");
    // a throat wider than the vessel
    assert!(YoungTsai::new(0.2, 0.4, 1.0).is_err());
}

/// The paper's stenosis (SPEC section 6, CGS) with the wall `stiffening`
/// times stiffer than Table 1's.
fn paper_vessel(
    severity: f64,
    stiffening: f64,
) -> Vessel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>> {
    Vessel::new(
        PaperStenosis::new(6.0, 0.18, severity).unwrap(),
        SqrtAreaWall::thin_shell(0.06, 5.02e6 * stiffening, 0.5, 0.18, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(1.055, 0.04).unwrap(),
    )
    .unwrap()
}

fn steady_inlet_pressure<M: Model<f64>>(model: M) -> (f64, f64, usize) {
    let mut s = common::solvers::paper_solver(model, 100, 3);
    let r = SteadySolver::default().solve(&mut s).unwrap();
    let inlet = s.evaluate(0.0).unwrap();
    (inlet.pressure, inlet.flow, r.iterations)
}

/// In a near-rigid vessel the distributed loss adds exactly its
/// Borda–Carnot integral K (ρ/2) Q^2 (1/A_t - 1/A_0)^2 to the pressure
/// needed to drive the same flow (K = α = (γ + 2)/(γ + 1) = 11/10), for
/// both models; and Newton converges on the paper's own (compliant) three
/// cases with either loss.
#[test]
fn the_expansion_loss_adds_its_borda_carnot_drop_and_newton_converges() {
    let k = 11.0 / 10.0;
    for severity in [1.0 - 0.1394 / 0.18, 0.4, 0.5] {
        let loss = || ExpansionLoss::of_closure(&PowerLawProfile::from_gamma(9.0).unwrap());
        let (p_plain, q, _) =
            steady_inlet_pressure(ClassicalModel::new(paper_vessel(severity, 1e4)));
        let (p_loss, _, _) = steady_inlet_pressure(
            WithLoss::new(ClassicalModel::new(paper_vessel(severity, 1e4)), loss()).unwrap(),
        );
        let (at, a0) = (PI * (0.18 * (1.0 - severity)).powi(2), PI * 0.18 * 0.18);
        let expected = k * 0.5 * 1.055 * q * q * (1.0 / at - 1.0 / a0).powi(2);
        eprintln!(
            "severity {severity:.4}: p(0) {p_plain:.3} -> {p_loss:.3}, added {:.4}, \
             Borda–Carnot {expected:.4}",
            p_loss - p_plain
        );
        assert!(((p_loss - p_plain) / expected - 1.0).abs() < 1e-3);

        let fluid = Fluid::new(1.055, 0.04).unwrap();
        let law = YoungTsai::new(0.36, 0.36 * (1.0 - severity), 1.2).unwrap();
        let segment = SegmentLoss::new(law, &fluid).over(1.8, 3.0).unwrap();
        for lossy in [AnyLoss::Expansion(loss()), AnyLoss::Segment(segment)] {
            let name = lossy.name().to_string();
            let (p, _, iterations) = steady_inlet_pressure(
                WithLoss::new(ExtendedModel::new(paper_vessel(severity, 1.0)), lossy).unwrap(),
            );
            eprintln!(
                "  extended, compliant, {name}: p(0) {p:.3} in {iterations} Newton iterations"
            );
            assert!(iterations <= 20);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On random symmetric stenoses and states: the sink opposes the
    /// flow, vanishes at rest and where the lumen narrows in the
    /// direction of the flow, and mirrors with the flow.
    #[test]
    fn the_expansion_loss_opposes_the_flow_and_mirrors_with_it(
        severity in 0.05f64..0.8,
        width in 0.15f64..1.0,
        k in 0.0f64..2.0,
        zf in 0.01f64..0.99,
        af in 0.5f64..1.5,
        q in -5.0f64..5.0,
    ) {
        let g = Symmetric { length: 4.0, radius: 0.2, severity, width };
        let m = WithLoss::new(ClassicalModel::new(vessel_on(g)), ExpansionLoss::new(k).unwrap())
            .unwrap();
        let z = 4.0 * zf;
        let a = af * PI * g.radius(z).powi(2);
        let s = loss_share(&m, z, a, q);
        prop_assert!(s * q <= 0.0);
        prop_assert_eq!(loss_share(&m, z, a, 0.0), 0.0);
        if g.radius_derivative(z) * q <= 0.0 {
            prop_assert_eq!(s, 0.0);
        }
        let mirrored = loss_share(&m, 4.0 - z, a, -q);
        prop_assert!((s + mirrored).abs() <= 1e-11 * s.abs().max(1e-300));
    }
}

/// `WithLoss` evaluates the model's batch on its part of the points: the
/// batch equals the point-by-point flux and source (over more points than
/// one chunk of copied points), with and without a loss, for a run-time
/// model.
#[test]
fn the_lossy_batch_equals_the_pointwise_evaluation() {
    let vessel = paper_vessel(0.5, 1.0);
    for loss in [
        AnyLoss::None,
        AnyLoss::Expansion(ExpansionLoss::of_closure(&vessel.closure)),
    ] {
        let model = WithLoss::new(ModelKind::Extended.build(vessel.clone()), loss).unwrap();
        let n = 150;
        let z: Vec<f64> = (0..n).map(|i| 6.0 * (i as f64 + 0.5) / n as f64).collect();
        let points: Vec<_> = z.iter().map(|&z| model.point(z)).collect();
        let u: Vec<State<f64>> = points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let a0 = model.reference_area(p);
                State::new(a0 * (1.0 + 0.01 * (i % 7) as f64), 2.0 - 0.03 * i as f64)
            })
            .collect();
        let du: Vec<State<f64>> = (0..n).map(|i| State::new(1e-3 * i as f64, -0.1)).collect();
        let (mut flux, mut source) = (vec![State::zeros(); n], vec![State::zeros(); n]);
        model.flux_and_source_batch(&u, &du, &points, &mut flux, &mut source);
        for i in 0..n {
            let (f, s) = model.flux_and_source(&u[i], &du[i], &points[i]);
            assert_eq!((flux[i], source[i]), (f, s), "point {i}");
        }
    }
}
