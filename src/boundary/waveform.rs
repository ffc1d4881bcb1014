//! Prescribed functions of time: constants, closures, periodic tables with
//! periodic C² cubic-spline interpolation (read from openBF's two-column
//! `.dat` files, say), and Fourier series.
//!
//! Units are the caller's: a table read from a file in SI stays in SI
//! unless [`PeriodicSpline::scaled`] converts it.
//!
//! May import: the scalar and [`crate::error`].

use std::sync::Arc;

use crate::Real;
use crate::error::{Error, ParameterError};
use crate::numerics::spline::CubicSpline;

/// A prescribed function of time.
///
/// Anything that converts into one is accepted where a waveform is
/// expected: a number, a closure `Fn(t) -> value`, a [`PeriodicSpline`] or
/// a [`FourierSeries`].
///
/// ```
/// use bloodflow1d::boundary::{FourierSeries, PeriodicSpline, Waveform};
/// let constant: Waveform<f64> = 2.0.into();
/// let pulse: Waveform<f64> = (|t: f64| (-1e4 * (t - 0.05) * (t - 0.05)).exp()).into();
/// let table = PeriodicSpline::new(&[0.0, 0.25, 0.5, 0.75, 1.0], &[1.0, 2.0, 1.0, 0.0, 1.0])?;
/// let table: Waveform<f64> = table.into();
/// let series: Waveform<f64> = FourierSeries::new(1.0, 5.0, vec![1.0], vec![0.0])?.into();
/// assert_eq!(constant.at(7.0), 2.0);
/// assert!((pulse.at(0.05) - 1.0).abs() < 1e-15);
/// assert!((table.at(1.25) - 2.0).abs() < 1e-12); // periodic
/// assert!((series.at(0.5) - 4.0).abs() < 1e-12);
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Clone)]
pub enum Waveform<T> {
    /// A constant value.
    Constant(T),
    /// Any function of t.
    Function(Arc<dyn Fn(T) -> T + Send + Sync>),
    /// A periodic table, interpolated by a periodic cubic spline.
    Periodic(Arc<PeriodicSpline<T>>),
    /// A Fourier series.
    Fourier(Arc<FourierSeries<T>>),
}

impl<T: Real> Waveform<T> {
    /// A waveform from a closure.
    pub fn function(f: impl Fn(T) -> T + Send + Sync + 'static) -> Self {
        Self::Function(Arc::new(f))
    }
    /// Value at t.
    pub fn at(&self, t: T) -> T {
        match self {
            Self::Constant(c) => *c,
            Self::Function(f) => f(t),
            Self::Periodic(s) => s.at(t),
            Self::Fourier(f) => f.at(t),
        }
    }
    /// The period, for periodic waveforms (tables and series).
    pub fn period(&self) -> Option<T> {
        match self {
            Self::Periodic(s) => Some(s.period()),
            Self::Fourier(f) => Some(f.period),
            _ => None,
        }
    }
    /// The mean over one period, for periodic waveforms (exact for the
    /// interpolant).
    pub fn mean(&self) -> Option<T> {
        match self {
            Self::Periodic(s) => Some(s.mean()),
            Self::Fourier(f) => Some(f.mean),
            Self::Constant(c) => Some(*c),
            Self::Function(_) => None,
        }
    }
}

impl<T: core::fmt::Debug> core::fmt::Debug for Waveform<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Constant(c) => write!(f, "Constant({c:?})"),
            Self::Function(_) => write!(f, "Function(..)"),
            Self::Periodic(s) => {
                write!(
                    f,
                    "Periodic({} samples, period {:?})",
                    s.spline.knots().len(),
                    s.period
                )
            }
            Self::Fourier(s) => write!(
                f,
                "Fourier({} harmonics, period {:?})",
                s.cos.len(),
                s.period
            ),
        }
    }
}

impl From<f64> for Waveform<f64> {
    fn from(c: f64) -> Self {
        Self::Constant(c)
    }
}

impl From<f32> for Waveform<f32> {
    fn from(c: f32) -> Self {
        Self::Constant(c)
    }
}

impl<T: Real, F: Fn(T) -> T + Send + Sync + 'static> From<F> for Waveform<T> {
    fn from(f: F) -> Self {
        Self::Function(Arc::new(f))
    }
}

impl<T> From<PeriodicSpline<T>> for Waveform<T> {
    fn from(s: PeriodicSpline<T>) -> Self {
        Self::Periodic(Arc::new(s))
    }
}

impl<T> From<FourierSeries<T>> for Waveform<T> {
    fn from(s: FourierSeries<T>) -> Self {
        Self::Fourier(Arc::new(s))
    }
}

/// A periodic table (t_i, y_i) interpolated by the periodic cubic spline:
/// the piecewise cubic through every sample whose value, slope and
/// curvature are continuous everywhere, across the period's end included
/// (C²). Values may be zero or negative (diastolic backflow).
///
/// The table is closed: its last sample is one period after the first and
/// repeats the first value (openBF's `.dat` files are written so). Use
/// [`PeriodicSpline::with_period`] for an open table.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicSpline<T> {
    /// The closed table's spline (its last knot one period after the first).
    spline: CubicSpline<T>,
    period: T,
    /// Interpolate linearly between the samples instead.
    linear: bool,
}

impl<T: Real> PeriodicSpline<T> {
    /// A closed table: `t` strictly increasing (at least 3 samples), the
    /// last value equal to the first within 1e-9 of the largest |value|
    /// (the period is t_n - t_0).
    pub fn new(t: &[T], y: &[T]) -> Result<Self, ParameterError> {
        CubicSpline::check_samples(t, y, ("t", "y"), 3)?;
        let n = y.len() - 1;
        let size = y.iter().fold(T::zero(), |m, v| m.max(v.abs()));
        if (y[n] - y[0]).abs() > T::resolvable(1e-9) * size {
            return Err(ParameterError::new(
                "y[last]",
                y[n].as_f64(),
                "the first value (a closed periodic table repeats its first sample one \
                 period later; use PeriodicSpline::with_period for an open table)",
            ));
        }
        Self::build(t.to_vec(), y.to_vec())
    }

    /// An open table: samples at `t` (strictly increasing, at least 2) of
    /// a function of the given period (> t_last - t_first).
    pub fn with_period(t: &[T], y: &[T], period: T) -> Result<Self, ParameterError> {
        CubicSpline::check_samples(t, y, ("t", "y"), 2)?;
        let span = t[t.len() - 1] - t[0];
        if !(period > span && period.is_finite()) {
            return Err(ParameterError::new(
                "period",
                period.as_f64(),
                "a period longer than the table's time span",
            ));
        }
        let (mut t, mut y) = (t.to_vec(), y.to_vec());
        t.push(t[0] + period);
        y.push(y[0]);
        Self::build(t, y)
    }

    /// A closed table of checked samples: an error unless the period is
    /// in [1e-6, 1e6] (time units of the model: seconds in SI and CGS),
    /// the samples at least 1e-9 periods apart, and the spline's
    /// curvatures and integral finite (samples near the largest float
    /// overflow them).
    fn build(t: Vec<T>, y: Vec<T>) -> Result<Self, ParameterError> {
        let period = t[t.len() - 1] - t[0];
        if !(period >= T::of(MIN_PERIOD) && period <= T::of(MAX_PERIOD)) {
            return Err(ParameterError::new(
                "period",
                period.as_f64(),
                "a period in [1e-6, 1e6] (seconds, in SI and CGS)",
            ));
        }
        let spacing = t
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(T::infinity(), T::min);
        if spacing < T::of(MIN_SPACING) * period {
            return Err(ParameterError::new(
                "t",
                spacing.as_f64(),
                "samples at least 1e-9 periods apart",
            ));
        }
        let spline = CubicSpline::periodic(t, y);
        let bound = spline.bound();
        if !bound.is_finite() {
            return Err(ParameterError::new(
                "y",
                bound.as_f64(),
                "samples whose spline stays finite (values this large overflow its \
                 curvatures: rescale the table)",
            ));
        }
        Ok(Self {
            spline,
            period,
            linear: false,
        })
    }

    /// How far the cubic spline leaves the range of the samples, as a
    /// fraction of that range (0 for a table whose interpolant stays
    /// within its samples' minimum and maximum, or is piecewise linear):
    /// a digitised table with steep parts next to flat ones overshoots
    /// (see [`PeriodicSpline::piecewise_linear`]).
    ///
    /// ```
    /// use bloodflow1d::boundary::PeriodicSpline;
    /// let smooth = PeriodicSpline::new(&[0.0_f64, 0.25, 0.5, 0.75, 1.0], &[1.0, 2.0, 1.0, 0.0, 1.0])?;
    /// assert!(smooth.overshoot() < 0.1);
    /// let pulse = PeriodicSpline::new(&[0.0_f64, 0.05, 0.1, 0.15, 1.0], &[0.0, 1.0, 0.0, 0.0, 0.0])?;
    /// assert!(pulse.overshoot() > 0.5);
    /// assert_eq!(pulse.piecewise_linear().overshoot(), 0.0);
    /// # Ok::<(), bloodflow1d::ParameterError>(())
    /// ```
    pub fn overshoot(&self) -> T {
        if self.linear {
            return T::zero();
        }
        let y = self.spline.values();
        let lo = y.iter().copied().fold(T::infinity(), T::min);
        let hi = y.iter().copied().fold(T::neg_infinity(), T::max);
        let range = hi - lo;
        if range <= T::zero() {
            return T::zero();
        }
        let knots = self.spline.knots();
        let mut worst = T::zero();
        for w in knots.windows(2) {
            for j in 1..OVERSHOOT_SAMPLES {
                let x = w[0] + (w[1] - w[0]) * T::of(j as f64 / OVERSHOOT_SAMPLES as f64);
                let v = self.spline.evaluate(x).0;
                worst = worst.max(v - hi).max(lo - v);
            }
        }
        worst / range
    }

    /// The same table interpolated linearly between its samples (as
    /// openBF does): for digitised tables whose steep parts sit next to
    /// long flat ones, where any cubic interpolant overshoots (openBF's
    /// circle-of-Willis inflow, a 0.3 s pulse followed by a 0.7 s interval
    /// at zero, swings to -8 times its peak under the spline). The mean
    /// stays exact (the trapezoid rule of the samples).
    ///
    /// ```
    /// use bloodflow1d::boundary::PeriodicSpline;
    /// let t = PeriodicSpline::new(&[0.0_f64, 0.1, 0.2, 1.0], &[0.0, 1.0, 0.0, 0.0])?.piecewise_linear();
    /// assert!((t.at(0.05) - 0.5).abs() < 1e-15 && t.at(0.6) == 0.0);
    /// assert!((t.mean() - 0.1).abs() < 1e-15);
    /// # Ok::<(), bloodflow1d::ParameterError>(())
    /// ```
    pub fn piecewise_linear(mut self) -> Self {
        self.linear = true;
        self
    }

    /// Whether the table is interpolated linearly
    /// ([`PeriodicSpline::piecewise_linear`]).
    pub fn is_piecewise_linear(&self) -> bool {
        self.linear
    }

    /// Reads a closed table from a text file of two whitespace-separated
    /// columns `t value` (openBF's `*_inlet.dat`); blank lines and lines
    /// starting with `#` are skipped. Errors name the file and the line. A
    /// table whose cubic spline overshoots its samples' range by more than
    /// half that range ([`PeriodicSpline::overshoot`]) is refused: read it
    /// with [`PeriodicSpline::read_piecewise_linear`].
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        let table = Self::read_samples(path)?;
        let overshoot = table.overshoot();
        if overshoot > T::of(MAX_OVERSHOOT) {
            return Err(Error::InvalidInput {
                path: path.display().to_string(),
                line: 0,
                reason: format!(
                    "the cubic spline through these samples overshoots their range by {:.0} % \
                     of it (steep parts next to flat ones); read the table with \
                     PeriodicSpline::read_piecewise_linear",
                    overshoot.as_f64() * 100.0
                ),
            });
        }
        Ok(table)
    }

    /// [`PeriodicSpline::read`], interpolated linearly
    /// ([`PeriodicSpline::piecewise_linear`]), for tables a spline
    /// overshoots.
    pub fn read_piecewise_linear(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        Ok(Self::read_samples(path.as_ref())?.piecewise_linear())
    }

    /// The closed table of a file (see [`PeriodicSpline::read`]).
    fn read_samples(path: &std::path::Path) -> Result<Self, Error> {
        let Table { t, y, lines } = read_table(path)?;
        let bad = |line: usize, reason: String| Error::InvalidInput {
            path: path.display().to_string(),
            line,
            reason,
        };
        if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
            return Err(bad(
                lines[i + 1],
                format!(
                    "time {:e} is not after the previous sample's {:e} (line {}): the times \
                     must increase strictly",
                    t[i + 1],
                    t[i],
                    lines[i]
                ),
            ));
        }
        let (t, y): (Vec<T>, Vec<T>) = t
            .iter()
            .zip(&y)
            .map(|(&a, &b)| (T::of(a), T::of(b)))
            .unzip();
        Self::new(&t, &y).map_err(|e| bad(0, e.to_string()))
    }

    /// The same table with times multiplied by `time` and values by `value`
    /// (unit conversion: SI m³/s to CGS cm³/s is `scaled(1.0, 1e6)`).
    pub fn scaled(&self, time: T, value: T) -> Result<Self, ParameterError> {
        crate::error::check("time", time, "a positive factor", |f| f > T::zero())?;
        let t: Vec<T> = self.times().iter().map(|&x| x * time).collect();
        let y: Vec<T> = self.values().iter().map(|&x| x * value).collect();
        CubicSpline::check_samples(&t, &y, ("time", "value"), 2)?;
        let mut scaled = Self::build(t, y)?;
        scaled.linear = self.linear;
        Ok(scaled)
    }

    /// The period.
    pub fn period(&self) -> T {
        self.period
    }

    /// The sample times (closed: the last is one period after the first).
    pub fn times(&self) -> &[T] {
        self.spline.knots()
    }

    /// The sample values.
    pub fn values(&self) -> &[T] {
        self.spline.values()
    }

    /// The interpolant at t (any t: the table repeats with its period).
    pub fn at(&self, t: T) -> T {
        let knots = self.spline.knots();
        let t0 = knots[0];
        let x = t - t0;
        let mut tau = t0 + (x - (x / self.period).floor() * self.period);
        if tau >= knots[knots.len() - 1] || tau < t0 || tau.is_nan() {
            tau = t0;
        }
        if self.linear {
            let y = self.spline.values();
            let k = knots
                .partition_point(|&x| x <= tau)
                .clamp(1, knots.len() - 1);
            let w = (tau - knots[k - 1]) / (knots[k] - knots[k - 1]);
            return y[k - 1] + w * (y[k] - y[k - 1]);
        }
        self.spline.evaluate(tau).0
    }

    /// The mean of the interpolant over one period (exact).
    pub fn mean(&self) -> T {
        if self.linear {
            let (t, y) = (self.spline.knots(), self.spline.values());
            let area = (1..t.len()).fold(T::zero(), |s, k| {
                s + T::of(0.5) * (y[k] + y[k - 1]) * (t[k] - t[k - 1])
            });
            return area / self.period;
        }
        self.spline.integral() / self.period
    }
}

/// The largest table file read, in bytes: 16 MiB, about a million
/// samples (openBF's inflow tables are a few kilobytes).
pub const MAX_TABLE_BYTES: u64 = 16 << 20;

/// The shortest and longest period a table may have.
const MIN_PERIOD: f64 = 1e-6;
const MAX_PERIOD: f64 = 1e6;
/// The closest two samples may be, in periods.
const MIN_SPACING: f64 = 1e-9;
/// How far (as a fraction of the samples' range) `read` lets a spline
/// overshoot.
const MAX_OVERSHOOT: f64 = 0.5;
/// Points per interval at which the overshoot is looked for.
const OVERSHOOT_SAMPLES: usize = 16;

/// A Fourier series
/// y(t) = mean + Σ_n (a_n cos(2π n t/T) + b_n sin(2π n t/T)), n = 1, 2, ...
#[derive(Debug, Clone, PartialEq)]
pub struct FourierSeries<T> {
    period: T,
    mean: T,
    cos: Vec<T>,
    sin: Vec<T>,
}

/// The samples of a two-column text table, as read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// First column (times).
    pub t: Vec<f64>,
    /// Second column (values).
    pub y: Vec<f64>,
    /// The 1-based line of each sample.
    pub lines: Vec<usize>,
}

/// The samples of a two-column table `t value` (blank lines and lines
/// starting with `#` skipped), with the line number of each; the order of
/// the times is not checked.
pub fn read_table(path: &std::path::Path) -> Result<Table, Error> {
    let text = crate::files::read_bounded(path, MAX_TABLE_BYTES).map_err(|reason| {
        Error::InvalidInput {
            path: path.display().to_string(),
            line: 0,
            reason,
        }
    })?;
    let (mut t, mut y, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    let bad = |line: usize, reason: String| Error::InvalidInput {
        path: path.display().to_string(),
        line,
        reason,
    };
    for (k, line) in text.lines().enumerate() {
        let line_no = k + 1;
        let s = line.trim();
        if s.is_empty() || s.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = s.split_whitespace().collect();
        if cols.len() != 2 {
            return Err(bad(
                line_no,
                format!("expected 2 columns (t value), found {}", cols.len()),
            ));
        }
        let parse = |c: &str| {
            c.parse::<f64>()
                .map_err(|e| bad(line_no, format!("`{c}` is not a number ({e})")))
        };
        t.push(parse(cols[0])?);
        y.push(parse(cols[1])?);
        lines.push(line_no);
    }
    Ok(Table { t, y, lines })
}

impl<T: Real> FourierSeries<T> {
    /// A series of the given period with cosine coefficients `cos` (a_1,
    /// a_2, ...) and sine coefficients `sin` (b_1, ...; as many).
    pub fn new(period: T, mean: T, cos: Vec<T>, sin: Vec<T>) -> Result<Self, ParameterError> {
        if !(period > T::zero() && period.is_finite()) {
            return Err(ParameterError::new(
                "period",
                period.as_f64(),
                "a positive period",
            ));
        }
        if cos.len() != sin.len() {
            return Err(ParameterError::new(
                "sin.len()",
                sin.len() as f64,
                "as many sine as cosine coefficients",
            ));
        }
        if let Some(v) = cos
            .iter()
            .chain(&sin)
            .chain([&mean])
            .find(|v| !v.is_finite())
        {
            return Err(ParameterError::new(
                "coefficient",
                v.as_f64(),
                "finite coefficients",
            ));
        }
        Ok(Self {
            period,
            mean,
            cos,
            sin,
        })
    }

    /// The series at t.
    pub fn at(&self, t: T) -> T {
        let w = T::of(2.0 * std::f64::consts::PI) * t / self.period;
        let mut y = self.mean;
        for (k, (a, b)) in self.cos.iter().zip(&self.sin).enumerate() {
            let x = w * T::of_usize(k + 1);
            y += *a * x.cos() + *b * x.sin();
        }
        y
    }

    /// The period T.
    pub fn period(&self) -> T {
        self.period
    }

    /// The mean (the constant term).
    pub fn mean(&self) -> T {
        self.mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(t: f64) -> f64 {
        1.0 + 0.5 * (2.0 * std::f64::consts::PI * t).sin()
            - 0.3 * (4.0 * std::f64::consts::PI * t).cos()
    }

    #[test]
    fn periodic_spline_converges_at_fourth_order() {
        let error = |n: usize| {
            let t: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
            let y: Vec<f64> = t.iter().map(|&t| f(t)).collect();
            let s = PeriodicSpline::new(&t, &y).unwrap();
            (0..1000)
                .map(|k| {
                    let t = -2.0 + 5.0 * k as f64 / 999.0;
                    (s.at(t) - f(t)).abs()
                })
                .fold(0.0, f64::max)
        };
        let (e1, e2) = (error(20), error(40));
        let order = (e1 / e2).log2();
        assert!(
            order > 3.8 && order < 4.3,
            "order {order}, errors {e1:e} {e2:e}"
        );
    }

    #[test]
    fn periodic_spline_is_c2_across_the_period_end() {
        // non-uniform samples of a non-symmetric table
        let t = [0.0, 0.1, 0.35, 0.4, 0.7, 1.0];
        let y = [1.0, 3.0, -0.5, 0.0, 2.0, 1.0];
        let s = PeriodicSpline::new(&t, &y).unwrap();
        // second-order one-sided differences on either side of t = 1 (= 0)
        let h = 1e-4;
        let v = |k: f64| s.at(1.0 + k * h);
        let d_left = (3.0 * v(0.0) - 4.0 * v(-1.0) + v(-2.0)) / (2.0 * h);
        let d_right = (-3.0 * v(0.0) + 4.0 * v(1.0) - v(2.0)) / (2.0 * h);
        let dd_left = (2.0 * v(0.0) - 5.0 * v(-1.0) + 4.0 * v(-2.0) - v(-3.0)) / (h * h);
        let dd_right = (2.0 * v(0.0) - 5.0 * v(1.0) + 4.0 * v(2.0) - v(3.0)) / (h * h);
        assert!(
            (d_left - d_right).abs() < 1e-4 * d_left.abs().max(1.0),
            "{d_left} {d_right}"
        );
        assert!(
            (dd_left - dd_right).abs() < 1e-3 * dd_left.abs().max(1.0),
            "{dd_left} {dd_right}"
        );
        for (&ti, &yi) in t.iter().zip(&y) {
            assert!((s.at(ti) - yi).abs() < 1e-13);
        }
    }

    #[test]
    fn mean_is_the_integral_of_the_interpolant() {
        let t = [0.0, 0.2, 0.5, 0.9, 1.3];
        let y = [0.0, -1.0, 2.0, 4.0, 0.0];
        let s = PeriodicSpline::new(&t, &y).unwrap();
        let n = 200_000;
        let dt = s.period() / n as f64;
        let trapezoid: f64 = (0..n).map(|k| s.at(k as f64 * dt)).sum::<f64>() * dt / s.period();
        assert!((s.mean() - trapezoid).abs() < 1e-9);
    }

    #[test]
    fn a_file_with_times_out_of_order_is_refused_at_its_line() {
        let path = std::env::temp_dir().join("bloodflow1d-test-unordered.dat");
        std::fs::write(&path, "# t Q\n0.0 1.0\n0.2 2.0\n\n0.1 3.0\n0.4 1.0\n").unwrap();
        match PeriodicSpline::<f64>::read(&path) {
            Err(Error::InvalidInput { line, reason, .. }) => {
                assert_eq!(line, 5, "{reason}");
                assert!(reason.contains("line 3"), "{reason}");
            }
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn open_tables_and_bad_tables() {
        let s = PeriodicSpline::<f64>::with_period(&[0.0, 0.5], &[1.0, 3.0], 1.0).unwrap();
        assert!((s.at(1.5) - 3.0).abs() < 1e-14);
        assert!(PeriodicSpline::new(&[0.0, 0.5, 1.0], &[1.0, 2.0, 1.5]).is_err());
        assert!(PeriodicSpline::new(&[0.0, 0.5, 0.5, 1.0], &[1.0, 2.0, 2.0, 1.0]).is_err());
        assert!(PeriodicSpline::with_period(&[0.0, 0.5], &[1.0, 3.0], 0.4).is_err());
    }
}
