//! Acceptance 7: invariants checked with proptest.

use crate::common;

use bloodflow1d::prelude::*;
use proptest::prelude::*;

type V = Vessel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn vessel(severity: f64, gamma: f64, stiffness: f64, nu: f64) -> V {
    Vessel::new(
        PaperStenosis::new(6.0, 0.18, severity).unwrap(),
        SqrtAreaWall::new(stiffness, 0.0).unwrap(),
        PowerLawProfile::from_gamma(gamma).unwrap(),
        Fluid::new(1.055, nu).unwrap(),
    )
    .unwrap()
}

/// Eigenvalues of a 2x2 matrix, ascending, from its characteristic polynomial.
fn eig2(m: [[f64; 2]; 2]) -> [f64; 2] {
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = (tr * tr / 4.0 - det).sqrt();
    [tr / 2.0 - disc, tr / 2.0 + disc]
}

fn fd_jacobian<M: BalanceLaw<f64>>(m: &M, u: &State<f64>, p: &M::Point) -> [[f64; 2]; 2] {
    let mut j = [[0.0; 2]; 2];
    for c in 0..2 {
        let h = 1e-6 * u[c].abs().max(1e-3);
        let mut up = *u;
        let mut dn = *u;
        up[c] += h;
        dn[c] -= h;
        let d = (m.flux(&up, p) - m.flux(&dn, p)) / (2.0 * h);
        j[0][c] = d[0];
        j[1][c] = d[1];
    }
    j
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn numerical_fluxes_are_consistent(
        severity in 0.05f64..0.9, gamma in 0.5f64..12.0, g in 1e4f64..1e8,
        z in 0.0f64..6.0, scale in 0.3f64..2.0, vel in -0.5f64..0.5,
    ) {
        let m = ExtendedModel::new(vessel(severity, gamma, g, 0.04));
        let p = m.point(z);
        let a = m.reference_area(&p) * scale;
        let c = (g * a.sqrt() / (2.0 * 1.055)).sqrt();
        let u = State::new(a, vel * c * a);
        let exact = m.flux(&u, &p);
        for (f, _) in [LocalLaxFriedrichs.flux(&m, &u, &u, &p), Hll.flux(&m, &u, &u, &p)] {
            for k in 0..2 {
                prop_assert!((f[k] - exact[k]).abs() <= 1e-12 * exact[k].abs().max(1e-300));
            }
        }
    }

    #[test]
    fn eigenvalues_match_finite_difference_jacobian(
        severity in 0.05f64..0.9, gamma in 0.5f64..12.0, g in 1e4f64..1e8,
        z in 0.0f64..6.0, scale in 0.3f64..2.0, vel in -0.5f64..0.5,
    ) {
        let classical = ClassicalModel::new(vessel(severity, gamma, g, 0.04));
        let extended = ExtendedModel::new(vessel(severity, gamma, g, 0.04));
        let check = |lam: [f64; 2], fd: [f64; 2]| {
            let s = lam[1].abs().max(lam[0].abs());
            (lam[0] - fd[0]).abs() < 1e-6 * s && (lam[1] - fd[1]).abs() < 1e-6 * s
        };
        let p = classical.point(z);
        let a = classical.reference_area(&p) * scale;
        let c = (g * a.sqrt() / (2.0 * 1.055)).sqrt();
        let u = State::new(a, vel * c * a);
        prop_assert!(check(classical.eigenvalues(&u, &p), eig2(fd_jacobian(&classical, &u, &p))));
        let p = extended.point(z);
        prop_assert!(check(extended.eigenvalues(&u, &p), eig2(fd_jacobian(&extended, &u, &p))));
    }

    #[test]
    fn pressure_and_area_round_trip(
        h in 0.001f64..0.2, e in 1e5f64..1e8, sigma in 0.0f64..0.5,
        r in 0.05f64..2.0, pext in -1e3f64..1e3, scale in 0.2f64..3.0,
    ) {
        use bloodflow1d::physics::wall::GeometryPoint;
        let wall = SqrtAreaWall::thin_shell(h, e, sigma, r, pext).unwrap();
        let pt = wall.point(&GeometryPoint { z: 0.0, radius: r, ..Default::default() });
        let a = wall.reference_area(&pt) * scale;
        let p = wall.pressure(a, &pt);
        let back = wall.area(p, &pt).unwrap();
        prop_assert!((back - a).abs() <= 1e-12 * a);
    }

    /// Random (also inadmissible) parameters: the builder returns a solver or
    /// a typed error, and never panics. Valid parameters build, unless the
    /// mesh is too coarse for the stenosis (its projected state at rest has
    /// A <= 0 somewhere: a typed error of its own).
    #[test]
    fn builder_never_panics(
        severity in -0.5f64..1.5, gamma in -2.0f64..12.0, nu in -0.1f64..0.1,
        h in -0.01f64..0.1, e in -1e6f64..1e7, sigma in -0.2f64..0.7,
        rho in -1.0f64..2.0, elements in 0usize..50, degree in 0usize..9,
        cfl in -0.5f64..1.5,
    ) {
        let result = (|| -> Result<_, Error> {
            let vessel = Vessel::new(
                PaperStenosis::new(6.0, 0.18, severity)?,
                SqrtAreaWall::thin_shell(h, e, sigma, 0.18, 0.0)?,
                PowerLawProfile::from_gamma(gamma)?,
                Fluid::new(rho, nu)?,
            )?;
            common::solvers::paper_builder(ExtendedModel::new(vessel), elements, degree).cfl(cfl).build()
        })();
        let valid = severity > 0.0 && severity < 1.0 && gamma > 0.0 && nu >= 0.0 && h > 0.0
            && e > 0.0 && (0.0..=0.5).contains(&sigma) && rho > 0.0 && elements > 0
            && degree <= 6 && cfl > 0.0 && cfl <= 1.0;
        match result {
            Ok(_) => prop_assert!(valid),
            Err(Error::UnresolvedInitialState { .. }) => prop_assert!(valid && severity > 0.5),
            Err(e) => prop_assert!(!valid, "{}", e),
        }
    }

    /// The models' branch-free batch admissibility scan finds exactly the
    /// first state that the pointwise test rejects, for batches of any
    /// length with bad entries (zero, negative, infinite or NaN area or
    /// flow) anywhere.
    #[test]
    fn batch_admissibility_matches_pointwise(
        len in 0usize..40,
        bad in proptest::collection::vec((0usize..40, 0usize..7), 0..4),
    ) {
        let model = ExtendedModel::new(vessel(0.5, 9.0, 1e5, 0.04));
        let p = model.point(1.0);
        let mut u: Vec<State<f64>> =
            (0..len).map(|i| State::new(0.1 + 0.001 * i as f64, 2.0 - 0.1 * i as f64)).collect();
        for &(i, kind) in &bad {
            if i < len {
                match kind {
                    0 => u[i][0] = 0.0,
                    1 => u[i][0] = -0.05,
                    2 => u[i][0] = f64::INFINITY,
                    3 => u[i][0] = f64::NAN,
                    4 => u[i][1] = f64::NEG_INFINITY,
                    5 => u[i][1] = f64::NAN,
                    _ => u[i][0] = -0.0,
                }
            }
        }
        let points = vec![p; len];
        let expected = u.iter().position(|x| !model.is_admissible(x, &p));
        prop_assert_eq!(model.first_inadmissible(&u, &points), expected);
        let classical = ClassicalModel::new(vessel(0.5, 9.0, 1e5, 0.04));
        prop_assert_eq!(classical.first_inadmissible(&u, &points), expected);
    }
}
