//! Observers of a run (argmin style): called after every step with the
//! solver's progress and state; returning `false` stops the run, and the
//! report says why it stopped ([`StopReason`]).

use std::time::{Duration, Instant};

use crate::Real;
use crate::solver::probe::TimeSeries;

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// It reached what it was asked for (the end time, the step count, the
    /// steady or the periodic tolerance).
    Reached,
    /// An observer returned `false`.
    Observer,
}

impl StopReason {
    /// `"reached"` or `"observer"` (the name the Python bindings report).
    pub fn name(self) -> &'static str {
        match self {
            Self::Reached => "reached",
            Self::Observer => "observer",
        }
    }
}

/// What an observer sees after each step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Progress<'a, T> {
    /// Time.
    pub t: T,
    /// Steps taken so far (in total).
    pub steps: usize,
    /// Last time step.
    pub dt: T,
    /// Steady-state residual (steady runs only).
    pub residual: Option<T>,
    /// Cardiac cycles completed and the last cycle-to-cycle change
    /// (periodic runs only).
    pub cycle: Option<(usize, T)>,
    /// The estimated distance from the periodic state (periodic runs, from
    /// the third cycle; see
    /// [`PeriodicMeasure::Distance`](crate::solver::PeriodicMeasure::Distance)).
    pub periodic_distance: Option<T>,
    /// Wall-clock time since the run started.
    pub wall: Duration,
    /// The solver's full state vector (see
    /// [`Solver::state_vector`](crate::solver::Solver::state_vector)).
    pub state: &'a [T],
    /// The probes' time series so far.
    pub probes: &'a [TimeSeries<T>],
}

/// Monitors a run; return `false` to stop it early.
pub trait Observer<T> {
    /// Called after every step.
    fn observe(&mut self, progress: &Progress<'_, T>) -> bool;
}

impl<T> Observer<T> for () {
    fn observe(&mut self, _: &Progress<'_, T>) -> bool {
        true
    }
}

/// Prints a progress line to stderr at most every `interval`, and at the
/// end of every cycle of a periodic run (with the cycle's change and
/// estimated distance from the periodic state).
#[derive(Debug, Clone)]
pub struct ProgressPrinter {
    label: String,
    interval: Duration,
    last: Option<Instant>,
}

impl ProgressPrinter {
    /// A printer with the given label, printing every `interval`.
    pub fn new(label: impl Into<String>, interval: Duration) -> Self {
        Self {
            label: label.into(),
            interval,
            last: None,
        }
    }
}

impl<T: Real> Observer<T> for ProgressPrinter {
    fn observe(&mut self, p: &Progress<'_, T>) -> bool {
        let now = Instant::now();
        // every cycle's end too: its change and distance are what a user
        // watching a periodic run waits for
        if p.cycle.is_some() || self.last.is_none_or(|l| now - l >= self.interval) {
            self.last = Some(now);
            let mut res = p
                .residual
                .map(|r| format!(", residual {:.3e}", r.as_f64()))
                .unwrap_or_default();
            if let Some((c, change)) = p.cycle {
                res += &format!(", cycle {c}, change {:.3e}", change.as_f64());
            }
            if let Some(d) = p.periodic_distance {
                res += &format!(", distance {:.3e}", d.as_f64());
            }
            eprintln!(
                "[{}] t = {:.6}, step {}, dt = {:.3e}{} ({:.1} s)",
                self.label,
                p.t.as_f64(),
                p.steps,
                p.dt.as_f64(),
                res,
                p.wall.as_secs_f64()
            );
        }
        true
    }
}
