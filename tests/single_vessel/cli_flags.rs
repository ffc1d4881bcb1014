//! The examples' flag parsing (`examples/common/cli.rs`): counts refuse a
//! sign, a fraction, an exponent and an overflow instead of rounding or
//! wrapping them; numbers must be finite; every message names the flag and
//! the value.

#[path = "../../examples/common/cli.rs"]
mod cli;

use bloodflow1d::prelude::ModelKind;

fn args(words: &[&str]) -> cli::Args<std::vec::IntoIter<String>> {
    cli::Args::new(
        words
            .iter()
            .map(|w| w.to_string())
            .collect::<Vec<_>>()
            .into_iter(),
    )
}

/// The first flag's value read with `read`.
fn first<V>(
    words: &[&str],
    read: impl Fn(&mut cli::Args<std::vec::IntoIter<String>>) -> Result<V, String>,
) -> Result<V, String> {
    let mut a = args(words);
    a.next_flag().expect("a flag");
    read(&mut a)
}

#[test]
fn counts_are_whole_numbers_that_fit() {
    assert_eq!(first(&["--elements", "40"], |a| a.count()), Ok(40));
    for bad in ["-1", "-5", "1e30", "2.5", "", "ten"] {
        let e = first(&["--elements", bad], |a| a.count()).unwrap_err();
        assert_eq!(
            e,
            format!("--elements: `{bad}` is not a whole number (0, 1, 2, ...)")
        );
    }
    let e = first(&["--degree", "99999999999999999999999"], |a| a.count()).unwrap_err();
    assert!(
        e.starts_with("--degree: `99999999999999999999999` is larger than"),
        "{e}"
    );
}

#[test]
fn numbers_are_finite_and_names_parse_with_their_own_message() {
    assert_eq!(first(&["--cfl", "0.25"], |a| a.number()), Ok(0.25));
    for bad in ["nan", "inf", "-inf", "1e400", "x"] {
        let e = first(&["--cfl", bad], |a| a.number()).unwrap_err();
        assert_eq!(e, format!("--cfl: `{bad}` is not a finite number"));
    }
    assert_eq!(
        first(&["--model", "classical"], |a| a.parsed::<ModelKind>()),
        Ok(ModelKind::Classical)
    );
    let e = first(&["--model", "nope"], |a| a.parsed::<ModelKind>()).unwrap_err();
    assert!(e.starts_with("--model: ") && e.contains("nope"), "{e}");
}

#[test]
fn a_missing_value_and_an_unknown_flag_are_named() {
    let e = first(&["--out"], |a| a.text()).unwrap_err();
    assert_eq!(e, "--out needs a value");
    let mut a = args(&["--frobnicate", "--out", "dir"]);
    assert_eq!(a.next_flag().as_deref(), Some("--frobnicate"));
    assert_eq!(a.unknown(), "unknown flag `--frobnicate` (see --help)");
    assert_eq!(a.next_flag().as_deref(), Some("--out"));
    assert_eq!(a.text().as_deref(), Ok("dir"));
    assert_eq!(a.next_flag(), None);
}
