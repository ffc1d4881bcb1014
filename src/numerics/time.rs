//! Explicit time integration of a semi-discretisation du/dt = L(t, u).
//!
//! Runge–Kutta schemes are data: a [`ShuOsherTableau`] holds the Shu–Osher
//! coefficients
//!
//!   u^(i) = Σ_{k<i} ( α_ik u^(k) + dt β_ik L(t + c_k dt, u^(k)) ),  i = 1..s,
//!
//! with u^(0) = u^n and u^(s) = u^{n+1}. The named schemes ([`SspRk3`],
//! [`SspRk2`], [`ForwardEuler`], [`ClassicalRk4`]) convert into tableaux; a
//! user scheme is one more tableau. A [`StageHook`] runs after every stage
//! (the place for limiters or positivity fixes). A [`TimeStepper`] takes
//! one step of a [`SemiDiscretization`] by a [`TimeStep`] rule (the
//! semi-discretisation reports its stable step, [`step_by_rule`] turns it
//! into dt); [`RungeKutta`] is the explicit one. [`TimeLoop`] is a minimal
//! driver (a Runge–Kutta scheme with a clock) for a bare
//! semi-discretisation; the crate's solvers are driven by
//! `solver::Simulation`.
//!
//! May import: the scalar and [`crate::error`].

use crate::Real;
use crate::error::NumericsError;

/// A semi-discretised system du/dt = L(t, u) on a flat vector of unknowns.
pub trait SemiDiscretization<T: Real> {
    /// Number of unknowns.
    fn len(&self) -> usize;
    /// Whether there are no unknowns.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Writes L(t, u) into `du` and returns the largest wave speed seen.
    fn rhs(&mut self, t: T, u: &[T], du: &mut [T]) -> Result<T, NumericsError>;
    /// The largest stable explicit time step for a CFL number, given the
    /// largest wave speed that [`SemiDiscretization::rhs`] returned.
    fn stable_time_step(&self, cfl: T, max_speed: T) -> T;
}

/// How the time step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep<T> {
    /// The semi-discretisation's stable step for this CFL number in (0, 1]
    /// (for DG, dt = CFL h_min / ((2k + 1) max |λ|)), recomputed every step.
    Cfl(T),
    /// A fixed dt (the paper's published code uses 1e-5 s); still checked
    /// against positivity, not against stability.
    Fixed(T),
}

impl<T: Real> TimeStep<T> {
    /// An error unless the rule is usable: a CFL number in (0, 1] or a
    /// positive, finite fixed step.
    pub fn validate(self) -> Result<(), crate::error::ParameterError> {
        match self {
            TimeStep::Cfl(c) => crate::error::check("cfl", c, "a CFL number in (0, 1]", |c| {
                c > T::zero() && c <= T::one()
            }),
            TimeStep::Fixed(dt) => {
                crate::error::check("time_step", dt, "a positive time step", |d| d > T::zero())
            }
        }
        .map(drop)
    }
}

/// The time of a run and its step rule: advances a state vector of a
/// [`SemiDiscretization`] with a Runge–Kutta scheme, one step at a time,
/// without allocating.
#[derive(Debug, Clone)]
pub struct TimeLoop<T> {
    rk: RungeKutta<T>,
    rule: TimeStep<T>,
    t: T,
    steps: usize,
    last_dt: T,
    last_speed: T,
}

impl<T: Real> TimeLoop<T> {
    /// A loop at t = 0 for states of `len` unknowns.
    pub fn new(tableau: ShuOsherTableau<T>, len: usize, rule: TimeStep<T>) -> Self {
        Self {
            rk: RungeKutta::new(tableau, len),
            rule,
            t: T::zero(),
            steps: 0,
            last_dt: T::zero(),
            last_speed: T::zero(),
        }
    }

    /// Resizes the stage storage (after the state vector was laid out anew).
    pub fn resize(&mut self, len: usize) {
        self.rk = RungeKutta::new(self.rk.tableau().clone(), len);
    }

    /// The current time.
    pub fn time(&self) -> T {
        self.t
    }
    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// The last step taken (zero before the first).
    pub fn last_time_step(&self) -> T {
        self.last_dt
    }
    /// The largest wave speed at the start of the last step.
    pub fn last_speed(&self) -> T {
        self.last_speed
    }
    /// The step rule.
    pub fn rule(&self) -> TimeStep<T> {
        self.rule
    }
    /// The scheme.
    pub fn tableau(&self) -> &ShuOsherTableau<T> {
        self.rk.tableau()
    }

    /// Advances the clock by a step `dt` taken outside the loop, at the
    /// largest wave speed `speed`.
    pub fn record_step(&mut self, dt: T, speed: T) {
        self.t += dt;
        self.steps += 1;
        self.last_dt = dt;
        self.last_speed = speed;
    }

    /// One step of `sd` from the current time, no longer than `max_dt`
    /// (if given); returns dt. `u` is overwritten only if every stage
    /// succeeds.
    pub fn step<S: SemiDiscretization<T>>(
        &mut self,
        sd: &mut S,
        u: &mut [T],
        max_dt: Option<T>,
        hook: &mut dyn StageHook<T>,
    ) -> Result<T, NumericsError> {
        let taken = self.rk.advance(sd, self.t, u, self.rule, max_dt, hook)?;
        self.record_step(taken.dt, taken.speed);
        Ok(taken.dt)
    }
}

/// The step that the rule gives for the largest wave speed `speed` of the
/// state at time t, no longer than `max_dt`: a positive, finite dt or an
/// [`NumericsError::InvalidTimeStep`].
pub fn step_by_rule<T: Real, S: SemiDiscretization<T>>(
    rule: TimeStep<T>,
    sd: &S,
    t: T,
    speed: T,
    max_dt: Option<T>,
) -> Result<T, NumericsError> {
    let dt = match rule {
        TimeStep::Cfl(c) => sd.stable_time_step(c, speed),
        TimeStep::Fixed(dt) => dt,
    };
    let dt = match max_dt {
        Some(m) if m < dt => m,
        _ => dt,
    };
    if dt > T::zero() && dt.is_finite() {
        Ok(dt)
    } else {
        Err(NumericsError::InvalidTimeStep {
            t: t.as_f64(),
            dt: dt.as_f64(),
            max_speed: speed.as_f64(),
        })
    }
}

/// What one step took: its length and the largest wave speed at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTaken<T> {
    /// The step dt.
    pub dt: T,
    /// The largest wave speed at the step's start.
    pub speed: T,
}

/// A time integrator of a semi-discretisation `D`: one step at a time,
/// with the step chosen by a [`TimeStep`] rule. The explicit Runge–Kutta
/// schemes ([`RungeKutta`], any [`ShuOsherTableau`]) work on every
/// semi-discretisation; other steppers (multirate stepping across the
/// domains of a coupled system, say) on the kind they are made for.
/// A stepper may keep history between steps; [`TimeStepper::forget_history`]
/// drops it when the state is replaced from outside.
pub trait TimeStepper<T: Real, D>: Send + Sync {
    /// The stepper's name (`ssp-rk3`, `multirate ssp-rk3`, ...).
    fn name(&self) -> String;
    /// The Runge–Kutta scheme it applies.
    fn tableau(&self) -> &ShuOsherTableau<T>;
    /// One step of `sd` from (t, u) by `rule`, no longer than `max_dt`.
    /// `u` is left as it was if the step fails.
    fn step(
        &mut self,
        sd: &mut D,
        t: T,
        u: &mut [T],
        rule: TimeStep<T>,
        max_dt: Option<T>,
        hook: &mut dyn StageHook<T>,
    ) -> Result<StepTaken<T>, NumericsError>;
    /// Lays the working storage out for states of `len` unknowns.
    fn resize(&mut self, len: usize);
    /// Drops what the stepper remembers of earlier steps (after the state
    /// was replaced from outside).
    fn forget_history(&mut self) {}
    /// Whether a rule is one the stepper can follow (the default: any).
    fn accepts(&self, _rule: TimeStep<T>) -> Result<(), String> {
        Ok(())
    }
    /// Whether the stepper runs a [`StageHook`] after its stages (the
    /// default: yes).
    fn runs_stage_hooks(&self) -> bool {
        true
    }
    /// The stepper as `Any`, for its own statistics (a multirate stepper's
    /// levels).
    fn as_any(&self) -> &dyn core::any::Any;
}

impl<T: Real, D: SemiDiscretization<T>> TimeStepper<T, D> for RungeKutta<T> {
    fn name(&self) -> String {
        self.tableau.name.to_string()
    }
    fn tableau(&self) -> &ShuOsherTableau<T> {
        &self.tableau
    }
    fn step(
        &mut self,
        sd: &mut D,
        t: T,
        u: &mut [T],
        rule: TimeStep<T>,
        max_dt: Option<T>,
        hook: &mut dyn StageHook<T>,
    ) -> Result<StepTaken<T>, NumericsError> {
        self.advance(sd, t, u, rule, max_dt, hook)
    }
    fn resize(&mut self, len: usize) {
        *self = RungeKutta::new(self.tableau.clone(), len);
    }
    fn as_any(&self) -> &dyn core::any::Any {
        self
    }
}

/// Called after each stage with the stage time and the stage solution.
pub trait StageHook<T: Real> {
    /// May modify `u` (a limiter) or reject it.
    fn after_stage(&mut self, t: T, u: &mut [T]) -> Result<(), NumericsError>;
}

/// A hook that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHook;

impl<T: Real> StageHook<T> for NoHook {
    fn after_stage(&mut self, _t: T, _u: &mut [T]) -> Result<(), NumericsError> {
        Ok(())
    }
}

/// Shu–Osher coefficients of an explicit Runge–Kutta scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct ShuOsherTableau<T> {
    /// Name used in output.
    pub name: &'static str,
    /// Order of accuracy.
    pub order: usize,
    /// `alpha[i-1][k]` for stage i = 1..s, k = 0..i-1.
    pub alpha: Vec<Vec<T>>,
    /// `beta[i-1][k]` likewise.
    pub beta: Vec<Vec<T>>,
}

impl<T: Real> ShuOsherTableau<T> {
    /// Number of stages s.
    pub fn stages(&self) -> usize {
        self.alpha.len()
    }

    /// Stage abscissae c_0..c_{s-1}.
    pub fn abscissae(&self) -> Vec<T> {
        let s = self.stages();
        let mut c = vec![T::zero(); s + 1];
        for i in 1..=s {
            let mut ci = T::zero();
            for k in 0..i {
                ci += self.alpha[i - 1][k] * c[k] + self.beta[i - 1][k];
            }
            c[i] = ci;
        }
        c
    }

    fn from_f64(name: &'static str, order: usize, alpha: &[&[f64]], beta: &[&[f64]]) -> Self {
        let conv = |m: &[&[f64]]| {
            m.iter()
                .map(|r| r.iter().map(|&x| T::of(x)).collect())
                .collect()
        };
        Self {
            name,
            order,
            alpha: conv(alpha),
            beta: conv(beta),
        }
    }
}

/// Third-order strong-stability-preserving Runge–Kutta (Shu–Osher), the
/// paper's scheme.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SspRk3;
/// Second-order SSP Runge–Kutta (Heun).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SspRk2;
/// Forward Euler.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForwardEuler;
/// The classical four-stage, fourth-order Runge–Kutta scheme (not SSP).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ClassicalRk4;

impl<T: Real> From<SspRk3> for ShuOsherTableau<T> {
    fn from(_: SspRk3) -> Self {
        Self::from_f64(
            "ssp-rk3",
            3,
            &[&[1.0], &[0.75, 0.25], &[1.0 / 3.0, 0.0, 2.0 / 3.0]],
            &[&[1.0], &[0.0, 0.25], &[0.0, 0.0, 2.0 / 3.0]],
        )
    }
}

impl<T: Real> From<SspRk2> for ShuOsherTableau<T> {
    fn from(_: SspRk2) -> Self {
        Self::from_f64("ssp-rk2", 2, &[&[1.0], &[0.5, 0.5]], &[&[1.0], &[0.0, 0.5]])
    }
}

impl<T: Real> From<ForwardEuler> for ShuOsherTableau<T> {
    fn from(_: ForwardEuler) -> Self {
        Self::from_f64("forward-euler", 1, &[&[1.0]], &[&[1.0]])
    }
}

impl<T: Real> From<ClassicalRk4> for ShuOsherTableau<T> {
    fn from(_: ClassicalRk4) -> Self {
        Self::from_f64(
            "rk4",
            4,
            &[
                &[1.0],
                &[1.0, 0.0],
                &[1.0, 0.0, 0.0],
                &[-1.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0, 1.0 / 3.0],
            ],
            &[
                &[0.5],
                &[0.0, 0.5],
                &[0.0, 0.0, 1.0],
                &[0.0, 0.0, 0.0, 1.0 / 6.0],
            ],
        )
    }
}

impl<T: Real> ShuOsherTableau<T> {
    /// The shipped schemes, in the order of their names' list.
    pub fn shipped() -> [Self; 4] {
        [
            SspRk3.into(),
            SspRk2.into(),
            ClassicalRk4.into(),
            ForwardEuler.into(),
        ]
    }
}

/// A shipped scheme by its name (`ssp-rk3`, `ssp-rk2`, `rk4`,
/// `forward-euler`), for a choice made at run time.
///
/// ```
/// use bloodflow1d::numerics::time::ShuOsherTableau;
/// let t: ShuOsherTableau<f64> = "ssp-rk2".parse().unwrap();
/// assert_eq!((t.name, t.stages()), ("ssp-rk2", 2));
/// assert!("rk45".parse::<ShuOsherTableau<f64>>().is_err());
/// ```
impl<T: Real> core::str::FromStr for ShuOsherTableau<T> {
    type Err = crate::Error;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let all = Self::shipped();
        let names: Vec<&str> = all.iter().map(|t| t.name).collect();
        all.into_iter().find(|t| t.name == s).ok_or_else(|| {
            crate::Error::Configuration(format!(
                "unknown time stepper `{s}` (expected one of: {})",
                names.join(", ")
            ))
        })
    }
}

/// An explicit Runge–Kutta integrator with preallocated stage storage:
/// [`RungeKutta::step`] does not allocate.
#[derive(Debug, Clone)]
pub struct RungeKutta<T> {
    tableau: ShuOsherTableau<T>,
    c: Vec<T>,
    stages: Vec<Vec<T>>,
    rates: Vec<Vec<T>>,
}

impl<T: Real> RungeKutta<T> {
    /// An integrator for systems with `len` unknowns.
    pub fn new(tableau: ShuOsherTableau<T>, len: usize) -> Self {
        let s = tableau.stages();
        Self {
            c: tableau.abscissae(),
            stages: vec![vec![T::zero(); len]; s + 1],
            rates: vec![vec![T::zero(); len]; s],
            tableau,
        }
    }

    /// The scheme.
    pub fn tableau(&self) -> &ShuOsherTableau<T> {
        &self.tableau
    }

    /// One step from (t, u) by `rule`, no longer than `max_dt` (see
    /// [`step_by_rule`]).
    pub fn advance<S: SemiDiscretization<T>>(
        &mut self,
        sd: &mut S,
        t: T,
        u: &mut [T],
        rule: TimeStep<T>,
        max_dt: Option<T>,
        hook: &mut dyn StageHook<T>,
    ) -> Result<StepTaken<T>, NumericsError> {
        let choose = |speed: T, sd: &S| step_by_rule(rule, sd, t, speed, max_dt);
        let (dt, speed) = self.step(sd, t, u, choose, hook)?;
        Ok(StepTaken { dt, speed })
    }

    /// One step from (t, u). The first stage's right-hand side is evaluated
    /// at u^n, then `choose_dt(max_wave_speed, sd)` fixes dt (so a CFL
    /// condition costs no extra pass). `u` is overwritten only if every
    /// stage succeeds. Returns dt and the largest wave speed at u^n.
    pub fn step<S: SemiDiscretization<T>>(
        &mut self,
        sd: &mut S,
        t: T,
        u: &mut [T],
        choose_dt: impl FnOnce(T, &S) -> Result<T, NumericsError>,
        hook: &mut dyn StageHook<T>,
    ) -> Result<(T, T), NumericsError> {
        self.stages[0].copy_from_slice(u);
        let speed = sd.rhs(t, &self.stages[0], &mut self.rates[0])?;
        let dt = choose_dt(speed, sd)?;
        self.finish_step(sd, t, dt, u, hook)?;
        Ok((dt, speed))
    }

    /// One step of `dt` from (t, u) whose first right-hand side L(t, u) is
    /// known (`first_rate`): the remaining stages as in
    /// [`RungeKutta::step`].
    pub fn step_with_first_rate<S: SemiDiscretization<T>>(
        &mut self,
        sd: &mut S,
        t: T,
        u: &mut [T],
        first_rate: &[T],
        dt: T,
        hook: &mut dyn StageHook<T>,
    ) -> Result<(), NumericsError> {
        self.stages[0].copy_from_slice(u);
        self.rates[0].copy_from_slice(first_rate);
        self.finish_step(sd, t, dt, u, hook)
    }

    /// Stages 1..s of a step whose first stage and rate are in place.
    fn finish_step<S: SemiDiscretization<T>>(
        &mut self,
        sd: &mut S,
        t: T,
        dt: T,
        u: &mut [T],
        hook: &mut dyn StageHook<T>,
    ) -> Result<(), NumericsError> {
        let s = self.tableau.stages();
        for i in 1..=s {
            let (done, rest) = self.stages.split_at_mut(i);
            let target = &mut rest[0];
            let alpha = &self.tableau.alpha[i - 1];
            let beta = &self.tableau.beta[i - 1];
            target.iter_mut().for_each(|x| *x = T::zero());
            for k in 0..i {
                let (a, b) = (alpha[k], beta[k] * dt);
                if a != T::zero() {
                    for (x, y) in target.iter_mut().zip(&done[k]) {
                        *x += a * *y;
                    }
                }
                if b != T::zero() {
                    for (x, y) in target.iter_mut().zip(&self.rates[k]) {
                        *x += b * *y;
                    }
                }
            }
            let ti = t + self.c[i] * dt;
            hook.after_stage(ti, target)?;
            if i < s {
                sd.rhs(ti, &self.stages[i], &mut self.rates[i])?;
            }
        }
        u.copy_from_slice(&self.stages[s]);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// du/dt = λ u + cos t, exact solution known; check the observed order.
    struct Linear;
    impl SemiDiscretization<f64> for Linear {
        fn len(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, u: &[f64], du: &mut [f64]) -> Result<f64, NumericsError> {
            du[0] = -u[0] + t.cos();
            Ok(1.0)
        }
        fn stable_time_step(&self, cfl: f64, _max_speed: f64) -> f64 {
            cfl
        }
    }

    fn exact(t: f64) -> f64 {
        // u(0) = 1: u = (cos t + sin t)/2 + e^{-t}/2
        0.5 * (t.cos() + t.sin()) + 0.5 * (-t).exp()
    }

    fn error(tableau: ShuOsherTableau<f64>, n: usize) -> f64 {
        let mut rk = RungeKutta::new(tableau, 1);
        let mut u = [1.0];
        let dt = 2.0 / n as f64;
        let mut t = 0.0;
        for _ in 0..n {
            rk.step(&mut Linear, t, &mut u, |_, _| Ok(dt), &mut NoHook)
                .unwrap();
            t += dt;
        }
        (u[0] - exact(2.0)).abs()
    }

    #[test]
    fn schemes_reach_their_order() {
        let schemes: [ShuOsherTableau<f64>; 4] = [
            ForwardEuler.into(),
            SspRk2.into(),
            SspRk3.into(),
            ClassicalRk4.into(),
        ];
        for s in schemes {
            let order = s.order as f64;
            let e1 = error(s.clone(), 40);
            let e2 = error(s.clone(), 80);
            let observed = (e1 / e2).log2();
            assert!(
                (observed - order).abs() < 0.15,
                "{}: observed {observed}",
                s.name
            );
            assert!((s.abscissae()[s.stages()] - 1.0).abs() < 1e-15);
        }
    }
}
