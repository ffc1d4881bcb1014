//! Integration tests of one vessel: convergence, well-balanced schemes,
//! steady states, radial reconstruction, errors and invariants (and the
//! examples' flag parsing). One test
//! crate instead of one per file: every file here would otherwise link the
//! library and instantiate its generic solver again.
//!
//! Run one file's tests with its module name as the filter, e.g.
//! `cargo test --release --test single_vessel manufactured:: -- --nocapture`.

#[path = "../common/mod.rs"]
mod common;

mod breakpoints;
mod cli_flags;
mod errors;
mod inputs;
mod instruction_set;
mod low_order;
mod manufactured;
mod properties;
mod pulse;
mod radial;
mod runtime_choice;
mod single_precision;
mod steady_newton;
mod steady_ode;
mod uniform_equivalence;
mod units;
mod well_balanced;
