//! A seeded fuzz of the readers (issue 25): mutants of the shipped openBF
//! model files and inflow tables (byte flips; numbers replaced by 0, -1,
//! 1e308, NaN, inf and the like; keys renamed; values of another type;
//! lines deleted, repeated and swapped; deep nesting; anchors and aliases)
//! are read, built and stepped. Each must give a typed error or a usable
//! model: no panic, no hang, and no non-finite state after a successful
//! build or step (an abort ends the test binary, so it cannot pass).
//!
//! 2,000 mutants per reader by default (about 20 s in release on this
//! machine); `BLOODFLOW1D_FUZZ_MUTANTS=20000` for the longer run of
//! docs/limits.md, `BLOODFLOW1D_FUZZ_SEED` for other mutants.
#![cfg(feature = "serde")]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bloodflow1d::io::openbf::{OpenBfModel, OpenBfOptions, Strictness};
use bloodflow1d::prelude::*;

/// The longest a mutant may take before it counts as a hang (a correct
/// mutant takes milliseconds; the bound is loose for a loaded machine).
const HANG: Duration = Duration::from_secs(20);

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/openbf")
        .join(name)
}

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// xorshift64*: a small seeded generator, so that a failing mutant can be
/// made again from its seed and index.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
}

const NUMBERS: [&str; 16] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    ".nan",
    ".inf",
    "-.inf",
    "NaN",
    "inf",
    "1e19",
    "1e6",
    "2.5",
    "1e-9",
    "99999999999999999999",
];
const VALUES: [&str; 9] = [
    "[1, 2]", "{a: 1}", "text", "~", "true", "''", "[]", "- 1", "\"1e3\"",
];
const KEYS: [&str; 14] = [
    "L",
    "E",
    "R0",
    "Rp",
    "Rd",
    "h0",
    "R1",
    "R2",
    "Cc",
    "Rt",
    "sn",
    "tn",
    "label",
    "inlet_file",
];
const BYTES: &[u8] = b":-[]{}&*#'\"\n \t,0123456789.eE+-xyz!|>%@`";

/// Where the numbers of `text` are: (start, end) byte ranges of maximal
/// runs of digits, signs, points and exponents that contain a digit.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let numeric = |c: u8| c.is_ascii_digit() || matches!(c, b'.' | b'-' | b'+' | b'e' | b'E');
        if b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'.') && i + 1 < b.len() && b[i + 1].is_ascii_digit())
        {
            let start = i;
            while i < b.len() && numeric(b[i]) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// One mutation of a text.
fn mutate_once(text: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match rng.below(9) {
        0 => {
            let mut bytes = text.as_bytes().to_vec();
            if !bytes.is_empty() {
                let i = rng.below(bytes.len());
                bytes[i] = BYTES[rng.below(BYTES.len())];
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
        1 | 2 => {
            let found = numbers(text);
            if found.is_empty() {
                return text.to_string();
            }
            let (a, b) = found[rng.below(found.len())];
            format!("{}{}{}", &text[..a], rng.pick(&NUMBERS), &text[b..])
        }
        3 => {
            // rename a key, or give it a value of another type
            let key = rng.pick(&KEYS);
            let pattern = format!("{key}: ");
            let Some(at) = text
                .match_indices(&pattern)
                .map(|(i, _)| i)
                .nth(rng.below(3))
            else {
                return text.to_string();
            };
            if rng.below(2) == 0 {
                let renamed = rng.pick(&KEYS);
                format!("{}{renamed}: {}", &text[..at], &text[at + pattern.len()..])
            } else {
                let end = text[at..].find('\n').map_or(text.len(), |e| at + e);
                format!(
                    "{}{pattern}{}{}",
                    &text[..at],
                    rng.pick(&VALUES),
                    &text[end..]
                )
            }
        }
        4..=6 if !lines.is_empty() => {
            let i = rng.below(lines.len());
            let mut l: Vec<&str> = lines.clone();
            match rng.below(3) {
                0 => {
                    l.remove(i);
                }
                1 => l.insert(i, lines[i]),
                _ => l.swap(i, rng.below(lines.len())),
            }
            l.join("\n") + "\n"
        }
        7 => {
            // deep nesting, as flow lists or as block entries
            let n = 1 + rng.below(200);
            let nested = if rng.below(2) == 0 {
                format!("deep: {}1{}", "[".repeat(n), "]".repeat(n))
            } else {
                format!("deep:\n  {}1", "- ".repeat(n))
            };
            format!("{text}{nested}\n")
        }
        _ => {
            let bomb = "a: &a [1, 1]\nb: &b [*a, *a, *a]\nc: [*b, *b, *b]\n";
            format!("{bomb}{text}")
        }
    }
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut t = text.to_string();
    for _ in 0..1 + rng.below(2) {
        t = mutate_once(&t, rng);
    }
    t
}

/// Runs `f` for a mutant, failing on a panic or a hang.
fn guarded(what: &str, f: impl FnOnce()) {
    let start = Instant::now();
    if let Err(p) = catch_unwind(AssertUnwindSafe(f)) {
        let message = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        panic!("{what}: panicked: {message}");
    }
    assert!(start.elapsed() < HANG, "{what}: took {:?}", start.elapsed());
}

/// How far the mutants got: read, built, stepped (each counted per
/// strictness).
#[derive(Debug, Default, Clone, Copy)]
struct Reached {
    mutants: usize,
    read: usize,
    built: usize,
    stepped: usize,
}

/// Reads a mutant model both ways, builds what reads and steps what
/// builds; every state it reaches must be finite.
fn exercise_model(path: &Path, what: &str, reached: &mut Reached) {
    for strictness in [Strictness::Strict, Strictness::Lenient] {
        let Ok(model) = OpenBfModel::read(path, strictness) else {
            continue;
        };
        reached.read += 1;
        // small limits: a mutant's length is the limit's business, not
        // the machine's memory
        let options = OpenBfOptions::default().limits(Limits::new(2_000, 200_000));
        let Ok(builder) = model.network(&options) else {
            continue;
        };
        let Ok(mut net) = builder.build() else {
            continue;
        };
        reached.built += 1;
        assert!(
            net.state_vector().iter().all(|x| x.is_finite()),
            "{what}: non-finite state after build"
        );
        if net.advance_steps(2).is_ok() {
            reached.stepped += 1;
            assert!(
                net.state_vector().iter().all(|x| x.is_finite()),
                "{what}: non-finite state after two steps"
            );
        }
    }
}

/// The mutants of `files` (name, text) that `mutated` selects, each
/// written into `dir` beside the other files unchanged and exercised.
fn fuzz(
    dir: &Path,
    files: &[(&str, String)],
    mutated: usize,
    model: &str,
    seed: u64,
    count: u64,
) -> Reached {
    let mut reached = Reached::default();
    std::fs::create_dir_all(dir).unwrap();
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let (name, text) = &files[mutated];
    for k in 0..count {
        let mut rng = Rng::new(seed ^ (k << 20) ^ (mutated as u64) << 40);
        let mutant = mutate(text, &mut rng);
        std::fs::write(dir.join(name), &mutant).unwrap();
        let what = format!("{name} mutant {k} of seed {seed}");
        reached.mutants += 1;
        guarded(&what, || {
            exercise_model(&dir.join(model), &what, &mut reached)
        });
        if name.ends_with(".dat") {
            guarded(&what, || {
                let path = dir.join(name);
                for table in [
                    PeriodicSpline::<f64>::read(&path),
                    PeriodicSpline::<f64>::read_piecewise_linear(&path),
                ]
                .into_iter()
                .flatten()
                {
                    assert!(table.mean().is_finite(), "{what}: mean {}", table.mean());
                    for j in 0..16 {
                        let t = table.period() * j as f64 / 16.0;
                        assert!(table.at(t).is_finite(), "{what}: at({t})");
                    }
                }
            });
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
    println!("{name}: {reached:?}");
    reached
}

/// The fuzz reaches every stage: most mutants are errors, but some must
/// read, build and step, or the mutants test nothing beyond the parser.
fn assert_reaches_every_stage(r: Reached) {
    if r.mutants == 0 {
        return;
    }
    let share = |n: usize| n as f64 / (2 * r.mutants) as f64;
    assert!(
        share(r.read) > 0.05 && share(r.built) > 0.03 && share(r.stepped) > 0.03,
        "{r:?}"
    );
}

fn shipped(names: &[&'static str]) -> Vec<(&'static str, String)> {
    names
        .iter()
        .map(|&n| (n, std::fs::read_to_string(data(n)).unwrap()))
        .collect()
}

#[test]
fn mutants_of_the_yaml_models_are_typed_errors_or_usable_models() {
    let count = env_number("BLOODFLOW1D_FUZZ_MUTANTS", 2000);
    let seed = env_number("BLOODFLOW1D_FUZZ_SEED", 25);
    let dir = std::env::temp_dir().join(format!("bloodflow1d-fuzz-yaml-{}", std::process::id()));
    // ibif (three vessels, Windkessels) and cca (one vessel), in turn
    let ibif = shipped(&["ibif.yaml", "ibif_inlet.dat"]);
    let r = fuzz(
        &dir.join("ibif"),
        &ibif,
        0,
        "ibif.yaml",
        seed,
        count.div_ceil(2),
    );
    assert_reaches_every_stage(r);
    let cca = shipped(&["cca.yaml", "cca_inlet.dat"]);
    let r = fuzz(&dir.join("cca"), &cca, 0, "cca.yaml", seed + 1, count / 2);
    assert_reaches_every_stage(r);
}

#[test]
fn mutants_of_the_inflow_tables_are_typed_errors_or_usable_tables() {
    let count = env_number("BLOODFLOW1D_FUZZ_MUTANTS", 2000);
    let seed = env_number("BLOODFLOW1D_FUZZ_SEED", 25);
    let dir = std::env::temp_dir().join(format!("bloodflow1d-fuzz-dat-{}", std::process::id()));
    let ibif = shipped(&["ibif.yaml", "ibif_inlet.dat"]);
    let r = fuzz(&dir.join("ibif"), &ibif, 1, "ibif.yaml", seed + 2, count);
    assert_reaches_every_stage(r);
}
