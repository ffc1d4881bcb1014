//! Shared test support.
#![allow(dead_code)]
pub mod cases;
pub mod jacobian;
pub mod mms;
pub mod solvers;
