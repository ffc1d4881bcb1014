//! Steady states by Newton's method with pseudo-transient continuation.
//!
//! The steady state solves L(u) = 0 for a [`SteadyProblem`] (a
//! semi-discretisation with its Jacobian, boundary conditions and their
//! auxiliary unknowns included). Starting from the given state, each
//! iteration solves
//!
//!   (I/Δτ - J) δ = L(u),   u ← u + δ,
//!
//! with the Jacobian J = ∂L/∂u ([`SteadyProblem::jacobian_into`]) assembled
//! into a faer sparse matrix and factorised by sparse LU whose
//! symbolic analysis is computed once and reused. The pseudo time step grows
//! as the residual falls (switched evolution relaxation,
//! Δτ ← Δτ ||L_old||/||L_new||), so the iteration starts as a robust implicit
//! march from a poor guess (A = A0, Q = 0 or Q = Q_in) and ends as Newton's
//! method.
//!
//! The residual is the problem's [`SteadyProblem::residual_norm`] (for a DG
//! domain [`steady_residual`] and the auxiliary unknowns' relative rates),
//! the same as that of time-marching to a steady state. It
//! cannot fall below a round-off floor, which the solver estimates at every
//! iteration from the Jacobian (the residual that rounding the state to
//! machine precision alone would leave); the solve stops once the residual is
//! below the tolerance or below a multiple of that floor, whichever is
//! larger, so that the default settings are reachable on every mesh.
//!
//! May import: the scalar, [`crate::error`] and the other numerics modules.

use std::time::{Duration, Instant};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::lu::{
    LuRef, LuSymbolicParams, NumericLu, SymbolicLu, factorize_symbolic_lu,
};
use faer::sparse::{Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Conj, Mat, Par};

use crate::Real;
use crate::error::{Error, NumericsError, check};
use crate::numerics::time::SemiDiscretization;

/// A semi-discretisation whose steady state Newton's method can find: the
/// first [`SteadyProblem::steady_len`] unknowns are solved for (the rest,
/// running integrals, are left alone), with a residual norm and the
/// Jacobian of the right-hand side.
pub trait SteadyProblem<T: Real>: SemiDiscretization<T> {
    /// How many leading unknowns make up the steady state.
    fn steady_len(&self) -> usize;

    /// The steady residual (1/time) of the rates `rate` at the state `u`
    /// with the largest wave speed `speed`, over the steady unknowns (both
    /// slices at least [`SteadyProblem::steady_len`] long).
    fn residual_norm(&self, u: &[T], speed: T, rate: &[T]) -> f64;

    /// ∂(rate)/∂u over the steady unknowns, as (row, column, value)
    /// triplets (duplicates summed) into `out` (cleared first); the
    /// triplets must come in the same order with the same indices at every
    /// call, so that the sparsity pattern can be reused.
    fn jacobian_into(
        &mut self,
        t: T,
        u: &[T],
        out: &mut Vec<(usize, usize, T)>,
    ) -> Result<(), NumericsError>;
}

/// The steady-state residual of a time derivative: the larger of
///
///   ||dA/dt|| / ||A||   and   ||dQ/dt|| / (||A|| λ_max),
///
/// over the DG coefficients (`u` interleaved as `[A, Q, A, Q, ...]`,
/// `rate[i]` the rate of coefficient i), with λ_max the largest wave speed
/// of the state. Both are relative rates of change, in 1/time: a pressure
/// change δp moves A by δp A/(ρ c^2) and Q by δp A/(ρ c), so A λ_max is the
/// flow scale on which Q changes, and the residual does not depend on the
/// units or on how large Q is (a state at rest, Q = 0, has a finite
/// residual).
///
/// ```
/// use bloodflow1d::numerics::newton::steady_residual;
/// let u = [2.0, 0.0, 2.0, 0.0]; // A = 2 in two coefficients, Q = 0
/// let rate = [0.0, 1.0, 0.0, 0.0];
/// let r = steady_residual(&u, 10.0, &rate);
/// assert!((r - 1.0 / (8.0_f64.sqrt() * 10.0)).abs() < 1e-15);
/// ```
pub fn steady_residual<T: Real>(u: &[T], speed: T, rate: &[T]) -> f64 {
    let mut num = [0.0f64; 2];
    let mut area = 0.0f64;
    for (i, (x, r)) in u.iter().zip(rate).enumerate() {
        let r = r.as_f64();
        num[i % 2] += r * r;
        if i % 2 == 0 {
            area += x.as_f64() * x.as_f64();
        }
    }
    let area = area.sqrt();
    (num[0].sqrt() / area).max(num[1].sqrt() / (area * speed.as_f64()))
}

/// Which sparse LU factorisation of faer solves the Newton systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Factorization {
    /// Supernodal: dense kernels on the Jacobian's blocks of 2(k+1) rows
    /// (the default; faster from k = 2 on, but faer allocates working
    /// memory inside every numeric factorisation).
    #[default]
    Supernodal,
    /// Simplicial: allocates nothing after the first factorisation.
    Simplicial,
}

/// Settings of [`SteadySolver`] (`SteadySolver::default()
/// .max_iterations(50)`; checked by [`SteadySolver::validate`] when a solve
/// starts).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SteadySolver {
    /// Stop when the residual ([`steady_residual`], 1/time) falls below
    /// this...
    pub tolerance: f64,
    /// ...or below this multiple of the estimated round-off floor, whichever
    /// is larger. A tolerance below the floor cannot be met; the report says
    /// which criterion stopped the solve ([`NewtonReport::target`]).
    pub round_off_factor: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Initial pseudo time step as a multiple of the explicit CFL time step.
    pub initial_cfl: f64,
    /// The sparse LU factorisation.
    pub factorization: Factorization,
}

crate::setters::setters!(impl[] SteadySolver {
    tolerance: f64,
    round_off_factor: f64,
    max_iterations: usize,
    initial_cfl: f64,
    factorization: Factorization,
});

impl Default for SteadySolver {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            round_off_factor: 10.0,
            max_iterations: 100,
            initial_cfl: 10.0,
            factorization: Factorization::Supernodal,
        }
    }
}

/// The largest round-off floor a solve accepts, in rounding units of the
/// state per wave step: floor × dt / ε, with dt the problem's stable step
/// at CFL 1 for the waves of the state the solve started from and ε the
/// scalar's machine epsilon. The paper's 50 % case has
/// 3 to 5 on every mesh that resolves it, in f64 and f32 alike, and 1e12
/// to 2e13 on 10 or 20 P1 elements and 10 P2 elements, where Newton used
/// to return p(0) = 142,766 dyn/cm² (converged: 8,683) within its target.
pub const UNTRUSTED_FLOOR: f64 = 1000.0;

/// Which criterion accepted a Newton solve.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Verdict {
    /// The residual fell below the tolerance.
    Converged,
    /// The residual fell below a multiple of the round-off floor, above
    /// the tolerance (which the discretisation cannot resolve in this
    /// scalar type); the floor is within [`UNTRUSTED_FLOOR`].
    RoundOffFloor {
        /// The estimated floor (1/time).
        floor: f64,
        /// The residual reached.
        residual: f64,
    },
}

/// What a Newton steady solve did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct NewtonReport {
    /// Which criterion accepted the state.
    pub verdict: Verdict,
    /// Iterations taken.
    pub iterations: usize,
    /// Residual before each iteration and after the last.
    pub history: Vec<f64>,
    /// Pseudo time step of each iteration.
    pub pseudo_time_steps: Vec<f64>,
    /// Final residual.
    pub residual: f64,
    /// Estimated round-off floor of the residual (at the last state whose
    /// Jacobian was assembled: the final one or the one before it).
    pub floor: f64,
    /// The requested tolerance.
    pub tolerance: f64,
    /// The target that was met: max(tolerance, round_off_factor × floor).
    pub target: f64,
    /// Wall-clock time.
    pub wall: Duration,
}

impl NewtonReport {
    /// Whether the round-off floor, not the tolerance, set the target (the
    /// tolerance was below what the discretisation can resolve in this
    /// scalar type).
    pub fn limited_by_round_off(&self) -> bool {
        self.target > self.tolerance
    }
}

/// What Newton's method keeps from one solve to the next: the Jacobian's
/// sparsity pattern with its symbolic LU factorisation and the
/// factorisation's workspace. A solve reuses them when the next problem's
/// Jacobian has the same pattern (the same mesh, degree and ends: the
/// triplets come in the same order with the same indices), and analyses the
/// pattern afresh otherwise, so a workspace can be passed to any solve.
/// Many cases on one mesh (a parameter sweep,
/// [`crate::solver::sweep`]) then pay for the analysis once.
///
/// ```
/// use bloodflow1d::numerics::newton::{NewtonWorkspace, SteadySolver};
/// use bloodflow1d::prelude::*;
/// let mut workspace = NewtonWorkspace::new();
/// for severity in [0.3, 0.5] {
///     let vessel = Vessel::new(
///         PaperStenosis::new(6.0, 0.18, severity)?,
///         SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
///         PowerLawProfile::from_gamma(9.0)?,
///         Fluid::new(1.055, 0.04)?,
///     )?;
///     let mut solver = SolverBuilder::new(ClassicalModel::new(vessel))
///         .elements(40)
///         .degree(1)
///         .initial_condition(InitialCondition::UniformFlow(2.29))
///         .inlet(BoundaryCondition::flow(2.29))
///         .outlet(BoundaryCondition::pressure(0.0))
///         .build()?;
///     SteadySolver::default().solve_with(&mut solver, &mut workspace)?;
/// }
/// assert_eq!(workspace.analyses(), 1); // the second case reused the first's
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Default)]
pub struct NewtonWorkspace {
    /// The pattern's (row, column) triplet indices and what was computed
    /// from them.
    pattern: Option<(Vec<(usize, usize)>, Pattern)>,
    factorization: Option<Factorization>,
    analyses: usize,
}

impl core::fmt::Debug for NewtonWorkspace {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("NewtonWorkspace")
            .field(
                "unknowns",
                &self.pattern.as_ref().map(|(_, p)| p.diagonal.len()),
            )
            .field("analyses", &self.analyses)
            .finish()
    }
}

impl NewtonWorkspace {
    /// An empty workspace (the first solve analyses its pattern).
    pub fn new() -> Self {
        Self::default()
    }

    /// How many sparsity patterns the solves that used this workspace
    /// analysed (1 when every problem had the first one's).
    pub fn analyses(&self) -> usize {
        self.analyses
    }

    /// The pattern for the Jacobian `jac` of n unknowns: the kept one if
    /// `jac` has its indices, else a new analysis.
    fn pattern<T: Real>(
        &mut self,
        n: usize,
        jac: &[(usize, usize, T)],
        factorization: Factorization,
    ) -> Result<&mut Pattern, Error> {
        let same = match &self.pattern {
            Some((indices, p)) => {
                self.factorization == Some(factorization)
                    && p.diagonal.len() == n
                    && indices.len() == jac.len()
                    && indices
                        .iter()
                        .zip(jac)
                        .all(|(&(i, j), &(r, c, _))| i == r && j == c)
            }
            None => false,
        };
        if !same {
            let indices = jac.iter().map(|&(i, j, _)| (i, j)).collect();
            self.pattern = Some((indices, Pattern::new(n, jac, factorization)?));
            self.factorization = Some(factorization);
            self.analyses += 1;
        }
        Ok(&mut self.pattern.as_mut().expect("pattern set above").1)
    }
}

/// What a solve computes once from the Jacobian's sparsity: the matrix
/// (whose values are overwritten in place), where each Jacobian triplet
/// and each diagonal entry lands among its values, the symbolic LU and the
/// workspace of the numeric factorisation and solve.
struct Pattern {
    matrix: SparseColMat<usize, f64>,
    slots: Vec<usize>,
    diagonal: Vec<usize>,
    lu: SymbolicLu<usize>,
    workspace: MemBuffer,
}

impl Pattern {
    fn new<T: Real>(
        n: usize,
        jac: &[(usize, usize, T)],
        factorization: Factorization,
    ) -> Result<Self, Error> {
        let pairs: Vec<Pair<usize, usize>> = jac
            .iter()
            .map(|&(i, j, _)| Pair { row: i, col: j })
            .chain((0..n).map(|i| Pair { row: i, col: i }))
            .collect();
        let (sym, order) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
            .map_err(|e| Error::Configuration(format!("Jacobian pattern: {e:?}")))?;
        // The Jacobian is block tridiagonal with dense blocks of 2(k+1)
        // rows: a supernodal factorisation works on those blocks with dense
        // kernels (faer's automatic choice picks the slower simplicial one
        // at these sizes).
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: match factorization {
                Factorization::Supernodal => SupernodalThreshold::FORCE_SUPERNODAL,
                Factorization::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
            },
            ..Default::default()
        };
        let lu = factorize_symbolic_lu(sym.as_ref(), params)
            .map_err(|e| Error::Configuration(format!("symbolic LU: {e:?}")))?;
        let scratch = lu
            .factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default())
            .or(lu.solve_in_place_scratch::<f64>(1, Par::Seq));
        let workspace = MemBuffer::try_new(scratch)
            .map_err(|e| Error::Configuration(format!("LU workspace: {e:?}")))?;
        // where (row, col) sits among the column-compressed values
        let slot = |m: &SymbolicSparseColMat<usize>, row: usize, col: usize| -> usize {
            let start = m.col_ptr()[col];
            let rows = &m.row_idx()[start..m.col_ptr()[col + 1]];
            start + rows.partition_point(|&r| r < row)
        };
        let slots = jac.iter().map(|&(i, j, _)| slot(&sym, i, j)).collect();
        let diagonal = (0..n).map(|i| slot(&sym, i, i)).collect();
        let zeros = vec![0.0; pairs.len()];
        let matrix = SparseColMat::<usize, f64>::new_from_argsort(sym, &order, &zeros)
            .map_err(|e| Error::Configuration(format!("Jacobian assembly: {e:?}")))?;
        Ok(Self {
            matrix,
            slots,
            diagonal,
            lu,
            workspace,
        })
    }

    /// Writes I/Δτ - J into the matrix.
    fn assemble<T: Real>(&mut self, jac: &[(usize, usize, T)], inv_dtau: f64) {
        let values = self.matrix.val_mut();
        values.fill(0.0);
        for (&(_, _, v), &k) in jac.iter().zip(&self.slots) {
            values[k] -= v.as_f64();
        }
        for &k in &self.diagonal {
            values[k] += inv_dtau;
        }
    }
}

/// The residual left by rounding the state alone: machine epsilon times
/// the residual norm of |J| |u| (the componentwise size of the terms whose
/// difference forms L(u)).
fn round_off_floor<T: Real, P: SteadyProblem<T>>(
    problem: &P,
    u: &[T],
    speed: T,
    jac: &[(usize, usize, T)],
    scratch: &mut [T],
) -> f64 {
    scratch.fill(T::zero());
    for &(i, j, v) in jac {
        scratch[i] += (v * u[j]).abs();
    }
    T::epsilon().as_f64() * problem.residual_norm(u, speed, scratch)
}

impl SteadySolver {
    /// Settings with the given tolerance (1/time) and defaults otherwise.
    pub fn with_tolerance(tolerance: f64) -> Result<Self, Error> {
        Ok(Self {
            tolerance: check("tolerance", tolerance, "a positive tolerance", |t| t > 0.0)?,
            ..Self::default()
        })
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<(), Error> {
        check("tolerance", self.tolerance, "a positive tolerance", |t| {
            t > 0.0
        })?;
        check(
            "round_off_factor",
            self.round_off_factor,
            "a factor >= 1 (the floor itself cannot be reached reliably)",
            |c| c >= 1.0,
        )?;
        check(
            "initial_cfl",
            self.initial_cfl,
            "a positive CFL multiple",
            |c| c > 0.0,
        )?;
        Ok(())
    }

    /// Drives `u` (a state vector of `problem`) to the steady state at time
    /// `t` in place. On failure `u` holds the best state reached (the
    /// smallest residual) and the error carries the residual history.
    pub fn solve_problem<T: Real, P: SteadyProblem<T>>(
        &self,
        problem: &mut P,
        t: T,
        u: &mut [T],
    ) -> Result<NewtonReport, Error> {
        self.solve_problem_with(problem, t, u, &mut NewtonWorkspace::new())
    }

    /// [`SteadySolver::solve_problem`] with the sparsity analysis kept in
    /// (and, where the pattern is the same, taken from) `workspace`.
    pub fn solve_problem_with<T: Real, P: SteadyProblem<T>>(
        &self,
        problem: &mut P,
        t: T,
        u: &mut [T],
        workspace: &mut NewtonWorkspace,
    ) -> Result<NewtonReport, Error> {
        self.validate()?;
        let start = Instant::now();
        let n = problem.steady_len();
        let len = problem.len();
        let output = u;
        let mut u: Vec<T> = output.to_vec();
        let mut r = vec![T::zero(); len];
        let mut speed = problem.rhs(t, &u, &mut r)?;
        let start_speed = speed;
        let mut res = problem.residual_norm(&u, speed, &r);
        let mut history = Vec::with_capacity(self.max_iterations + 1);
        history.push(res);
        let mut steps = Vec::with_capacity(self.max_iterations);
        let mut dtau = problem
            .stable_time_step(T::of(self.initial_cfl), speed)
            .as_f64();
        // buffers reused by every iteration and trial
        let mut jac: Vec<(usize, usize, T)> = Vec::new();
        let mut pattern: Option<&mut Pattern> = None;
        let mut numeric = NumericLu::<usize, f64>::new();
        let mut delta = Mat::<f64>::zeros(n, 1);
        let mut trial = u.clone();
        let mut r_trial = vec![T::zero(); len];
        let mut scratch = vec![T::zero(); n];
        let mut best = (res, u.clone(), f64::NAN);
        let mut iterations = 0;
        let fail = |iterations: usize, best: &(f64, Vec<T>, f64), history: Vec<f64>| {
            Error::SteadyNewtonNotConverged {
                iterations,
                residual: best.0,
                tolerance: self.tolerance,
                floor: best.2,
                target: self.tolerance.max(self.round_off_factor * best.2),
                history,
            }
        };
        // the floor of the previous iterate: it changes little from one
        // iterate to the next, and checking against it first saves the
        // Jacobian of the final state
        let mut known_floor: Option<f64> = None;
        let target_of = |floor: f64| self.tolerance.max(self.round_off_factor * floor);
        let (floor, target) = loop {
            if let Some(floor) = known_floor
                && res <= target_of(floor)
            {
                break (floor, target_of(floor));
            }
            problem.jacobian_into(t, &u, &mut jac)?;
            let floor = round_off_floor(problem, &u, speed, &jac, &mut scratch);
            known_floor = Some(floor);
            if res <= best.0 {
                best.0 = res;
                best.1.copy_from_slice(&u);
                best.2 = floor;
            }
            if res <= target_of(floor) {
                break (floor, target_of(floor));
            }
            if iterations == self.max_iterations || !res.is_finite() {
                output.copy_from_slice(&best.1);
                return Err(fail(iterations, &best, history));
            }
            if pattern.is_none() {
                pattern = Some(workspace.pattern(n, &jac, self.factorization)?);
            }
            let p = pattern.as_deref_mut().expect("pattern set above");
            let mut accepted = false;
            for _ in 0..30 {
                p.assemble(&jac, 1.0 / dtau);
                let stack = MemStack::new(&mut p.workspace);
                p.lu.factorize_numeric_lu(
                    &mut numeric,
                    p.matrix.as_ref(),
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .map_err(|e| Error::Configuration(format!("sparse LU: {e:?}")))?;
                for i in 0..n {
                    delta[(i, 0)] = r[i].as_f64();
                }
                LuRef::new_unchecked(&p.lu, &numeric).solve_in_place_with_conj(
                    Conj::No,
                    delta.as_mut(),
                    Par::Seq,
                    MemStack::new(&mut p.workspace),
                );
                trial.copy_from_slice(&u);
                for i in 0..n {
                    trial[i] += T::of(delta[(i, 0)]);
                }
                match problem.rhs(t, &trial, &mut r_trial) {
                    Ok(s) => {
                        let res_new = problem.residual_norm(&trial, s, &r_trial);
                        if res_new.is_finite() {
                            steps.push(dtau);
                            dtau = (dtau * res / res_new.max(1e-300)).min(1e15);
                            std::mem::swap(&mut u, &mut trial);
                            std::mem::swap(&mut r, &mut r_trial);
                            res = res_new;
                            speed = s;
                            accepted = true;
                            break;
                        }
                        dtau *= 0.25;
                    }
                    // an inadmissible trial state: take a smaller pseudo step
                    Err(_) => dtau *= 0.25,
                }
            }
            if !accepted {
                output.copy_from_slice(&best.1);
                return Err(fail(iterations, &best, history));
            }
            iterations += 1;
            history.push(res);
        };
        output.copy_from_slice(&u);
        let verdict = if res <= self.tolerance {
            Verdict::Converged
        } else {
            // the waves of the starting state: a state swamped by rounding
            // can have absurd wave speeds of its own (1e16 cm/s where the
            // throat's area fell to rounding)
            let wave_step = problem.stable_time_step(T::one(), start_speed).as_f64();
            let rounding_units = floor * wave_step / T::epsilon().as_f64();
            if rounding_units.is_nan() || rounding_units > UNTRUSTED_FLOOR {
                return Err(Error::SteadyStateUntrusted {
                    iterations,
                    residual: res,
                    floor,
                    rounding_units,
                });
            }
            Verdict::RoundOffFloor {
                floor,
                residual: res,
            }
        };
        Ok(NewtonReport {
            verdict,
            iterations,
            history,
            pseudo_time_steps: steps,
            residual: res,
            floor,
            tolerance: self.tolerance,
            target,
            wall: start.elapsed(),
        })
    }
}
