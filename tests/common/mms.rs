//! Manufactured solution (MMS) for the 1D blood-flow equations, with exact
//! forcing terms.
//!
//! **GENERATED FILE — do not edit by hand.** Produced by the sympy script
//! `tests/common/mms_derivation.py` (run `python3 tests/common/mms_derivation.py
//! --check` from the crate root to regenerate and re-verify). All derivatives
//! are exact (symbolic); common subexpressions are eliminated with `sympy.cse`.
//!
//! PDE in physical variables, conservative form, `u = (A, Q)`:
//!
//! ```text
//!   d/dt u + d/dz F(u, z) = S(u, u_z, z) + f(z, t)
//! ```
//!
//! Constants: rho = 1, nu = 0.05, gamma = 9, alpha = (gamma+2)/(gamma+1),
//! G = 10 (wall stiffness), p_ext = 0, K_R = 2 pi (gamma+2) nu, s = gamma+2.
//!
//! Geometry on z in [0, 1]:
//! `R0(z) = 0.25 (1 - 0.3 exp(-(z-0.5)^2/0.02))`, `A0 = pi R0^2`,
//! `sqrtA0 = sqrt(pi) R0`.
//!
//! Classical model:
//!
//! ```text
//!   F = [ Q, alpha Q^2/A + G A^(3/2)/(3 rho) ]
//!   S = [ 0, -K_R Q/A + (G/rho) A d/dz(sqrtA0) ]
//! ```
//!
//! Extended model, `a(z) = alpha + alpha_c(z)`, `alpha_c = -(2/35) (R0')^2`:
//!
//! ```text
//!   F = [ Q, a(z) Q^2/A + G A^(3/2)/(3 rho) ]
//!   S = [ 0, -K_R Q/A + (G/rho) A d/dz(sqrtA0) + (Q^2/A) d/dz(alpha_c)
//!            - s nu ( (Q_z - (Q/A) A_z) d/dz(ln R0) + Q d2/dz2(ln R0) ) ]
//! ```
//!
//! Manufactured solution:
//!
//! ```text
//!   A(z,t) = A0(z) (1 + 0.1 sin(2 pi (z - t)))
//!   Q(z,t) = 0.05 + 0.02 cos(2 pi z) sin(2 pi t) + 0.01 sin(2 pi (z - 0.7 t))
//! ```
//!
//! Forcing `f = d/dt u + d/dz[F(u(z,t), z)] - S(u, u_z, z)`, where d/dz is the
//! total derivative (through u and through the explicit z-dependence of the
//! geometry). `f[0]` is the mass-equation forcing, `f[1]` the momentum one.
//!
//! The generated expressions use the `pub const`s below symbolically and call
//! `r0`/`dr0`/`d2r0`, so they stay consistent if a constant is changed (the
//! script's numerical cross-checks assume the values listed above). The
//! functions ending in `_at` are the same solution and forcing with the
//! geometry values `r = R0(z)`, `dr = R0'(z)`, `d2r = R0''(z)` as arguments,
//! for any other geometry (the tests use a linear taper). Note that
//! in the extended model the `(Q^2/A) d/dz(alpha_c)` source term cancels the
//! `alpha_c'` part of `d/dz(a Q^2/A)` exactly, so `R0''` enters `f[1]` only
//! through the viscous `d2/dz2(ln R0)` term.
#![allow(dead_code)]

use std::f64::consts::PI;

/// Blood density.
pub const RHO: f64 = 1.0;
/// Kinematic viscosity.
pub const NU: f64 = 0.05;
/// Velocity-profile exponent.
pub const GAMMA: f64 = 9.0;
/// Wall stiffness `G` in `p = G (sqrt(A) - sqrt(A0))`-type laws.
pub const STIFFNESS_G: f64 = 10.0;
/// Vessel length.
pub const LENGTH: f64 = 1.0;
/// Unstenosed radius.
pub const RMAX: f64 = 0.25;
/// Stenosis severity (fractional radius reduction at the throat).
pub const SEVERITY: f64 = 0.3;
/// Stenosis centre.
pub const CENTER: f64 = 0.5;
/// Squared stenosis width in the Gaussian `exp(-(z - CENTER)^2 / WIDTH_SQ)`.
pub const WIDTH_SQ: f64 = 0.02;

/// Reference radius `R0(z)`.
#[allow(clippy::all, unused_parens)]
#[rustfmt::skip]
pub fn r0(z: f64) -> f64 {
    -RMAX*(SEVERITY*(-(CENTER - z).powi(2)/WIDTH_SQ).exp() - 1.0)
}

/// Exact first derivative `R0'(z)`.
#[allow(clippy::all, unused_parens)]
#[rustfmt::skip]
pub fn dr0(z: f64) -> f64 {
    let x0 = WIDTH_SQ.recip();
    let x1 = CENTER - z;
    -2.0*RMAX*SEVERITY*x0*x1*(-x0*x1.powi(2)).exp()
}

/// Exact second derivative `R0''(z)`.
#[allow(clippy::all, unused_parens)]
#[rustfmt::skip]
pub fn d2r0(z: f64) -> f64 {
    let x0 = WIDTH_SQ.recip();
    let x1 = x0*(CENTER - z).powi(2);
    2.0*RMAX*SEVERITY*x0*(-2.0*x1 + 1.0)*(-x1).exp()
}

/// Manufactured solution `[A, Q]` at `(z, t)` for any geometry:
/// `r = R0(z)`, `dr = R0'(z)`, `d2r = R0''(z)` as they occur.
#[allow(clippy::all, unused_parens)]
#[rustfmt::skip]
pub fn exact_at(z: f64, t: f64, r: f64) -> [f64; 2] {
    let x0 = 2.0*t;
    let x1 = 2.0*z;
    let x2 = -x1;
    [
        -PI*r.powi(2)*((PI*(x0 + x2)).sin()/10.0 - 1.0),
        (PI*x1).cos()*(PI*x0).sin()/50.0 - (PI*(7.0*t/5.0 + x2)).sin()/100.0 + (1.0/20.0),
    ]
}

/// Manufactured solution `[A, Q]` at `(z, t)` on the stenosis `r0`.
pub fn exact(z: f64, t: f64) -> [f64; 2] {
    exact_at(z, t, r0(z))
}

/// Exact forcing `[f_mass, f_momentum]` for the classical model for any geometry:
/// `r = R0(z)`, `dr = R0'(z)`, `d2r = R0''(z)` as they occur.
#[allow(clippy::all, unused_parens)]
#[rustfmt::skip]
pub fn forcing_classical_at(z: f64, t: f64, r: f64, dr: f64) -> [f64; 2] {
    let x0 = 2.0*z;
    let x1 = PI*x0;
    let x2 = 2.0*t;
    let x3 = PI*x2;
    let x4 = 2.0*x3.sin();
    let x5 = x4*x1.sin();
    let x6 = -x0;
    let x7 = 7.0*t/5.0 + x6;
    let x8 = PI*x7;
    let x9 = x8.cos();
    let x10 = r.powi(2);
    let x11 = PI*(x2 + x6);
    let x12 = x11.cos();
    let x13 = PI*x12;
    let x14 = x1.cos();
    let x15 = x11.sin();
    let x16 = -x15 + 10.0;
    let x17 = x16*dr;
    let x18 = PI.powf(1.5);
    let x19 = RHO.recip();
    let x20 = x10.recip();
    let x21 = GAMMA + 2.0;
    let x22 = x16.recip();
    let x23 = x14*x4 - x8.sin() + 5.0;
    let x24 = (GAMMA + 1.0).recip();
    let x25 = x24*x23.powi(2);
    let x26 = x20*x21;
    [
        PI*(-x5 + x9 - 10.0*x10*x13)/50.0,
        -7.0*PI*x9/500.0 + PI*x14*x3.cos()/25.0 - x12*x25*x26/(x16.powi(2)*500.0) + NU*x20*x21*x22*x23/5.0 - STIFFNESS_G*x10*x17*x18*x19/10.0 - x22*x23*x24*x26*(x5 - (PI*x7).cos())/250.0 - x21*x22*x25*dr/(PI*r.powi(3)*500.0) + STIFFNESS_G*x10*x18*x19*(-x15/10.0 + 1.0).sqrt()*(x17 + x13*r)/10.0,
    ]
}

/// Exact forcing `[f_mass, f_momentum]` for the classical model on the stenosis `r0`.
pub fn forcing_classical(z: f64, t: f64) -> [f64; 2] {
    forcing_classical_at(z, t, r0(z), dr0(z))
}

/// Exact forcing `[f_mass, f_momentum]` for the extended model
/// (variable Coriolis coefficient + viscous taper terms) for any geometry:
/// `r = R0(z)`, `dr = R0'(z)`, `d2r = R0''(z)` as they occur.
#[allow(clippy::all, unused_parens)]
#[rustfmt::skip]
pub fn forcing_extended_at(z: f64, t: f64, r: f64, dr: f64, d2r: f64) -> [f64; 2] {
    let x0 = r.powi(2);
    let x1 = 2.0*t;
    let x2 = 2.0*z;
    let x3 = -x2;
    let x4 = x1 + x3;
    let x5 = PI*x4;
    let x6 = x5.cos();
    let x7 = PI*x2;
    let x8 = PI*x1;
    let x9 = 2.0*x8.sin();
    let x10 = x9*x7.sin();
    let x11 = 7.0*t/5.0 + x3;
    let x12 = PI*x11;
    let x13 = x12.cos();
    let x14 = x10 - x13;
    let x15 = x7.cos();
    let x16 = PI.powf(1.5);
    let x17 = RHO.recip();
    let x18 = x5.sin();
    let x19 = x18 - 10.0;
    let x20 = x0.recip();
    let x21 = GAMMA + 2.0;
    let x22 = NU*x21;
    let x23 = x15*x9 + 5.0;
    let x24 = x23 - x12.sin();
    let x25 = x19.recip();
    let x26 = x24*x25;
    let x27 = dr.powi(2);
    let x28 = 2.0*x27 - 35.0*x21/(GAMMA + 1.0);
    let x29 = x24.powi(2);
    let x30 = r.recip();
    let x31 = -PI*x11;
    let x32 = -PI*x4;
    let x33 = x32.sin() + 10.0;
    [
        PI*(-x14 - 10.0*PI*x0*x6)/50.0,
        -7.0*PI*x13/500.0 + PI*x15*x8.cos()/25.0 - x20*x22*x26/5.0 - x22*x30*(2.0*dr*(PI*x10 - PI*x31.cos() + x30*(x23 + x31.sin())*(x33*dr + PI*r*x32.cos())/x33) - x24*(d2r - x27*x30))/100.0 - x14*x20*x26*x28/8750.0 + x20*x28*x29*x6/(x19.powi(2)*17500.0) - x25*x28*x29*dr/(PI*r.powi(3)*17500.0) + STIFFNESS_G*x0*x16*x17*x19*dr/10.0 + STIFFNESS_G*x0*x16*x17*(-x18/10.0 + 1.0).sqrt()*(-x19*dr + PI*x6*r)/10.0,
    ]
}

/// Exact forcing `[f_mass, f_momentum]` for the extended model
/// (variable Coriolis coefficient + viscous taper terms) on the stenosis `r0`.
pub fn forcing_extended(z: f64, t: f64) -> [f64; 2] {
    forcing_extended_at(z, t, r0(z), dr0(z), d2r0(z))
}
