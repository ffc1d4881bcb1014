//! What a run reports, and when steady and periodic runs stop.

use std::time::Duration;

use crate::Real;
use crate::solver::observer::StopReason;

/// The report of every run segment (to a time, for a number of steps, to a
/// steady or to a periodic state).
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl<T> RunReport<T> {
    /// A report with no residual, cycle count or periodic change.
    pub fn new(t: T, steps: usize, wall: Duration, stop: StopReason) -> Self {
        Self {
            t,
            steps,
            wall,
            stop,
            residual: None,
            cycles: None,
            periodic_change: None,
        }
    }
}

/// When to stop a steady-state run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyCriterion<T> {
    /// Stop when the residual (relative change per unit time) falls below this.
    pub tolerance: T,
    /// Give up (with [`Error::SteadyStateNotReached`](crate::Error::SteadyStateNotReached)) at this time.
    pub max_time: T,
}

impl<T: Real> Default for SteadyCriterion<T> {
    /// Tolerance 1e-8 per unit time, at most 100 time units.
    fn default() -> Self {
        Self {
            tolerance: T::of(1e-8),
            max_time: T::of(100.0),
        }
    }
}

/// When a run of cardiac cycles has reached its periodic state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicCriterion<T> {
    /// The cycle length; `None` takes the period of the inlet's waveform.
    pub period: Option<T>,
    /// Stop when the RMS change of pressure between consecutive cycles is
    /// below this at every probe (pressure units; the default 133.322 is
    /// 1 mmHg in Pa, see [`PeriodicCriterion::cgs`]).
    pub tolerance: T,
    /// Give up (with [`Error::PeriodicStateNotReached`](crate::Error::PeriodicStateNotReached)) after this many cycles.
    pub max_cycles: usize,
    /// Pressure samples per cycle and probe for the RMS change.
    pub samples_per_cycle: usize,
}

/// 1 mmHg in Pa.
pub const MMHG_PA: f64 = 133.322;

impl<T: Real> Default for PeriodicCriterion<T> {
    /// The inlet's period, 1 mmHg in SI (133.322 Pa), 30 cycles, 100 samples.
    fn default() -> Self {
        Self {
            period: None,
            tolerance: T::of(MMHG_PA),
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
}
