//! openBF inputs checked before any work (issue 25's reproducers): meshes
//! beyond the limits, outlet keys that are zero or missing, parameters
//! that overflow the wall stiffness.
#![cfg(feature = "serde")]

use bloodflow1d::io::openbf::{OpenBfModel, OpenBfOptions, Strictness};
use bloodflow1d::prelude::*;

fn data(name: &str) -> String {
    format!("{}/tests/data/openbf/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// ibif.yaml with `edit` applied, written (with its inflow table) to a
/// directory of its own, and read strictly.
fn ibif_with(name: &str, edit: impl Fn(&str) -> String) -> Result<OpenBfModel, Error> {
    let dir =
        std::env::temp_dir().join(format!("bloodflow1d-inputs-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(data("ibif.yaml")).unwrap();
    let edited = edit(&text);
    assert_ne!(edited, text, "the edit {name} must change the file");
    let path = dir.join("ibif.yaml");
    std::fs::write(&path, edited).unwrap();
    std::fs::copy(data("ibif_inlet.dat"), dir.join("ibif_inlet.dat")).unwrap();
    OpenBfModel::read(&path, Strictness::Strict)
}

/// The error of building the network of `model` at the default options.
fn build_error(model: &OpenBfModel) -> Error {
    match model.network(&OpenBfOptions::default()) {
        Err(e) => e,
        Ok(b) => match b.build() {
            Err(e) => e,
            Ok(_) => panic!("the network built"),
        },
    }
}

/// The outlet error of d1 (which must name `key`), as its reason.
fn outlet_reason(model: &OpenBfModel) -> String {
    match model.network(&OpenBfOptions::default()) {
        Err(Error::InvalidInput { reason, .. }) => reason,
        Err(e) => panic!("expected InvalidInput, got {e}"),
        Ok(_) => panic!("the network was made"),
    }
}

#[test]
fn a_vessel_too_long_for_its_mesh_is_refused_before_meshing() {
    // 1e19 m once panicked with `capacity overflow`, 1e6 m aborted the
    // process allocating 4.8 GB
    for length in ["1.0e19", "1.0e6"] {
        let m = ibif_with(&format!("length{length}"), |t| {
            t.replace("L: 8.6e-2", &format!("L: {length}"))
        })
        .unwrap();
        let started = std::time::Instant::now();
        let e = build_error(&m);
        assert!(
            started.elapsed().as_secs_f64() < 10.0,
            "not refused before meshing"
        );
        let Error::InVessel { vessel, source, .. } = &e else {
            panic!("{e}")
        };
        assert_eq!(vessel, "parent");
        let Error::TooManyElements {
            length: l,
            element_length,
            elements,
            limit,
        } = **source
        else {
            panic!("{source}")
        };
        let want: f64 = length.parse().unwrap();
        assert_eq!((l, limit), (want, 1_000_000));
        assert!((element_length / 0.02 - 1.0).abs() < 1e-12);
        assert!((elements / (want / 0.02) - 1.0).abs() < 1e-12);
        assert!(e.to_string().contains("vessel `parent`"), "{e}");
    }
    // an element length of 1e-9 m
    let m = OpenBfModel::read(data("ibif.yaml"), Strictness::Strict).unwrap();
    let fine = OpenBfOptions::default().element_length(1e-9);
    let e = m.network(&fine).err().expect("refused");
    assert!(
        e.to_string().contains("Limits::max_elements_per_vessel"),
        "{e}"
    );
    // the limits are the user's to set: the vessels have 5 elements of
    // at most 2 cm, 30 unknowns each at P2
    let limits =
        |elements, unknowns| OpenBfOptions::default().limits(Limits::new(elements, unknowns));
    assert!(m.network(&limits(5, 90)).unwrap().build().is_ok());
    let e = m.network(&limits(4, 90)).err().expect("refused");
    assert!(e.to_string().contains("needs 5e0 elements"), "{e}");
    let e = m
        .network(&limits(5, 89))
        .unwrap()
        .build()
        .err()
        .expect("refused");
    assert!(
        matches!(e, Error::TooManyUnknowns { unknowns, limit: 89 } if unknowns == 90.0),
        "{e}"
    );
}

#[test]
fn outlet_keys_of_zero_are_what_openbf_documents_or_an_error_naming_the_key() {
    // Cc: 0 once silently became a resistance
    let m = ibif_with("cc0", |t| t.replacen("Cc: 3.6664e-10", "Cc: 0.0", 1)).unwrap();
    let r = outlet_reason(&m);
    assert!(r.contains("`Cc` = 0") && r.contains("vessel `d1`"), "{r}");
    // R1: 0 with R2 and Cc once said "no `R1`, `R2`, `Cc` or `Rt` given":
    // the RC Windkessel, whose capacitor sees the outlet pressure itself
    let m = ibif_with("r10", |t| t.replacen("R1: 6.8123e7", "R1: 0.0", 1)).unwrap();
    let mut net = m
        .network(&OpenBfOptions::default())
        .unwrap()
        .build()
        .unwrap();
    net.advance_to(0.01).unwrap();
    let d1 = net.vessel_index("d1").unwrap();
    let pc = net
        .vessel(d1)
        .unwrap()
        .auxiliary(Side::Right, "capacitor_pressure")
        .expect("a capacitor");
    let p = net
        .vessel(d1)
        .unwrap()
        .end_sample(Side::Right)
        .unwrap()
        .pressure;
    assert!((p - pc).abs() <= 1e-9 * p.abs().max(1.0), "p {p} pc {pc}");
    // negative values, Rt beside Windkessel keys, resistances all 0
    let m = ibif_with("r2neg", |t| t.replacen("R2: 3.1013e9", "R2: -1.0", 1)).unwrap();
    assert!(outlet_reason(&m).contains("`R2` = -1e0 is negative"));
    let m = ibif_with("both", |t| {
        t.replacen("Cc: 3.6664e-10", "Cc: 3.6664e-10\n    Rt: 0.5", 1)
    })
    .unwrap();
    assert!(outlet_reason(&m).contains("`Rt` and Windkessel keys"));
    let m = ibif_with("zeros", |t| {
        t.replacen(
            "    R1: 6.8123e7\n    R2: 3.1013e9\n    Cc: 3.6664e-10\n",
            "    R1: 0.0\n",
            1,
        )
    })
    .unwrap();
    assert!(outlet_reason(&m).contains("`R1` and `R2` are 0"));
    let m = ibif_with("none", |t| {
        t.replacen(
            "    R1: 6.8123e7\n    R2: 3.1013e9\n    Cc: 3.6664e-10\n",
            "",
            1,
        )
    })
    .unwrap();
    assert!(outlet_reason(&m).contains("no outlet keys"));
    // Rt: 0 is openBF's absorbing outlet
    let m = ibif_with("rt0", |t| {
        t.replacen(
            "    R1: 6.8123e7\n    R2: 3.1013e9\n    Cc: 3.6664e-10\n",
            "    Rt: 0.0\n",
            1,
        )
    })
    .unwrap();
    assert!(
        m.network(&OpenBfOptions::default())
            .unwrap()
            .build()
            .is_ok()
    );
}

#[test]
fn parameters_that_overflow_the_wall_are_refused_at_build() {
    // E or h0 of 1e308 once built and evaluated to p = -inf
    for (name, from, to) in [
        ("young", "E: 500.0e3", "E: 1.0e308"),
        ("thickness", "h0: 0.9e-3", "h0: 1.0e308"),
    ] {
        let m = ibif_with(name, |t| t.replacen(from, to, 1)).unwrap();
        let e = build_error(&m);
        let Error::InVessel { vessel, source, .. } = &e else {
            panic!("{name}: {e}")
        };
        assert_eq!(vessel, "parent");
        assert!(
            matches!(**source, Error::InvalidDerivedQuantity { .. }),
            "{name}: {source}"
        );
    }
}
