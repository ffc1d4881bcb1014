//! The run loops of [`Simulation`](crate::solver::Simulation): to a time
//! and to a periodic state, with observers, over what they need of a
//! driver (`Marching`, which the simulation implements once for every
//! system, and the unit tests below for an exactly integrated 0D outlet).

use std::time::Instant;

use crate::Real;
use crate::error::{Error, ParameterError, check};
use crate::solver::observer::{Observer, Progress, StopReason};
use crate::solver::report::{PeriodicCriterion, PeriodicMeasure, RunReport};

/// What the generic run loops need of a solver (one vessel or a network).
pub(crate) trait Marching<T: Real> {
    /// Current time.
    fn now(&self) -> T;
    /// Steps taken.
    fn step_count(&self) -> usize;
    /// The last step taken.
    fn last_dt(&self) -> T;
    /// One step no longer than `max_dt`, recording the probes.
    fn step_limited(&mut self, max_dt: Option<T>) -> Result<T, Error>;
    /// The progress report after a step of `dt`.
    fn progress(&self, dt: T, start: Instant) -> Progress<'_, T>;
    /// The inlet's period, if it prescribes a periodic waveform.
    fn inlet_period(&self) -> Option<T>;
    /// Number of probes.
    fn probe_count(&self) -> usize;
    /// Forgets what the probes recorded.
    fn forget_probes(&mut self);
    /// The pressure now at every probe, into `out`.
    fn probe_pressures(&self, out: &mut [T]) -> Result<(), Error>;
    /// The span of the run now going (None between runs), which the
    /// step floor is relative to.
    fn set_run_span(&mut self, span: Option<T>);
}

/// `run` as one run of the given span (see [`Marching::set_run_span`]).
fn spanning<T: Real, R: Marching<T>, X>(
    r: &mut R,
    span: T,
    run: impl FnOnce(&mut R) -> Result<X, Error>,
) -> Result<X, Error> {
    r.set_run_span(Some(span));
    let result = run(r);
    r.set_run_span(None);
    result
}

/// Advances `r` to exactly `t_end` (the last step shortened).
pub(crate) fn advance_to<T: Real, R: Marching<T>>(
    r: &mut R,
    t_end: T,
    observer: &mut impl Observer<T>,
) -> Result<RunReport<T>, Error> {
    let span = t_end - r.now();
    spanning(r, span, |r| {
        advance_to_since(r, t_end, observer, Instant::now())
    })
}

/// [`advance_to`] as part of a run that began at `began` (the observer's
/// wall time counts from there).
fn advance_to_since<T: Real, R: Marching<T>>(
    r: &mut R,
    t_end: T,
    observer: &mut impl Observer<T>,
    began: Instant,
) -> Result<RunReport<T>, Error> {
    let now = r.now();
    let tiny = T::resolvable(1e-12) * t_end.abs().max(T::one());
    check(
        "t_end",
        t_end,
        "a finite end time not earlier than the current time",
        |t| t >= now - tiny,
    )?;
    let start = Instant::now();
    let steps0 = r.step_count();
    let mut stop = StopReason::Reached;
    while t_end - r.now() > tiny {
        let dt = r.step_limited(Some(t_end - r.now()))?;
        if !observer.observe(&r.progress(dt, began)) {
            stop = StopReason::Observer;
            break;
        }
    }
    Ok(RunReport::new(
        r.now(),
        r.step_count() - steps0,
        start.elapsed(),
        stop,
    ))
}

/// Runs cycles of `r` until the criterion's measure (the RMS pressure
/// change between consecutive cycles, or the distance from the periodic
/// state estimated from it) is below the tolerance at every probe (see
/// [`Solver::run_periodic`]).
pub(crate) fn run_periodic<T: Real, R: Marching<T>>(
    r: &mut R,
    criterion: PeriodicCriterion<T>,
    observer: &mut impl Observer<T>,
) -> Result<RunReport<T>, Error> {
    let period = criterion.period.or_else(|| r.inlet_period());
    match period {
        Some(p) => spanning(r, p, |r| run_cycles(r, criterion, observer)),
        None => run_cycles(r, criterion, observer),
    }
}

/// [`run_periodic`] within its span.
fn run_cycles<T: Real, R: Marching<T>>(
    r: &mut R,
    criterion: PeriodicCriterion<T>,
    observer: &mut impl Observer<T>,
) -> Result<RunReport<T>, Error> {
    let period = match criterion.period {
        Some(p) => p,
        None => r.inlet_period().ok_or_else(|| {
            Error::Configuration(
                "run_periodic: the inlet prescribes no periodic waveform; give \
                 PeriodicCriterion::period"
                    .into(),
            )
        })?,
    };
    check("period", period, "a positive cycle length", |p| {
        p > T::zero()
    })?;
    check(
        "tolerance",
        criterion.tolerance,
        "a positive pressure tolerance",
        |x| x > T::zero(),
    )?;
    if criterion.samples_per_cycle < 2 {
        return Err(ParameterError::new(
            "samples_per_cycle",
            criterion.samples_per_cycle as f64,
            "at least 2 samples per cycle",
        )
        .into());
    }
    let (min_cycles, expected) = match criterion.measure {
        PeriodicMeasure::Change => (2, "at least 2 cycles (a change needs two)"),
        PeriodicMeasure::Distance => (
            3,
            "at least 3 cycles (the estimated distance needs two changes)",
        ),
    };
    if criterion.max_cycles < min_cycles {
        return Err(
            ParameterError::new("max_cycles", criterion.max_cycles as f64, expected).into(),
        );
    }
    let start = Instant::now();
    let steps0 = r.step_count();
    let ns = criterion.samples_per_cycle;
    let np = r.probe_count();
    let mut samples = vec![T::zero(); ns * np];
    let mut previous = vec![T::zero(); ns * np];
    let mut now = vec![T::zero(); np];
    // per probe, the RMS change of the cycle before
    let mut last_changes = vec![T::zero(); np];
    let mut change = T::infinity();
    let mut distance = None;
    let t0 = r.now();
    let report = |r: &R, stop, cycles, change, distance| {
        let mut rep = RunReport::new(r.now(), r.step_count() - steps0, start.elapsed(), stop);
        rep.cycles = Some(cycles);
        rep.periodic_change = Some(change);
        rep.periodic_distance = distance;
        rep
    };
    for cycle in 1..=criterion.max_cycles {
        r.forget_probes();
        let c0 = t0 + period * T::of_usize(cycle - 1);
        for k in 0..ns {
            let tk = c0 + period * T::of_usize(k + 1) / T::of_usize(ns);
            if advance_to_since(r, tk, observer, start)?.stop == StopReason::Observer {
                return Ok(report(r, StopReason::Observer, cycle - 1, change, distance));
            }
            r.probe_pressures(&mut now)?;
            for (j, &p) in now.iter().enumerate() {
                samples[j * ns + k] = p;
            }
        }
        if cycle > 1 {
            (change, distance) =
                compare_cycles(&samples, &previous, ns, &mut last_changes, cycle > 2);
            let measured = match criterion.measure {
                PeriodicMeasure::Change => change,
                PeriodicMeasure::Distance => distance.unwrap_or(T::infinity()),
            };
            let reached = measured < criterion.tolerance;
            let mut p = r.progress(r.last_dt(), start);
            p.cycle = Some((cycle, change));
            p.periodic_distance = distance;
            // the last cycle is observed too; the run has ended either way
            let go_on = observer.observe(&p);
            if reached {
                return Ok(report(r, StopReason::Reached, cycle, change, distance));
            }
            if !go_on {
                return Ok(report(r, StopReason::Observer, cycle, change, distance));
            }
        }
        std::mem::swap(&mut samples, &mut previous);
    }
    Err(Error::PeriodicStateNotReached {
        cycles: criterion.max_cycles,
        measure: criterion.measure.name(),
        change: change.as_f64(),
        distance: distance.map_or(f64::INFINITY, |d| d.as_f64()),
        tolerance: criterion.tolerance.as_f64(),
    })
}

/// The largest RMS change of the probes' pressures (`ns` samples each)
/// between the cycle `now` and the one before, and, `with_distance`, the largest estimated distance from the
/// periodic state; `last_changes` holds each probe's change of the cycle
/// before and is updated.
fn compare_cycles<T: Real>(
    now: &[T],
    before: &[T],
    ns: usize,
    last_changes: &mut [T],
    with_distance: bool,
) -> (T, Option<T>) {
    let rms = |sum: T| (sum / T::of_usize(ns)).sqrt();
    let mut change = T::zero();
    let mut far = T::zero();
    let probes = now.chunks_exact(ns).zip(before.chunks_exact(ns));
    for ((now, before), last) in probes.zip(last_changes) {
        let d = rms(now
            .iter()
            .zip(before)
            .fold(T::zero(), |s, (a, b)| s + (*a - *b) * (*a - *b)));
        // a NaN must not pass for a small change (max skips NaN)
        let d = if d.is_nan() { T::infinity() } else { d };
        change = change.max(d);
        if with_distance {
            let rounding =
                T::of(1e3) * T::epsilon() * rms(now.iter().fold(T::zero(), |s, p| s + *p * *p));
            far = far.max(distance_left(d, *last, rounding));
        }
        *last = d;
    }
    (change, with_distance.then_some(far))
}

/// The estimated distance from the periodic state after a cycle that
/// changed by `d`, the one before having changed by `before`: the
/// geometric tail d rho / (1 - rho) of the changes still to come, rho =
/// d / before, but never less than `d`; infinite unless the change shrank.
/// A change not above `rounding` (the level of rounding errors in the
/// pressure) is converged: zero.
fn distance_left<T: Real>(d: T, before: T, rounding: T) -> T {
    if d <= rounding {
        return T::zero();
    }
    if d.partial_cmp(&before) != Some(std::cmp::Ordering::Less) {
        return T::infinity();
    }
    let rho = d / before;
    d.max(d * rho / (T::one() - rho))
}

#[cfg(test)]
mod tests {
    //! The periodic loop on a 0D RC outlet, dp/dt = (Q(t) - p/R)/C with
    //! Q = q0 + q1 sin(w t), marched exactly: p(t) = p*(t) + (p(s) - p*(s))
    //! exp(-(t - s)/tau), with the periodic solution p*(t) = R q0 +
    //! R q1 (sin(w t) - w tau cos(w t)) / (1 + (w tau)^2), tau = R C. Its
    //! error after each cycle is the one before times rho = exp(-T/tau), so
    //! the distance left is known exactly.
    use super::*;

    const R: f64 = 1.0e3;
    const Q0: f64 = 0.1;
    const Q1: f64 = 0.08;
    const PERIOD: f64 = 1.0;
    const STEPS_PER_CYCLE: usize = 200;

    struct Rc {
        tau: f64,
        t: f64,
        p: [f64; 1],
        steps: usize,
        dt: f64,
    }

    impl Rc {
        fn periodic(&self, t: f64) -> f64 {
            let w = 2.0 * std::f64::consts::PI / PERIOD;
            let wt = w * self.tau;
            R * Q0 + R * Q1 * ((w * t).sin() - wt * (w * t).cos()) / (1.0 + wt * wt)
        }
    }

    impl Marching<f64> for Rc {
        fn now(&self) -> f64 {
            self.t
        }
        fn step_count(&self) -> usize {
            self.steps
        }
        fn last_dt(&self) -> f64 {
            self.dt
        }
        fn step_limited(&mut self, max_dt: Option<f64>) -> Result<f64, Error> {
            let dt = max_dt.map_or(PERIOD, |m| m.min(PERIOD / STEPS_PER_CYCLE as f64));
            let t1 = self.t + dt;
            let e = self.p[0] - self.periodic(self.t);
            self.p[0] = self.periodic(t1) + e * (-dt / self.tau).exp();
            self.t = t1;
            self.steps += 1;
            self.dt = dt;
            Ok(dt)
        }
        fn progress(&self, dt: f64, start: Instant) -> Progress<'_, f64> {
            Progress {
                t: self.t,
                steps: self.steps,
                dt,
                residual: None,
                cycle: None,
                periodic_distance: None,
                wall: start.elapsed(),
                state: &self.p,
                probes: &[],
            }
        }
        fn inlet_period(&self) -> Option<f64> {
            Some(PERIOD)
        }
        fn probe_count(&self) -> usize {
            1
        }
        fn forget_probes(&mut self) {}
        fn probe_pressures(&self, out: &mut [f64]) -> Result<(), Error> {
            out[0] = self.p[0];
            Ok(())
        }
        fn set_run_span(&mut self, _span: Option<f64>) {}
    }

    /// From p = 0, the RMS distance of the last cycle's samples from the
    /// periodic solution after running with `measure` at `tolerance`.
    fn run(tau: f64, measure: PeriodicMeasure, tolerance: f64) -> (RunReport<f64>, f64) {
        let mut rc = Rc {
            tau,
            t: 0.0,
            p: [0.0],
            steps: 0,
            dt: 0.0,
        };
        let criterion = PeriodicCriterion {
            tolerance,
            measure,
            max_cycles: 200,
            ..PeriodicCriterion::default()
        };
        let report = run_periodic(&mut rc, criterion, &mut ()).unwrap();
        let cycles = report.cycles.unwrap() as f64;
        // the error e0 exp(-t/tau) sampled as the loop samples it
        let e0 = -rc.periodic(0.0);
        let ns = criterion.samples_per_cycle;
        let sum: f64 = (1..=ns)
            .map(|k| {
                let t = (cycles - 1.0) * PERIOD + PERIOD * k as f64 / ns as f64;
                (e0 * (-t / tau).exp()).powi(2)
            })
            .sum();
        (report, (sum / ns as f64).sqrt())
    }

    #[test]
    fn the_change_stops_a_slow_outlet_short_and_the_distance_does_not() {
        // tau = 10 T: rho = 0.905, the distance left is 9.5 times the change
        let tol = 1.0;
        let (by_change, left) = run(10.0, PeriodicMeasure::Change, tol);
        assert!(by_change.periodic_change.unwrap() < tol);
        assert!(left > 5.0 * tol, "left {left}");
        let (by_distance, left) = run(10.0, PeriodicMeasure::Distance, tol);
        assert!(left < tol, "left {left}");
        // the estimate is the exact distance under exact geometric decay
        let estimate = by_distance.periodic_distance.unwrap();
        assert!((estimate / left - 1.0).abs() < 1e-9, "{estimate} vs {left}");
        // and it stops at the first cycle within the tolerance
        let rho = (-PERIOD / 10.0f64).exp();
        let one_more_back = left / rho;
        assert!(one_more_back > tol, "stopped a cycle late: {one_more_back}");
        assert!(by_distance.cycles.unwrap() > by_change.cycles.unwrap());
    }

    #[test]
    fn a_fast_outlet_stops_when_the_change_does() {
        // tau = T/5: rho = exp(-5), the change bounds the distance left
        let (by_distance, left) = run(0.2, PeriodicMeasure::Distance, 1e-6);
        let (by_change, _) = run(0.2, PeriodicMeasure::Change, 1e-6);
        assert!(by_change.cycles.unwrap() >= 3);
        assert_eq!(by_distance.cycles, by_change.cycles);
        assert!(left < by_distance.periodic_change.unwrap());
    }

    #[test]
    fn the_reference_solves_the_rc_equation() {
        // an independent check of p*: dp*/dt = (Q - p*/R)/C by central
        // differences
        let rc = Rc {
            tau: 0.7,
            t: 0.0,
            p: [0.0],
            steps: 0,
            dt: 0.0,
        };
        let capacitance = rc.tau / R;
        let h = 1e-5;
        for k in 0..20 {
            let t = 0.05 * k as f64;
            let slope = (rc.periodic(t + h) - rc.periodic(t - h)) / (2.0 * h);
            let q = Q0 + Q1 * (2.0 * std::f64::consts::PI * t / PERIOD).sin();
            let rhs = (q - rc.periodic(t) / R) / capacitance;
            assert!(
                (slope - rhs).abs() < 1e-6 * rhs.abs().max(1.0),
                "t {t}: {slope} vs {rhs}"
            );
        }
        assert!((rc.periodic(0.3) - rc.periodic(0.3 + PERIOD)).abs() < 1e-12);
    }

    /// Records the cycle information observers see.
    struct Cycles(Vec<(usize, Option<f64>)>);

    impl Observer<f64> for Cycles {
        fn observe(&mut self, p: &Progress<'_, f64>) -> bool {
            if let Some((c, _)) = p.cycle {
                self.0.push((c, p.periodic_distance));
            }
            true
        }
    }

    #[test]
    fn observers_see_every_cycle_with_its_distance() {
        let mut rc = Rc {
            tau: 10.0,
            t: 0.0,
            p: [0.0],
            steps: 0,
            dt: 0.0,
        };
        let mut seen = Cycles(Vec::new());
        let report = run_periodic(&mut rc, PeriodicCriterion::default(), &mut seen).unwrap();
        let last = report.cycles.unwrap();
        let cycles: Vec<usize> = seen.0.iter().map(|c| c.0).collect();
        assert_eq!(cycles, (2..=last).collect::<Vec<_>>());
        assert_eq!(seen.0[0].1, None);
        assert_eq!(seen.0[last - 2].1, report.periodic_distance);
    }

    #[test]
    fn too_few_cycles_for_the_measure_are_refused() {
        let mut rc = Rc {
            tau: 1.0,
            t: 0.0,
            p: [0.0],
            steps: 0,
            dt: 0.0,
        };
        let two = PeriodicCriterion {
            max_cycles: 2,
            ..PeriodicCriterion::default()
        };
        let e = run_periodic(&mut rc, two, &mut ()).unwrap_err();
        assert!(e.to_string().contains("max_cycles"), "{e}");
        // two cycles are enough for the change: it runs them
        let by_change = run_periodic(&mut rc, two.by_change(), &mut ());
        assert!(
            !matches!(by_change, Err(Error::Parameter(_))),
            "{by_change:?}"
        );
        assert!((rc.t - 2.0 * PERIOD).abs() < 1e-9, "t = {}", rc.t);
    }

    #[test]
    fn distance_left_is_the_geometric_tail() {
        assert_eq!(distance_left(0.0, 0.0, 0.0), 0.0);
        assert_eq!(distance_left(1.0, 1.0, 0.0), f64::INFINITY);
        assert_eq!(distance_left(2.0, 1.0, 0.0), f64::INFINITY);
        // rho = 0.9: the changes still to come, 0.9 (0.9 + 0.81 + ...), sum to
        // d rho / (1 - rho) = 8.1
        assert!((distance_left(0.9f64, 1.0, 0.0) - 8.1).abs() < 1e-12);
        // rho = 0.25: that tail, 1/3 of the change, is below the change
        assert_eq!(distance_left(0.25, 1.0, 0.0), 0.25);
        // a growing change at the level of rounding counts as converged
        assert_eq!(distance_left(2e-12, 1e-12, 1e-11), 0.0);
    }
}
