//! openBF model files: every shipped model reads (strictly, or leniently
//! where openBF's own files misspell a key), conversions are exact, and
//! errors name the key, the vessel and the line.
#![cfg(feature = "serde")]

use bloodflow1d::io::openbf::{OpenBfModel, OpenBfOptions, Strictness};
use bloodflow1d::prelude::*;

fn data(name: &str) -> String {
    format!("{}/tests/data/openbf/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_shipped_models_read_strictly_except_the_misspelled_ones() {
    for (file, vessels) in [
        ("cca.yaml", 1),
        ("uta.yaml", 1),
        ("ibif.yaml", 3),
        ("adan56.yaml", 77),
    ] {
        let m = OpenBfModel::read(data(file), Strictness::Strict).unwrap();
        assert_eq!(m.vessels.len(), vessels, "{file}");
        assert!(m.warnings.is_empty());
    }
    // `gamma profile` (with a space) in openBF's Matthys file
    let err = OpenBfModel::read(data("invitro_model.yaml"), Strictness::Strict).unwrap_err();
    let Error::InvalidInput { line, reason, .. } = err else {
        panic!("expected InvalidInput, got {err:?}")
    };
    let text = std::fs::read_to_string(data("invitro_model.yaml")).unwrap();
    assert!(
        text.lines()
            .nth(line - 1)
            .unwrap()
            .contains("gamma profile")
    );
    assert!(reason.contains("`gamma profile`") && reason.contains("did you mean `gamma_profile`"));
    assert!(reason.contains("vessel `"), "{reason}");
    let m = OpenBfModel::read(data("invitro_model.yaml"), Strictness::Lenient).unwrap();
    assert_eq!(m.vessels.len(), 37);
    assert_eq!(m.warnings.len(), 37, "one misspelled key per vessel");
    assert!(
        m.vessels.iter().all(|v| v.gamma_profile == 2.0),
        "openBF's default"
    );
    // the circle of Willis: the same key, and four out-of-order inflow samples
    let err = OpenBfModel::read(data("circle_of_willis.yaml"), Strictness::Strict).unwrap_err();
    assert!(err.to_string().contains("gamma profile"));
    let m = OpenBfModel::read(data("circle_of_willis.yaml"), Strictness::Lenient).unwrap();
    let dropped: Vec<usize> = m
        .warnings
        .iter()
        .filter(|w| w.message.contains("sample dropped"))
        .map(|w| w.line)
        .collect();
    assert_eq!(dropped, vec![15, 86, 91, 96]);
    assert_eq!(m.vessels.len(), 33);
}

#[test]
fn the_tube_law_and_parameters_convert_exactly() {
    let m = OpenBfModel::read(data("ibif.yaml"), Strictness::Strict).unwrap();
    let options = OpenBfOptions::default();
    // parent: L 8.6e-2, E 500e3, R0 0.7581e-2, h0 0.9e-3, γ = 9
    let parent = m.vessel_model(&m.vessels[0], &options).unwrap();
    let p = parent.point(0.043);
    let a0 = std::f64::consts::PI * 0.7581e-2f64.powi(2);
    assert!((parent.reference_area(&p) / a0 - 1.0).abs() < 1e-14);
    // p = β'(sqrt(A/A0) - 1), β' = (4/3) E h0 / R0
    let beta = 4.0 / 3.0 * 500.0e3 * 0.9e-3 / 0.7581e-2;
    for ratio in [0.8, 1.0, 1.3] {
        let a = ratio * a0;
        let expected = beta * (ratio.sqrt() - 1.0);
        let got = parent.pressure(&State::new(a, 1e-5), &p);
        assert!(
            (got - expected).abs() <= 1e-12 * beta,
            "{got} vs {expected}"
        );
    }
    // α = 1 with friction 2 (γ + 2) π μ / ρ: the eigenvalues are U ± c
    let u = State::new(a0, 2.0e-5);
    let [lm, lp] = parent.eigenvalues(&u, &p);
    assert!(((lm + lp) / 2.0 - 2.0e-5 / a0).abs() < 1e-12);
    // ADAN56 has no h0: the empirical thickness of the local radius
    let adan = OpenBfModel::read(data("adan56.yaml"), Strictness::Strict).unwrap();
    let v = &adan.vessels[0];
    assert!(v.wall_thickness.is_none() && v.external_pressure == 10000.0);
    let model = adan.vessel_model(v, &options).unwrap();
    let q = model.point(0.0);
    let r0 = v.inlet_radius;
    let h0 = r0 * (0.2802 * (-505.3 * r0).exp() + 0.1324 * (-11.14 * r0).exp());
    let beta = 4.0 / 3.0 * v.young_modulus * h0 / r0;
    let a0 = model.reference_area(&q);
    let got = model.pressure(&State::new(1.21 * a0, 0.0), &q);
    assert!((got - (10000.0 + beta * 0.1)).abs() <= 1e-12 * beta);
    // the taper runs from Rp to Rd
    let end = model.point(v.length);
    assert!((model.reference_radius(&end) / v.outlet_radius - 1.0).abs() < 1e-14);
}

#[test]
fn errors_name_the_key_the_vessel_and_the_line() {
    let dir = std::env::temp_dir().join("bloodflow1d-openbf-errors");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(data("ibif.yaml")).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        std::fs::copy(data("ibif_inlet.dat"), dir.join("ibif_inlet.dat")).unwrap();
        p
    };
    let bad_number = write("number.yaml", &text.replace("E: 700.0e3", "E: stiff"));
    let err = OpenBfModel::read(&bad_number, Strictness::Lenient).unwrap_err();
    let Error::InvalidInput { line, reason, .. } = err else {
        panic!()
    };
    assert_eq!(line, 25);
    assert!(reason.contains("`E` in vessel `d1`"), "{reason}");
    let missing = write("missing.yaml", &text.replace("    L: 8.6e-2\n", ""));
    let err = OpenBfModel::read(&missing, Strictness::Strict).unwrap_err();
    assert!(
        err.to_string().contains("vessel `parent` has no `L`"),
        "{err}"
    );
    let typo = write(
        "typo.yaml",
        &text.replace(
            "    Cc: 3.6664e-10\n    inlet",
            "    CC: 3.6664e-10\n    inlet",
        ),
    );
    let err = OpenBfModel::read(&typo, Strictness::Strict).unwrap_err();
    let Error::InvalidInput { line, reason, .. } = err else {
        panic!()
    };
    assert_eq!(line, 31);
    assert!(
        reason.contains("unknown key `CC` in vessel `d1` (did you mean `Cc`?)"),
        "{reason}"
    );
    // leniently the key (misspelled in both daughters) is ignored, and they
    // have no compliance
    let m = OpenBfModel::read(&typo, Strictness::Lenient).unwrap();
    assert_eq!(m.warnings.len(), 2);
    assert!(m.warnings[1].message.contains("vessel `d2`"));
    assert_eq!(
        (m.vessels[1].compliance, m.vessels[2].compliance),
        (None, None)
    );
}
