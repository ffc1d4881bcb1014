//! What every example's `main` does with its flags and its run: a bad flag
//! exits with status 2, a failed run with 1, each with its message on
//! standard error.

/// Parses the flags with `parse`, then runs `run` on them.
pub fn main_with<O, E: std::fmt::Display>(
    parse: impl FnOnce() -> Result<O, String>,
    run: impl FnOnce(&O) -> Result<(), E>,
) {
    let options = match parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2)
        }
    };
    if let Err(e) = run(&options) {
        eprintln!("error: {e}");
        std::process::exit(1)
    }
}
