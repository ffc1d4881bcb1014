//! Cubic splines: the piecewise cubic through given samples with
//! continuous value, slope and curvature (C²), with natural (zero
//! curvature at the ends) or periodic end conditions. Shared by the
//! tabulated geometry ([`crate::physics::geometry::Tabulated`]) and the
//! periodic inflow tables ([`crate::boundary::PeriodicSpline`]).
//!
//! May import: the scalar and [`crate::error`].

use crate::Real;
use crate::error::{ParameterError, check};

/// A C² cubic spline through (x_i, y_i), i = 0..n, stored as its knots,
/// values and second derivatives m_i. Outside [x_0, x_n] the end cubics
/// are continued. The constructors expect validated data: at least three
/// samples (two for a periodic spline), strictly increasing finite x and
/// finite y.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline<T> {
    x: Vec<T>,
    y: Vec<T>,
    m: Vec<T>,
}

impl<T> CubicSpline<T> {
    /// The knots.
    pub fn knots(&self) -> &[T] {
        &self.x
    }

    /// The values at the knots.
    pub fn values(&self) -> &[T] {
        &self.y
    }
}

impl<T: Real> CubicSpline<T> {
    /// Checks samples for a spline: as many values as knots (`names.1`
    /// names the values), at least `min` of them, strictly increasing
    /// finite knots (`names.0`) and finite values.
    pub fn check_samples(
        x: &[T],
        y: &[T],
        names: (&'static str, &'static str),
        min: usize,
    ) -> Result<(), ParameterError> {
        if x.len() != y.len() {
            return Err(ParameterError::new(
                names.1,
                y.len() as f64,
                "as many values as sample positions",
            ));
        }
        if x.len() < min {
            return Err(ParameterError::new(names.0, x.len() as f64, "more samples"));
        }
        check(names.0, x[0], "finite samples", |_| true)?;
        for w in x.windows(2) {
            check(names.0, w[1], "strictly increasing, finite samples", |b| {
                b > w[0]
            })?;
        }
        for &v in y {
            check(names.1, v, "finite samples", |_| true)?;
        }
        Ok(())
    }

    /// The natural spline (m_0 = m_n = 0).
    pub fn natural(x: Vec<T>, y: Vec<T>) -> Self {
        let n = x.len() - 1;
        // interior curvatures m_1..m_{n-1}: a strictly diagonally dominant
        // tridiagonal system
        let (sub, diag, sup, rhs) = Self::system(&x, &y, 1..n, |i| i - 1, |i| i + 1);
        let mut m = vec![T::zero(); n + 1];
        let interior = solve_tridiagonal(&sub, &diag, &sup, &rhs);
        m[1..n].copy_from_slice(&interior);
        Self { x, y, m }
    }

    /// The periodic spline of a closed table (y_n = y_0 is imposed, so that
    /// value, slope and curvature also agree across x_n ≡ x_0).
    pub fn periodic(x: Vec<T>, mut y: Vec<T>) -> Self {
        let n = x.len() - 1;
        y[n] = y[0];
        // m_0..m_{n-1} with indices taken modulo n: a cyclic system
        let (sub, diag, sup, rhs) = Self::system(&x, &y, 0..n, |i| (i + n - 1) % n, |i| i + 1);
        let mut m = solve_cyclic(&sub, &diag, &sup, &rhs);
        m.push(m[0]);
        Self { x, y, m }
    }

    /// Rows `rows` of the curvature equations
    /// h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1}
    ///   = 6 ((y_{i+1} - y_i)/h_i - (y_i - y_{i-1})/h_{i-1}),
    /// with `prev(i)` the interval before knot i.
    fn system(
        x: &[T],
        y: &[T],
        rows: std::ops::Range<usize>,
        prev: impl Fn(usize) -> usize,
        next: impl Fn(usize) -> usize,
    ) -> (Vec<T>, Vec<T>, Vec<T>, Vec<T>) {
        let h = |i: usize| x[i + 1] - x[i];
        let slope = |i: usize| (y[i + 1] - y[i]) / h(i);
        let (mut sub, mut diag, mut sup, mut rhs) = (vec![], vec![], vec![], vec![]);
        for i in rows {
            let (before, after) = (prev(i), next(i) - 1);
            sub.push(h(before));
            diag.push(T::of(2.0) * (h(before) + h(after)));
            sup.push(h(after));
            rhs.push(T::of(6.0) * (slope(after) - slope(before)));
        }
        (sub, diag, sup, rhs)
    }

    /// The interval [x_i, x_{i+1}] used at x (the first or last outside).
    fn interval(&self, x: T) -> usize {
        let n = self.x.len() - 1;
        self.x.partition_point(|&k| k <= x).clamp(1, n) - 1
    }

    /// (value, slope, curvature) at x.
    pub fn evaluate(&self, x: T) -> (T, T, T) {
        let i = self.interval(x);
        let h = self.x[i + 1] - self.x[i];
        let a = (self.x[i + 1] - x) / h;
        let b = (x - self.x[i]) / h;
        let (six, three) = (T::of(6.0), T::of(3.0));
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let (y0, y1) = (self.y[i], self.y[i + 1]);
        let value = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / six;
        let slope = (y1 - y0) / h
            + (-(three * a * a - T::one()) * m0 + (three * b * b - T::one()) * m1) * h / six;
        let curvature = a * m0 + b * m1;
        (value, slope, curvature)
    }

    /// A bound on |value| inside [x_0, x_n]: max |y| + max |m| h_max^2 / 8
    /// (the cubic's departure from the chord is at most 3/4 of
    /// max |m| h^2 / 6); +inf when the samples overflow the curvatures or
    /// the integral.
    pub fn bound(&self) -> T {
        if !(self.m.iter().all(|v| v.is_finite()) && self.integral().is_finite()) {
            return T::infinity();
        }
        let y = self.y.iter().fold(T::zero(), |a, v| a.max(v.abs()));
        let m = self.m.iter().fold(T::zero(), |a, v| a.max(v.abs()));
        let h = self.x.windows(2).fold(T::zero(), |a, w| a.max(w[1] - w[0]));
        y + m * h * h / T::of(8.0)
    }

    /// ∫ from x_0 to x_n (exact).
    pub fn integral(&self) -> T {
        let mut s = T::zero();
        for i in 0..self.x.len() - 1 {
            let h = self.x[i + 1] - self.x[i];
            s += h * (self.y[i] + self.y[i + 1]) * T::of(0.5)
                - h * h * h * (self.m[i] + self.m[i + 1]) / T::of(24.0);
        }
        s
    }
}

/// Solves sub_i x_{i-1} + diag_i x_i + sup_i x_{i+1} = rhs_i (sub_0 and
/// sup_{n-1} ignored) by the Thomas algorithm: no pivoting, so the system
/// must be diagonally dominant (the spline systems are, strictly).
fn solve_tridiagonal<T: Real>(sub: &[T], diag: &[T], sup: &[T], rhs: &[T]) -> Vec<T> {
    let n = diag.len();
    let mut c = vec![T::zero(); n];
    let mut x = vec![T::zero(); n];
    let mut previous = (T::zero(), T::zero());
    for i in 0..n {
        let below = if i > 0 { sub[i] } else { T::zero() };
        let den = diag[i] - below * previous.0;
        c[i] = if i + 1 < n { sup[i] / den } else { T::zero() };
        x[i] = (rhs[i] - below * previous.1) / den;
        previous = (c[i], x[i]);
    }
    for i in (0..n.saturating_sub(1)).rev() {
        x[i] = x[i] - c[i] * x[i + 1];
    }
    x
}

/// Solves the cyclic tridiagonal system (indices mod n: sub_0 couples to
/// x_{n-1}, sup_{n-1} to x_0) by the Sherman–Morrison correction of the
/// Thomas algorithm.
fn solve_cyclic<T: Real>(sub: &[T], diag: &[T], sup: &[T], rhs: &[T]) -> Vec<T> {
    let n = diag.len();
    if n == 2 {
        // both couplings of each row land on the other unknown
        let (a, b, c, d) = (diag[0], sup[0] + sub[0], sub[1] + sup[1], diag[1]);
        let det = a * d - b * c;
        return vec![
            (rhs[0] * d - b * rhs[1]) / det,
            (a * rhs[1] - c * rhs[0]) / det,
        ];
    }
    // A = B + w v^T with the corners sub_0 (row 0, column n-1) and sup_{n-1}
    // (row n-1, column 0): w = (γ, 0.., sup_{n-1}), v = (1, 0.., sub_0/γ)
    let gamma = -diag[0];
    let mut d = diag.to_vec();
    d[0] = diag[0] - gamma;
    d[n - 1] = diag[n - 1] - sup[n - 1] * sub[0] / gamma;
    let y = solve_tridiagonal(sub, &d, sup, rhs);
    let mut w = vec![T::zero(); n];
    w[0] = gamma;
    w[n - 1] = sup[n - 1];
    let z = solve_tridiagonal(sub, &d, sup, &w);
    let vy = y[0] + sub[0] / gamma * y[n - 1];
    let vz = z[0] + sub[0] / gamma * z[n - 1];
    let f = vy / (T::one() + vz);
    y.iter().zip(&z).map(|(&a, &b)| a - f * b).collect()
}
