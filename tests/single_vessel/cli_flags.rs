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

#[test]
fn an_unusable_output_folder_is_named_before_any_work() {
    let e = cli::output_dir(std::path::Path::new("/dev/null/x")).unwrap_err();
    assert!(
        e.starts_with("--out `/dev/null/x`: cannot write there"),
        "{e}"
    );
    let file = std::env::temp_dir().join(format!(
        "bloodflow1d-cli-out-is-a-file-{}",
        std::process::id()
    ));
    std::fs::write(&file, "").unwrap();
    let e = cli::output_dir(&file).unwrap_err();
    assert!(e.contains(&*file.to_string_lossy()), "{e}");
    let dir =
        std::env::temp_dir().join(format!("bloodflow1d-cli-out-{}/nested", std::process::id()));
    cli::output_dir(&dir).unwrap();
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "the probe is removed"
    );
}

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Any command line, read flag by flag with any reader: a value or a
    /// message naming the flag, never a panic.
    #[test]
    fn any_command_line_reads_or_names_the_flag(
        words in proptest::collection::vec(
            proptest::prop_oneof![
                proptest::sample::select(vec![
                    "--elements", "--degree", "--cfl", "--out", "--model", "-5", "1e30",
                    "99999999999999999999999", "nan", "inf", "", " ", "2.5", "+3", "0x10",
                    "classical", "extended", "--", "-",
                ]).prop_map(str::to_string),
                ".{0,12}",
            ],
            0..8,
        ),
        readers in proptest::collection::vec(0u8..4, 8),
    ) {
        let mut a = cli::Args::new(words.clone().into_iter());
        let mut k = 0;
        while let Some(flag) = a.next_flag() {
            let message = match readers[k % readers.len()] {
                0 => a.count().err(),
                1 => a.number().err(),
                2 => a.text().err(),
                _ => a.parsed::<ModelKind>().err(),
            };
            if let Some(m) = message {
                proptest::prop_assert!(m.starts_with(flag.as_str()), "{} for {:?}", m, words);
            }
            k += 1;
        }
    }
}
