//! The Boileau et al. (2015) benchmark cases in SI units: the single pulse
//! in a 10 m tube, the common carotid artery (CCA), the upper thoracic aorta
//! (UTA) and the aortic bifurcation (ibif), with their three-element
//! Windkessel outlets and the inflow tables shipped with openBF (copied,
//! with their licence, to `tests/data/openbf/`). Shared by
//! `examples/boileau.rs` and `tests/networks/boileau.rs`.
//!
//! Parameters: `../shared/benchmarks/README.md` (Boileau et al. 2015, the
//! paper's tables). Tube law p = p_d + (β/A_d)(√A - √A_d), β = (4/3)√π E h;
//! venous pressure 0. Where the tables are silent or rounded, the values
//! come from the benchmark's own 1D results (its FVM code's files in the data
//! supplement, `../shared/benchmarks/boileau2015/`), as docs/validation.md
//! §16 shows by measurement:
//! - the diastolic reference pressure p_d: 10.933 kPa (CCA) and 9.4667 kPa
//!   (UTA, ibif), where the FVM's radius change is zero (a fit of its
//!   radius change against its pressure with the published stiffness
//!   leaves 0.01 Pa); the tables print 10.9 and 9.5 kPa and nothing for
//!   the UTA;
//! - the momentum-flux coefficient α = 1 (a flat profile in the convective
//!   term, as in openBF) with the friction of the profile exponent ζ: the
//!   FVM's pressure difference along the CCA is matched to 0.1 % with α = 1
//!   and to 1.5 % with the profile's α = 4/3;
//! - ζ = 2 for the CCA (openBF's `cca.yaml`; with ζ = 9 the FVM's pressure
//!   difference is missed by 30 %) and ζ = 9 elsewhere.

#![allow(dead_code)]

use bloodflow1d::network::{JunctionCoupling, PressureContinuity};
use bloodflow1d::prelude::*;
use bloodflow1d::solver::End;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver};

pub type BoileauVessel = Vessel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;
pub type BoileauModel = AnyModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// One Boileau case, or one artery of the bifurcation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    pub name: &'static str,
    pub length: f64,
    pub radius: f64,
    pub thickness: f64,
    pub young: f64,
    pub diastolic_pressure: f64,
    /// p_d as the paper's table prints it, where it differs.
    pub printed_diastolic_pressure: Option<f64>,
    pub density: f64,
    pub viscosity: f64,
    pub zeta: f64,
    /// The momentum-flux coefficient α (1: the benchmark's; None: the
    /// profile's (ζ + 2)/(ζ + 1)).
    pub alpha: Option<f64>,
    /// R1, R2, C (None: absorbing outlet, or a junction).
    pub windkessel: Option<(f64, f64, f64)>,
    /// The inflow table (None: the Gaussian pulse, or a daughter vessel).
    pub inflow_file: Option<&'static str>,
}

pub const PULSE: Case = Case {
    name: "pulse",
    length: 10.0,
    radius: 0.01,
    thickness: 1.5e-3,
    young: 4.0e5,
    diastolic_pressure: 0.0,
    printed_diastolic_pressure: None,
    density: 1050.0,
    viscosity: 0.0,
    zeta: 9.0,
    alpha: Some(1.0),
    windkessel: None,
    inflow_file: None,
};

pub const CCA: Case = Case {
    name: "cca",
    length: 0.126,
    radius: 3.0e-3,
    thickness: 3.0e-4,
    young: 7.0e5,
    diastolic_pressure: 10.933e3,
    printed_diastolic_pressure: Some(10.9e3),
    density: 1060.0,
    viscosity: 4.0e-3,
    zeta: 2.0,
    alpha: Some(1.0),
    windkessel: Some((2.4875e8, 1.8697e9, 1.7529e-10)),
    inflow_file: Some(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/openbf/cca_inlet.dat"
    )),
};

/// 9.4667 kPa (71 mmHg at 133.333 Pa each, as the FVM's files have it).
const P_D_AORTA: f64 = 28.4e3 / 3.0;

pub const UTA: Case = Case {
    name: "uta",
    length: 0.24137,
    radius: 1.2e-2,
    thickness: 1.2e-3,
    young: 4.0e5,
    diastolic_pressure: P_D_AORTA,
    printed_diastolic_pressure: None,
    density: 1060.0,
    viscosity: 4.0e-3,
    zeta: 9.0,
    alpha: Some(1.0),
    windkessel: Some((1.1752e7, 1.1167e8, 1.0163e-8)),
    inflow_file: Some(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/openbf/uta_inlet.dat"
    )),
};

/// The aortic bifurcation's parent (the abdominal aorta).
pub const IBIF_PARENT: Case = Case {
    name: "parent",
    length: 0.086,
    radius: 8.6e-3,
    thickness: 1.032e-3,
    young: 5.0e5,
    diastolic_pressure: P_D_AORTA,
    printed_diastolic_pressure: Some(9.5e3),
    density: 1060.0,
    viscosity: 4.0e-3,
    zeta: 9.0,
    alpha: Some(1.0),
    windkessel: None,
    inflow_file: Some(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/openbf/ibif_inlet.dat"
    )),
};

/// Each of the aortic bifurcation's two daughters (the common iliacs).
pub const IBIF_DAUGHTER: Case = Case {
    name: "daughter",
    length: 0.085,
    radius: 6.0e-3,
    thickness: 7.2e-4,
    young: 7.0e5,
    diastolic_pressure: P_D_AORTA,
    printed_diastolic_pressure: Some(9.5e3),
    density: 1060.0,
    viscosity: 4.0e-3,
    zeta: 9.0,
    alpha: Some(1.0),
    windkessel: Some((6.8123e7, 3.1013e9, 3.6664e-10)),
    inflow_file: None,
};

/// Peak inflow of the single pulse, m³/s.
pub const PULSE_PEAK: f64 = 1.0e-6;

/// The single pulse's inflow Q(t) = 1e-6 exp(-1e4 (t - 0.05)²) m³/s.
pub fn pulse_inflow(t: f64) -> f64 {
    PULSE_PEAK * (-1.0e4 * (t - 0.05) * (t - 0.05)).exp()
}

impl Case {
    /// The single-vessel case by name (pulse, cca, uta).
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

    /// The case with the velocity profile's own α = (ζ + 2)/(ζ + 1) in the
    /// momentum flux instead of the benchmark's α = 1.
    pub fn with_profile_alpha(self) -> Case {
        Case {
            alpha: None,
            ..self
        }
    }

    pub fn vessel(&self) -> Result<BoileauVessel, Error> {
        let profile = PowerLawProfile::from_gamma(self.zeta)?;
        let profile = match self.alpha {
            Some(alpha) => profile.with_momentum_coefficient(alpha)?,
            None => profile,
        };
        Vessel::new(
            Uniform::new(self.length, self.radius)?,
            SqrtAreaWall::from_beta(self.beta(), self.area(), self.diastolic_pressure)?,
            profile,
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

    /// A solver builder for the case with the given model, degree and
    /// elements.
    pub fn builder<M: Model<f64> + 'static>(
        &self,
        model: M,
        degree: usize,
        elements: usize,
    ) -> Result<SolverBuilder<f64, M>, Error> {
        Ok(SolverBuilder::new(model)
            .degree(degree)
            .elements(elements)
            .inlet(BoundaryCondition::flow(self.inflow()?))
            .outlet(self.outlet()?))
    }

    /// A solver for the case with the given model, degree and elements.
    pub fn solver<M: Model<f64> + 'static>(
        &self,
        model: M,
        degree: usize,
        elements: usize,
    ) -> Result<Solver<f64, M>, Error> {
        self.builder(model, degree, elements)?.build()
    }
}

/// How the aortic bifurcation is discretised and coupled.
#[derive(Debug, Clone, Copy)]
pub struct BifurcationSettings {
    pub kind: ModelKind,
    pub degree: usize,
    /// Elements per vessel.
    pub elements: usize,
    pub cfl: f64,
    /// Which pressure the junction keeps continuous.
    pub continuity: PressureContinuity,
}

impl Default for BifurcationSettings {
    /// Classical, P2 on 6 elements a vessel, CFL 0.5, total pressure.
    fn default() -> Self {
        Self {
            kind: ModelKind::Classical,
            degree: 2,
            elements: 6,
            cfl: 0.5,
            continuity: PressureContinuity::Total,
        }
    }
}

/// The aortic bifurcation: a parent and two equal daughters, joined at one
/// junction. Vessels 0, 1, 2: parent, d1, d2.
pub fn bifurcation(
    parent: Case,
    daughter: Case,
    settings: &BifurcationSettings,
) -> Result<NetworkSolver<f64, BoileauModel>, Error> {
    let BifurcationSettings {
        kind,
        degree,
        elements,
        cfl,
        continuity,
    } = *settings;
    let mut net = NetworkBuilder::new();
    net.cfl(cfl)
        .coupling(JunctionCoupling::default().continuity(continuity));
    let p = net.add_vessel(
        "parent",
        SolverBuilder::new(kind.build(parent.vessel()?))
            .degree(degree)
            .elements(elements)
            .inlet(BoundaryCondition::flow(parent.inflow()?)),
    );
    let mut ends = vec![p.outlet()];
    for name in ["d1", "d2"] {
        let d = net.add_vessel(
            name,
            SolverBuilder::new(kind.build(daughter.vessel()?))
                .degree(degree)
                .elements(elements)
                .outlet(daughter.outlet()?),
        );
        ends.push(d.inlet());
    }
    net.join(ends);
    net.build()
}
