//! Conservation invariants of networks, checked with proptest on random
//! trees of 2 to 8 vessels (random lengths, radii, stiffnesses, meshes,
//! degrees and models): closed at rest they stay at rest, and with a pulse
//! the total volume (in the vessels plus what crossed the boundaries) is
//! conserved.

use crate::network_common;

use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver};
use network_common::{boundary_inflow, total_volume};
use proptest::prelude::*;

type Any = AnyModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

#[derive(Debug, Clone)]
struct Segment {
    /// The vessel whose outlet this one starts from (None for the root).
    parent: Option<usize>,
    length: f64,
    radius: f64,
    young: f64,
    elements: usize,
    degree: usize,
    extended: bool,
}

fn segment(parent: Option<usize>) -> impl Strategy<Value = Segment> {
    (
        0.02f64..0.2,
        1.0e-3f64..1.0e-2,
        2.0e5f64..1.0e6,
        2usize..6,
        0usize..4,
        any::<bool>(),
    )
        .prop_map(
            move |(length, radius, young, elements, degree, extended)| Segment {
                parent,
                length,
                radius,
                young,
                elements,
                degree,
                extended,
            },
        )
}

/// A random tree: vessel 0 is the root, vessel k >= 1 starts at the outlet
/// of a random earlier vessel.
fn tree() -> impl Strategy<Value = Vec<Segment>> {
    (2usize..=8)
        .prop_flat_map(|n| {
            let parents: Vec<_> = (1..n).map(|k| 0..k).collect();
            (Just(n), parents)
        })
        .prop_flat_map(|(_, parents)| {
            let mut segments = vec![segment(None).boxed()];
            segments.extend(parents.into_iter().map(|p| segment(Some(p)).boxed()));
            segments
        })
}

fn build(tree: &[Segment], inflow: Waveform<f64>) -> NetworkSolver<f64, Any> {
    let mut net = NetworkBuilder::new();
    let mut ids = Vec::new();
    for (k, s) in tree.iter().enumerate() {
        let wall = SqrtAreaWall::thin_shell(0.1 * s.radius, s.young, 0.5, s.radius, 0.0).unwrap();
        let vessel = Vessel::new(
            Uniform::new(s.length, s.radius).unwrap(),
            wall,
            PowerLawProfile::from_gamma(9.0).unwrap(),
            Fluid::with_dynamic_viscosity(1060.0, 4.0e-3).unwrap(),
        )
        .unwrap();
        let kind = if s.extended {
            ModelKind::Extended
        } else {
            ModelKind::Classical
        };
        let mut b = SolverBuilder::new(kind.build(vessel))
            .elements(s.elements)
            .degree(s.degree);
        if k == 0 {
            b = b.inlet(BoundaryCondition::flow(inflow.clone()));
        }
        if !tree.iter().any(|c| c.parent == Some(k)) {
            b = b.outlet(Resistance::new(1.0e8, 0.0).unwrap());
        }
        ids.push(net.add_vessel(format!("v{k}"), b));
    }
    for k in 0..tree.len() {
        let children: Vec<_> = (0..tree.len())
            .filter(|&c| tree[c].parent == Some(k))
            .map(|c| ids[c].inlet())
            .collect();
        if !children.is_empty() {
            net.join(std::iter::once(ids[k].outlet()).chain(children));
        }
    }
    net.build().unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn a_closed_tree_at_rest_stays_at_rest(tree in tree()) {
        let mut s = build(&tree, Waveform::from(0.0));
        s.advance_steps(200).unwrap();
        for i in 0..s.vessel_count() {
            let model = s.model(i).unwrap();
            let l = model.length();
            let a0 = model.reference_area(&model.point(0.0));
            let c0 = model.eigenvalues(&State::new(a0, 0.0), &model.point(0.0))[1];
            for k in 0..=8 {
                let x = s.evaluate(i, l * k as f64 / 8.0).unwrap();
                prop_assert!(x.flow.abs() <= 1e-12 * a0 * c0, "vessel {i}: Q = {:e}", x.flow);
                prop_assert!((x.area / a0 - 1.0).abs() <= 1e-12, "vessel {i}: A/A0 - 1 = {:e}",
                    x.area / a0 - 1.0);
            }
        }
    }

    #[test]
    fn a_pulse_through_a_tree_conserves_volume(tree in tree()) {
        let pulse = |t: f64| 1.0e-6 * (-1.0e5 * (t - 0.01) * (t - 0.01)).exp();
        let mut s = build(&tree, Waveform::from(pulse));
        let v0 = total_volume(&s);
        let mut worst = 0.0f64;
        let mut balance = 0.0;
        for _ in 0..20 {
            s.advance_steps(10).unwrap();
            balance = total_volume(&s) - v0 - boundary_inflow(&s);
            worst = worst.max(balance.abs() / v0);
        }
        let entered = s.flux_integrals(0).unwrap().0[0];
        prop_assert!(entered > 0.0, "the pulse entered");
        // relative to the total volume, and at the end to what entered
        prop_assert!(worst <= 1e-10, "volume balance {worst:e}");
        prop_assert!(balance.abs() <= 1e-8 * entered, "volume balance {:e} of what entered",
            balance.abs() / entered);
    }
}
