//! Integration tests of networks, 0D ends, stenosis losses, openBF model
//! files, Boileau et al.'s benchmarks and sweeps. One test crate instead of
//! one per file: every file here would otherwise link the library and
//! instantiate its generic solver again.
//!
//! Run one file's tests with its module name as the filter, e.g.
//! `cargo test --release --test networks boileau:: -- --nocapture`.

#[path = "../common/mod.rs"]
mod common;
#[path = "../network_common/mod.rs"]
mod network_common;

mod boileau;
mod fuzz;
mod inputs;
mod mass_balance;
mod multirate;
mod network;
mod network_properties;
mod openbf;
mod openbf_networks;
mod outlets;
mod stenosis_loss;
mod sweep;
