//! What every example does with its command line: flags read one at a
//! time with typed values whose errors name the flag and the value, and a
//! `main` in which a bad flag exits with status 2 and a failed run with 1,
//! each with a one-line message on standard error.

#![allow(dead_code)]

use std::fmt::Display;
use std::str::FromStr;

/// Parses the flags with `parse`, then runs `run` on them.
pub fn main_with<O, E: Display>(
    parse: impl FnOnce() -> Result<O, String>,
    run: impl FnOnce(&O) -> Result<(), E>,
) {
    let options = or_exit(parse());
    if let Err(e) = run(&options) {
        eprintln!("error: {e}");
        std::process::exit(1)
    }
}

/// The parsed flags, or the parser's message and exit status 2.
pub fn or_exit<O>(parsed: Result<O, String>) -> O {
    parsed.unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    })
}

/// Makes the output folder `dir` (and its parents) and writes and removes
/// a probe file in it, so that an unusable `--out` (an existing file, a
/// path below `/dev/null`, a folder without write permission) is an error
/// naming the path before any work, not after the run.
pub fn output_dir(dir: &std::path::Path) -> Result<(), String> {
    let bad = |e: std::io::Error| format!("--out `{}`: cannot write there: {e}", dir.display());
    std::fs::create_dir_all(dir).map_err(bad)?;
    let probe = dir.join(".bloodflow1d-write-test");
    std::fs::write(&probe, b"").map_err(bad)?;
    std::fs::remove_file(&probe).map_err(bad)
}

/// A command line read flag by flag.
pub struct Args<I> {
    args: I,
    flag: String,
}

impl Args<std::iter::Skip<std::env::Args>> {
    /// The program's own command line (without the program's name).
    pub fn from_env() -> Self {
        Self::new(std::env::args().skip(1))
    }
}

impl<I: Iterator<Item = String>> Args<I> {
    pub fn new(args: I) -> Self {
        Self {
            args,
            flag: String::new(),
        }
    }

    /// The next flag (or positional argument); `None` at the end.
    pub fn next_flag(&mut self) -> Option<String> {
        self.flag = self.args.next()?;
        Some(self.flag.clone())
    }

    /// The current flag's value as given.
    pub fn text(&mut self) -> Result<String, String> {
        self.args
            .next()
            .ok_or_else(|| format!("{} needs a value", self.flag))
    }

    /// The current flag's value as a count (0, 1, 2, ...; a leading `+`
    /// is allowed): a minus sign, a fraction, an exponent or a count above
    /// `usize::MAX` is refused, not rounded or wrapped.
    pub fn count(&mut self) -> Result<usize, String> {
        let v = self.text()?;
        v.parse::<usize>().map_err(|e| match e.kind() {
            std::num::IntErrorKind::PosOverflow => {
                format!("{}: `{v}` is larger than {}", self.flag, usize::MAX)
            }
            _ => format!("{}: `{v}` is not a whole number (0, 1, 2, ...)", self.flag),
        })
    }

    /// The current flag's value as a finite number.
    pub fn number(&mut self) -> Result<f64, String> {
        let v = self.text()?;
        match v.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("{}: `{v}` is not a finite number", self.flag)),
        }
    }

    /// The current flag's value parsed as `V` (a name such as a model or a
    /// scheme), with `V`'s own message.
    pub fn parsed<V: FromStr>(&mut self) -> Result<V, String>
    where
        V::Err: Display,
    {
        let v = self.text()?;
        v.parse().map_err(|e| format!("{}: {e}", self.flag))
    }

    /// The message for a flag the example does not know.
    pub fn unknown(&self) -> String {
        format!("unknown flag `{}` (see --help)", self.flag)
    }
}
