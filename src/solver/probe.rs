//! Probes: time series of p, Q, A and U at chosen positions, recorded
//! while a solver steps and written as CSV.

use crate::Real;
use crate::error::Error;

/// A quantity of the solution at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Pressure p.
    Pressure,
    /// Flow rate Q.
    Flow,
    /// Area A.
    Area,
    /// Mean velocity U = Q/A.
    Velocity,
}

/// Where and how often to record.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe<T> {
    /// A name for output (`"inlet"`, `"z=0.05"`, ...).
    pub name: String,
    /// Position in [0, L].
    pub z: T,
    /// Record after every `every`-th step (1: every step).
    pub every: usize,
}

/// The time series recorded by one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries<T> {
    /// The probe.
    pub probe: Probe<T>,
    /// Times.
    pub t: Vec<T>,
    /// Pressure.
    pub pressure: Vec<T>,
    /// Flow rate.
    pub flow: Vec<T>,
    /// Area.
    pub area: Vec<T>,
    /// Mean velocity.
    pub velocity: Vec<T>,
}

impl<T: Real> TimeSeries<T> {
    pub(crate) fn new(probe: Probe<T>) -> Self {
        Self {
            probe,
            t: Vec::new(),
            pressure: Vec::new(),
            flow: Vec::new(),
            area: Vec::new(),
            velocity: Vec::new(),
        }
    }

    pub(crate) fn push(&mut self, t: T, s: &crate::solver::Sample<T>) {
        self.t.push(t);
        self.pressure.push(s.pressure);
        self.flow.push(s.flow);
        self.area.push(s.area);
        self.velocity.push(s.velocity);
    }

    /// Forgets what was recorded.
    pub fn clear(&mut self) {
        self.t.clear();
        self.pressure.clear();
        self.flow.clear();
        self.area.clear();
        self.velocity.clear();
    }

    /// The recorded values of one quantity.
    pub fn values(&self, q: Quantity) -> &[T] {
        match q {
            Quantity::Pressure => &self.pressure,
            Quantity::Flow => &self.flow,
            Quantity::Area => &self.area,
            Quantity::Velocity => &self.velocity,
        }
    }

    /// The time mean of one quantity over the recorded span,
    /// ∫ y dt / (t_last - t_first) by the trapezoid rule (NaN with fewer
    /// than two records).
    pub fn time_mean(&self, q: Quantity) -> T {
        let (t, y) = (&self.t, self.values(q));
        if t.len() < 2 {
            return T::nan();
        }
        let mut s = T::zero();
        for i in 1..t.len() {
            s += T::of(0.5) * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
        }
        s / (t[t.len() - 1] - t[0])
    }

    /// Writes the series as CSV with header `t,pressure,flow,area,velocity` (the
    /// fields' names, as the Python tables have them).
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>) -> Result<(), Error> {
        crate::io::csv::write_columns(
            path,
            &["t", "pressure", "flow", "area", "velocity"],
            &[
                &self.t,
                &self.pressure,
                &self.flow,
                &self.area,
                &self.velocity,
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::Sample;

    #[test]
    fn time_mean_is_exact_for_a_linear_record_on_uneven_steps() {
        let mut s = TimeSeries::new(Probe {
            name: "p".into(),
            z: 0.0_f64,
            every: 1,
        });
        assert!(s.time_mean(Quantity::Pressure).is_nan());
        // p = 2 + 3 t sampled at uneven times: mean over [1, 5] is 2 + 3 * 3
        for t in [1.0, 1.5, 4.0, 5.0] {
            let sample = Sample {
                z: 0.0,
                area: 1.0,
                flow: 0.0,
                velocity: 0.0,
                pressure: 2.0 + 3.0 * t,
            };
            s.push(t, &sample);
        }
        assert!((s.time_mean(Quantity::Pressure) - 11.0).abs() < 1e-14);
        assert_eq!(s.time_mean(Quantity::Area), 1.0);
    }
}
