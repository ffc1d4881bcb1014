//! The Boileau et al. (2015) benchmark cases in SI units: the single pulse
//! in a 10 m tube, the common carotid artery (CCA) and the upper thoracic
//! aorta (UTA) with their three-element Windkessel outlets and the inflow
//! tables shipped with openBF (copied, with their licence, to
//! `tests/data/openbf/`). Shared by `examples/boileau.rs` and
//! `tests/boileau.rs`.
//!
//! Parameters: `../shared/benchmarks/README.md` (Boileau et al. 2015, tables
//! of the paper). Two values are not in that table and come from elsewhere:
//! the UTA's diastolic reference pressure p_d = 9.467 kPa (the value the
//! paper's area and pressure tables imply; its print is garbled) and the
//! CCA's profile exponent ζ = 2 (openBF's `cca.yaml`, `gamma_profile: 2`; the
//! UTA uses ζ = 9 as in openBF's `uta.yaml`). Tube law p = p_d + (β/A_d)(√A -
//! √A_d), β = (4/3)√π E h; venous pressure 0.

#![allow(dead_code)]

use bloodflow1d::prelude::*;
use bloodflow1d::solver::End;

pub type BoileauVessel = Vessel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// One Boileau case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    pub name: &'static str,
    pub length: f64,
    pub radius: f64,
    pub thickness: f64,
    pub young: f64,
    pub diastolic_pressure: f64,
    pub density: f64,
    pub viscosity: f64,
    pub zeta: f64,
    /// R1, R2, C (None: absorbing outlet).
    pub windkessel: Option<(f64, f64, f64)>,
    /// The inflow table (None: the Gaussian pulse).
    pub inflow_file: Option<&'static str>,
}

pub const PULSE: Case = Case {
    name: "pulse",
    length: 10.0,
    radius: 0.01,
    thickness: 1.5e-3,
    young: 4.0e5,
    diastolic_pressure: 0.0,
    density: 1050.0,
    viscosity: 0.0,
    zeta: 9.0,
    windkessel: None,
    inflow_file: None,
};

pub const CCA: Case = Case {
    name: "cca",
    length: 0.126,
    radius: 3.0e-3,
    thickness: 3.0e-4,
    young: 7.0e5,
    diastolic_pressure: 10.9e3,
    density: 1060.0,
    viscosity: 4.0e-3,
    zeta: 2.0,
    windkessel: Some((2.4875e8, 1.8697e9, 1.7529e-10)),
    inflow_file: Some(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/openbf/cca_inlet.dat"
    )),
};

pub const UTA: Case = Case {
    name: "uta",
    length: 0.24137,
    radius: 1.2e-2,
    thickness: 1.2e-3,
    young: 4.0e5,
    diastolic_pressure: 9.467e3,
    density: 1060.0,
    viscosity: 4.0e-3,
    zeta: 9.0,
    windkessel: Some((1.1752e7, 1.1167e8, 1.0163e-8)),
    inflow_file: Some(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/openbf/uta_inlet.dat"
    )),
};

/// Peak inflow of the single pulse, m³/s.
pub const PULSE_PEAK: f64 = 1.0e-6;

/// The single pulse's inflow Q(t) = 1e-6 exp(-1e4 (t - 0.05)²) m³/s.
pub fn pulse_inflow(t: f64) -> f64 {
    PULSE_PEAK * (-1.0e4 * (t - 0.05) * (t - 0.05)).exp()
}

impl Case {
    /// The case by name.
    pub fn by_name(name: &str) -> Option<Case> {
        [PULSE, CCA, UTA].into_iter().find(|c| c.name == name)
    }

    /// A_d = π R_d².
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }

    /// β = (4/3) √π E h.
    pub fn beta(&self) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI.sqrt() * self.young * self.thickness
    }

    /// The wave speed at the reference state, c0 = sqrt(β / (2 ρ √A_d)).
    pub fn wave_speed(&self) -> f64 {
        (self.beta() / (2.0 * self.density * self.area().sqrt())).sqrt()
    }

    /// K_R = 2 (ζ + 2) π μ / ρ.
    pub fn friction(&self) -> f64 {
        2.0 * (self.zeta + 2.0) * std::f64::consts::PI * self.viscosity / self.density
    }

    pub fn vessel(&self) -> Result<BoileauVessel, Error> {
        Vessel::new(
            Uniform::new(self.length, self.radius)?,
            SqrtAreaWall::from_beta(self.beta(), self.area(), self.diastolic_pressure)?,
            PowerLawProfile::from_gamma(self.zeta)?,
            Fluid::with_dynamic_viscosity(self.density, self.viscosity)?,
        )
    }

    /// The inflow: the Gaussian pulse or the periodic table.
    pub fn inflow(&self) -> Result<Waveform<f64>, Error> {
        Ok(match self.inflow_file {
            None => Waveform::function(pulse_inflow),
            Some(path) => PeriodicSpline::read(path)?.into(),
        })
    }

    /// The outlet: absorbing for the pulse, the RCR Windkessel otherwise.
    pub fn outlet<M: Model<f64> + 'static>(&self) -> Result<End<f64, M>, Error> {
        Ok(match self.windkessel {
            None => Box::new(BoundaryCondition::non_reflecting()),
            Some((r1, r2, c)) => Box::new(ThreeElementWindkessel::new(r1, r2, c, 0.0)?),
        })
    }

    /// A solver for the case with the given model, degree and elements.
    pub fn solver<M: Model<f64> + 'static>(
        &self,
        model: M,
        degree: usize,
        elements: usize,
    ) -> Result<Solver<f64, M>, Error> {
        SolverBuilder::new(model)
            .degree(degree)
            .elements(elements)
            .inlet(BoundaryCondition::flow(self.inflow()?))
            .outlet(self.outlet()?)
            .build()
    }
}
