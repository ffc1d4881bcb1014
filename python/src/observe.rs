//! What the runs report while they go: a progress line every few seconds
//! (on request) and Ctrl-C, checked a few times a second, which stops the
//! run between steps and raises KeyboardInterrupt (the solver keeps the
//! state of its last step).

use std::time::{Duration, Instant};

use bloodflow1d::prelude::{Observer, Progress, ProgressPrinter};
use pyo3::prelude::*;

/// How often the run looks for a pending signal.
const SIGNAL_INTERVAL: Duration = Duration::from_millis(100);

/// The observer of a run started from Python.
pub struct PyObserver {
    printer: Option<ProgressPrinter>,
    last_check: Instant,
    /// The signal's exception (KeyboardInterrupt), if one stopped the run.
    pub interrupt: Option<PyErr>,
}

impl PyObserver {
    /// With a progress line labelled `label` every 5 s if `progress`.
    pub fn new(progress: bool, label: &str) -> Self {
        Self {
            printer: progress.then(|| ProgressPrinter::new(label, Duration::from_secs(5))),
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
        if let Some(printer) = &mut self.printer {
            printer.observe(p);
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
