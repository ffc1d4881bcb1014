//! What the runs report while they go: a progress line every few seconds
//! (on request, written to Python's `sys.stderr`, so that it shows in
//! Jupyter) and Ctrl-C, checked a few times a second, which stops the run
//! between steps and raises KeyboardInterrupt (the solver keeps the state
//! of its last step).

use std::time::{Duration, Instant};

use bloodflow1d::prelude::{Observer, Progress};
use pyo3::prelude::*;

/// How often the run looks for a pending signal.
const SIGNAL_INTERVAL: Duration = Duration::from_millis(100);

/// How often a progress line is written.
const PROGRESS_INTERVAL: Duration = Duration::from_secs(5);

/// The observer of a run started from Python.
pub struct PyObserver {
    /// The progress line's label and when it was last written.
    printer: Option<(String, Option<Instant>)>,
    last_check: Instant,
    /// The signal's exception (KeyboardInterrupt), if one stopped the run.
    pub interrupt: Option<PyErr>,
}

impl PyObserver {
    /// With a progress line labelled `label` every 5 s if `progress`.
    pub fn new(progress: bool, label: &str) -> Self {
        Self {
            printer: progress.then(|| (label.to_string(), None)),
            last_check: Instant::now(),
            interrupt: None,
        }
    }

    /// The run's result, or the signal's exception if one stopped it.
    pub fn result<R>(self, r: PyResult<R>) -> PyResult<R> {
        match self.interrupt {
            Some(e) => Err(e),
            None => r,
        }
    }
}

impl Observer<f64> for PyObserver {
    fn observe(&mut self, p: &Progress<'_, f64>) -> bool {
        if let Some((label, last)) = &mut self.printer {
            let now = Instant::now();
            if p.cycle.is_some() || last.is_none_or(|l| now - l >= PROGRESS_INTERVAL) {
                *last = Some(now);
                let mut line = format!(
                    "[{label}] t = {:.6}, step {}, dt = {:.3e}",
                    p.t, p.steps, p.dt
                );
                if let Some(r) = p.residual {
                    line += &format!(", residual {r:.3e}");
                }
                if let Some((c, change)) = p.cycle {
                    line += &format!(", cycle {c}, change {change:.3e}");
                }
                if let Some(d) = p.periodic_distance {
                    line += &format!(", distance {d:.3e}");
                }
                line += &format!(" ({:.1} s)\n", p.wall.as_secs_f64());
                Python::attach(|py| {
                    // a closed or replaced stderr must not stop the run
                    let _ = py
                        .import("sys")
                        .and_then(|sys| sys.getattr("stderr"))
                        .and_then(|err| err.call_method1("write", (line,)));
                });
            }
        }
        if self.last_check.elapsed() >= SIGNAL_INTERVAL {
            self.last_check = Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.interrupt = Some(e);
                return false;
            }
        }
        true
    }
}
