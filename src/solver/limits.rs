//! Resource limits: how large a mesh and a model may be, checked before
//! anything is allocated, so that a length in the wrong units or a typo in
//! an element count is a typed error instead of an allocation that aborts
//! the process.

use crate::error::Error;

/// The largest mesh and model a builder accepts
/// ([`SolverBuilder::limits`](crate::solver::SolverBuilder::limits),
/// [`NetworkBuilder::limits`](crate::solver::network::NetworkBuilder::limits)).
///
/// The defaults fit a workstation: a vessel of one million elements, and
/// 20 million DG unknowns in all (a model holds about 30 numbers per
/// unknown across its state, Runge–Kutta stages and quadrature scratch, so
/// 20 million unknowns take about 5 GB). Raise them on a larger machine.
///
/// ```
/// use bloodflow1d::prelude::*;
/// use bloodflow1d::solver::Limits;
/// let vessel = Vessel::new(Uniform::new(10.0_f64, 0.5)?, SqrtAreaWall::new(2.0e6, 0.0)?,
///     PowerLawProfile::poiseuille(), Fluid::new(1.06, 0.035)?)?;
/// let too_fine = SolverBuilder::new(ClassicalModel::new(vessel))
///     .elements(100_000_000_000)
///     .inlet(BoundaryCondition::flow(1.0))
///     .outlet(BoundaryCondition::pressure(0.0))
///     .build();
/// assert!(matches!(too_fine, Err(Error::TooManyElements { .. })));
/// assert_eq!(Limits::default().max_elements_per_vessel, 1_000_000);
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct Limits {
    /// The most elements one vessel may have (default 1,000,000).
    pub max_elements_per_vessel: usize,
    /// The most DG unknowns (2 (k + 1) per element, summed over the
    /// vessels) a model may have (default 20,000,000).
    pub max_unknowns: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_elements_per_vessel: 1_000_000,
            max_unknowns: 20_000_000,
        }
    }
}

impl Limits {
    /// Limits of the given sizes.
    pub fn new(max_elements_per_vessel: usize, max_unknowns: usize) -> Self {
        Self {
            max_elements_per_vessel,
            max_unknowns,
        }
    }

    /// An error unless `elements` elements (a real number: a count
    /// computed from lengths may not fit any integer) on a vessel of
    /// length `length` fit.
    pub fn check_elements(&self, length: f64, elements: f64) -> Result<(), Error> {
        if elements <= self.max_elements_per_vessel as f64 {
            return Ok(());
        }
        Err(Error::TooManyElements {
            length,
            element_length: length / elements,
            elements,
            limit: self.max_elements_per_vessel,
        })
    }

    /// An error unless `unknowns` DG unknowns fit.
    pub fn check_unknowns(&self, unknowns: f64) -> Result<(), Error> {
        if unknowns <= self.max_unknowns as f64 {
            return Ok(());
        }
        Err(Error::TooManyUnknowns {
            unknowns,
            limit: self.max_unknowns,
        })
    }
}

/// How short a time step may get before a run stops with
/// [`Error::TimeStepCollapsed`]: the stable step of an explicit scheme
/// shrinks without bound when a state goes singular (a stenosis throat
/// closing, a wave steepening into a shock), and a run would crawl on for
/// ever ([`Simulation::set_step_floor`](crate::solver::Simulation::set_step_floor)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum StepFloor<T> {
    /// Below both the given fraction of the run's span (t_end - t in
    /// `advance_to`, the period in `run_periodic`, max_time - t in
    /// `run_to_steady`) and [`COLLAPSE`] times the run's first step: a
    /// step that has collapsed a millionfold within a run that it could
    /// not finish in ten billion steps. The default fraction is 1e-10.
    /// Single steps (`step`, `advance_steps`) belong to no run and are
    /// not checked.
    RelativeToRun(T),
    /// Below a step in the model's time unit, on every step.
    Absolute(T),
    /// No floor.
    Off,
}

/// How far a run's step may fall below its first step before
/// [`StepFloor::RelativeToRun`] stops it (if it is also below its
/// fraction of the span).
pub const COLLAPSE: f64 = 1e-6;

impl<T: crate::Real> Default for StepFloor<T> {
    fn default() -> Self {
        StepFloor::RelativeToRun(T::of(1e-10))
    }
}

impl<T: crate::Real> StepFloor<T> {
    /// An error unless the fraction or the step is positive and finite.
    pub fn validate(self) -> Result<(), crate::ParameterError> {
        match self {
            StepFloor::RelativeToRun(r) => {
                crate::error::check("step_floor", r, "a fraction in (0, 1)", |r| {
                    r > T::zero() && r < T::one()
                })
            }
            StepFloor::Absolute(dt) => {
                crate::error::check("step_floor", dt, "a positive step", |d| d > T::zero())
            }
            StepFloor::Off => Ok(T::zero()),
        }
        .map(drop)
    }

    /// The floor in a run of the given span whose first step was
    /// `first_step` (both None: single steps).
    pub fn for_run(self, span: Option<T>, first_step: Option<T>) -> T {
        match (self, span, first_step) {
            (StepFloor::RelativeToRun(r), Some(s), Some(d)) => (r * s).min(T::of(COLLAPSE) * d),
            (StepFloor::Absolute(dt), _, _) => dt,
            _ => T::zero(),
        }
    }
}

/// The smallest ratio of the step an end's relaxation allows (2 CFL τ,
/// [`EndCondition::relaxation_time`](crate::numerics::ends::EndCondition::relaxation_time))
/// to the step its vessel's waves allow (CFL h_min / ((2k + 1) max |λ|))
/// that a builder accepts: below it, a run would take at least a million
/// steps per step the waves need ([`Error::StiffEnd`]). A Windkessel's
/// compliance in the wrong units (or 1e-30) is the usual cause.
pub const STIFF_END_RATIO: f64 = 1e-6;

/// The DG unknowns of `elements` elements of degree `degree` (two
/// conserved variables), as a real number.
pub(crate) fn unknowns(elements: usize, degree: usize) -> f64 {
    2.0 * elements as f64 * (degree as f64 + 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_beyond_any_integer_are_refused_with_the_lengths() {
        let l = Limits::default();
        assert!(l.check_elements(1.0, 1e6).is_ok());
        match l.check_elements(1e19, 1e19 / 0.02) {
            Err(Error::TooManyElements {
                length,
                element_length,
                elements,
                limit,
            }) => {
                assert_eq!((length, limit), (1e19, 1_000_000));
                assert!((element_length - 0.02).abs() < 1e-15);
                assert_eq!(elements, 5e20);
            }
            other => panic!("{other:?}"),
        }
        assert!(l.check_elements(1.0, f64::NAN).is_err());
        assert!(l.check_unknowns(2e7).is_ok());
        assert!(l.check_unknowns(2e7 + 1.0).is_err());
        assert_eq!(unknowns(10, 2), 60.0);
    }
}
