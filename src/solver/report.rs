//! What a run reports, and when steady and periodic runs stop.

use std::time::Duration;

use crate::Real;
use crate::solver::observer::StopReason;

/// The report of every run segment (to a time, for a number of steps, to a
/// steady or to a periodic state).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RunReport<T> {
    /// Time reached.
    pub t: T,
    /// Steps taken in this segment.
    pub steps: usize,
    /// Wall-clock time of the segment.
    pub wall: Duration,
    /// Why it ended.
    pub stop: StopReason,
    /// Steady runs: the residual reached,
    /// [`SteadyProblem::residual_norm`](crate::numerics::newton::SteadyProblem::residual_norm)
    /// of the rate (u^{n+1} - u^n)/dt, in 1/time.
    pub residual: Option<T>,
    /// Periodic runs: the cardiac cycles run.
    pub cycles: Option<usize>,
    /// Periodic runs: the largest RMS change of pressure between the last
    /// two cycles over the probes (pressure units).
    pub periodic_change: Option<T>,
    /// Periodic runs of three cycles or more: the estimated distance of the
    /// last cycle from the periodic state, largest over the probes (pressure
    /// units; see [`PeriodicMeasure::Distance`]). Infinite while the change
    /// does not shrink from one cycle to the next.
    pub periodic_distance: Option<T>,
}

impl<T> RunReport<T> {
    /// A report with no residual, cycle count, periodic change or distance.
    pub fn new(t: T, steps: usize, wall: Duration, stop: StopReason) -> Self {
        Self {
            t,
            steps,
            wall,
            stop,
            residual: None,
            cycles: None,
            periodic_change: None,
            periodic_distance: None,
        }
    }
}

/// When to stop a steady-state run (`SteadyCriterion::default()
/// .tolerance(1e-6).max_time(20.0)`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SteadyCriterion<T> {
    /// Stop when the residual (relative change per unit time) falls below this.
    pub tolerance: T,
    /// Give up (with [`Error::SteadyStateNotReached`](crate::Error::SteadyStateNotReached)) at this time.
    pub max_time: T,
}

crate::setters::setters!(impl[T: Real] SteadyCriterion<T> { tolerance: T, max_time: T });

impl<T: Real> Default for SteadyCriterion<T> {
    /// Tolerance 1e-8 per unit time, at most 100 time units.
    fn default() -> Self {
        Self {
            tolerance: T::of(1e-8),
            max_time: T::of(100.0),
        }
    }
}

/// What a periodic run compares with its tolerance, at every probe.
///
/// Let d_n be the RMS change of pressure between cycles n - 1 and n at a
/// probe. Near the periodic state the error of each cycle is, to leading
/// order, the previous one times a contraction factor rho < 1 (for one
/// vessel whose Windkessel capacitor holds most of the compliance, rho is
/// about exp(-T / (R2 C)), T the period; larger in networks), so the error
/// left after cycle n is d_n rho / (1 - rho): larger than d_n itself once
/// rho > 1/2, and many times larger when the outlets charge over many
/// cycles (docs/theory.md §19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PeriodicMeasure {
    /// The change d_n between the last two cycles (openBF's and most peers'
    /// test). Reached after two cycles at the earliest, but it can stop a
    /// slowly converging run short of its periodic state by several times
    /// the tolerance.
    Change,
    /// The estimated distance of the last cycle from the periodic state:
    /// the larger of d_n and d_n rho / (1 - rho), with rho = d_n / d_(n-1),
    /// the ratio of the last two changes (so three cycles at the earliest),
    /// and infinite while the change does not shrink (rho >= 1). It
    /// assumes that one mode of convergence dominates, which holds once
    /// the fast transients of the first cycles have passed; at the third
    /// cycle, the earliest stop, the ratio may still be theirs and the
    /// estimate low (the upper thoracic aorta of docs/validation.md §12:
    /// 12.3 Pa estimated, 15.7 Pa left). A probe whose change is at the
    /// level of rounding (1000 machine epsilons of its RMS pressure) counts
    /// as converged. The default.
    #[default]
    Distance,
}

impl PeriodicMeasure {
    /// Every measure, in the order of [`PeriodicMeasure::NAMES`].
    pub const ALL: [PeriodicMeasure; 2] = [PeriodicMeasure::Change, PeriodicMeasure::Distance];
    /// The names [`PeriodicMeasure`] parses: `change`, `distance`.
    pub const NAMES: [&'static str; 2] = ["change", "distance"];

    /// The name the examples and the Python bindings use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Change => "change",
            Self::Distance => "distance",
        }
    }
}

impl std::str::FromStr for PeriodicMeasure {
    type Err = crate::Error;
    fn from_str(s: &str) -> Result<Self, crate::Error> {
        crate::error::parse_name(s, &Self::ALL, Self::name, "periodic measure")
    }
}

/// When a run of cardiac cycles has reached its periodic state
/// (`PeriodicCriterion::default().tolerance(1.0).max_cycles(50)`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PeriodicCriterion<T> {
    /// The cycle length; `None` takes the period of the inlet's waveform.
    pub period: Option<T>,
    /// Stop when the [`measure`](PeriodicCriterion::measure) is below this
    /// at every probe (pressure units; the default 133.322 is 1 mmHg in
    /// Pa, see [`PeriodicCriterion::cgs`]).
    pub tolerance: T,
    /// What is compared with the tolerance: the estimated distance from
    /// the periodic state (the default) or the change between the last two
    /// cycles.
    pub measure: PeriodicMeasure,
    /// Give up (with [`Error::PeriodicStateNotReached`](crate::Error::PeriodicStateNotReached)) after this many cycles:
    /// at least 3 for [`PeriodicMeasure::Distance`], 2 for
    /// [`PeriodicMeasure::Change`].
    pub max_cycles: usize,
    /// Pressure samples per cycle and probe for the RMS change.
    pub samples_per_cycle: usize,
}

/// 1 mmHg in Pa.
pub const MMHG_PA: f64 = 133.322;

crate::setters::setters!(impl[T: Real] PeriodicCriterion<T> {
    period: Option<T>,
    tolerance: T,
    measure: PeriodicMeasure,
    max_cycles: usize,
    samples_per_cycle: usize,
});

impl<T: Real> Default for PeriodicCriterion<T> {
    /// The inlet's period, an estimated distance from the periodic state of
    /// 1 mmHg in SI (133.322 Pa), 30 cycles, 100 samples.
    fn default() -> Self {
        Self {
            period: None,
            tolerance: T::of(MMHG_PA),
            measure: PeriodicMeasure::Distance,
            max_cycles: 30,
            samples_per_cycle: 100,
        }
    }
}

impl<T: Real> PeriodicCriterion<T> {
    /// The defaults with the tolerance 1 mmHg in CGS units (1333.22 dyn/cm²).
    pub fn cgs() -> Self {
        Self {
            tolerance: T::of(MMHG_PA * 10.0),
            ..Self::default()
        }
    }

    /// The same criterion with the change between the last two cycles as
    /// its measure ([`PeriodicMeasure::Change`], openBF's test).
    pub fn by_change(self) -> Self {
        Self {
            measure: PeriodicMeasure::Change,
            ..self
        }
    }
}
