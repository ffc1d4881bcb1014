//! Steady states by Newton's method with pseudo-transient continuation.
//!
//! The steady state solves L(u) = 0 for the DG operator L (boundary
//! conditions included). Starting from the solver's current state, each
//! iteration solves
//!
//!   (I/Δτ - J) δ = L(u),   u ← u + δ,
//!
//! with the Jacobian J = ∂L/∂u assembled into a faer sparse matrix
//! ([`crate::dg::DgOperator::jacobian`]) and factorised by sparse LU whose
//! symbolic analysis is computed once and reused. The pseudo time step grows
//! as the residual falls (switched evolution relaxation,
//! Δτ ← Δτ ||L_old||/||L_new||), so the iteration starts as a robust implicit
//! march from a poor guess (A = A0, Q = 0 or Q = Q_in) and ends as Newton's
//! method. The residual is the same as that of
//! [`Solver::run_to_steady`](crate::solver::Solver::run_to_steady): max over
//! the two variables of ||L_v(u)|| / ||u_v||, a relative rate of change per
//! unit time.

use std::time::{Duration, Instant};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::lu::{
    LuRef, LuSymbolicParams, NumericLu, SymbolicLu, factorize_symbolic_lu,
};
use faer::sparse::{Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Conj, Mat, Par};

use crate::Real;
use crate::error::{Error, check};
use crate::flux::NumericalFlux;
use crate::model::Model;
use crate::solver::Solver;
use crate::source::Pointwise;
use crate::time::SemiDiscretization;

/// Settings of [`SteadySolver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadySolver {
    /// Stop when the residual (1/time) falls below this.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Initial pseudo time step as a multiple of the explicit CFL time step.
    pub initial_cfl: f64,
}

impl Default for SteadySolver {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iterations: 100,
            initial_cfl: 10.0,
        }
    }
}

/// What a Newton steady solve did.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonReport {
    /// Iterations taken.
    pub iterations: usize,
    /// Residual before each iteration and after the last.
    pub history: Vec<f64>,
    /// Pseudo time step of each iteration.
    pub pseudo_time_steps: Vec<f64>,
    /// Final residual.
    pub residual: f64,
    /// Wall-clock time.
    pub wall: Duration,
}

/// What a solve computes once from the Jacobian's sparsity: the symbolic
/// matrix, the order of the triplet values in it, the symbolic LU and the
/// workspace of the numeric factorisation and solve.
struct Pattern {
    matrix: SymbolicSparseColMat<usize>,
    order: faer::sparse::Argsort<usize>,
    lu: SymbolicLu<usize>,
    workspace: MemBuffer,
}

fn residual_norm<T: Real>(u: &[T], r: &[T]) -> f64 {
    let mut num = [0.0f64; 2];
    let mut den = [0.0f64; 2];
    for (i, (x, y)) in u.iter().zip(r).enumerate() {
        num[i % 2] += y.as_f64() * y.as_f64();
        den[i % 2] += x.as_f64() * x.as_f64();
    }
    let f = |v: usize| {
        if den[v] > 0.0 {
            (num[v] / den[v]).sqrt()
        } else {
            num[v].sqrt()
        }
    };
    f(0).max(f(1))
}

impl SteadySolver {
    /// Settings with the given tolerance (1/time) and defaults otherwise.
    pub fn with_tolerance(tolerance: f64) -> Result<Self, Error> {
        Ok(Self {
            tolerance: check("tolerance", tolerance, "a positive tolerance", |t| t > 0.0)?,
            ..Self::default()
        })
    }

    /// Drives `solver` to its steady state in place. On failure the solver
    /// keeps its last admissible state and a typed error is returned.
    pub fn solve<T: Real, M: Model<T>, F: NumericalFlux<T>>(
        &self,
        solver: &mut Solver<T, M, F, Pointwise>,
    ) -> Result<NewtonReport, Error> {
        check("tolerance", self.tolerance, "a positive tolerance", |t| {
            t > 0.0
        })?;
        check(
            "initial_cfl",
            self.initial_cfl,
            "a positive CFL multiple",
            |c| c > 0.0,
        )?;
        let start = Instant::now();
        let t = solver.time();
        let n = solver.degrees_of_freedom();
        let len = solver.operator().len();
        let mut u: Vec<T> = solver.state_vector().to_vec();
        let mut r = vec![T::zero(); len];
        let speed = solver.operator_mut().rhs(t, &u, &mut r)?;
        let mut res = residual_norm(&u[..n], &r[..n]);
        let mut history = vec![res];
        let mut steps = Vec::new();
        let k = solver.degree();
        let h = solver.mesh().min_width().as_f64();
        let mut dtau = self.initial_cfl * h / ((2 * k + 1) as f64 * speed.as_f64());
        // sparsity pattern, value order and symbolic LU: computed once
        let mut pattern: Option<Pattern> = None;
        let mut values: Vec<f64> = Vec::new();
        let mut numeric = NumericLu::<usize, f64>::new();
        let mut delta = Mat::<f64>::zeros(n, 1);
        let mut iterations = 0;
        while res > self.tolerance {
            if iterations == self.max_iterations || !res.is_finite() {
                return Err(Error::SteadyNewtonNotConverged {
                    iterations,
                    residual: res,
                    tolerance: self.tolerance,
                });
            }
            let jac = solver.operator_mut().jacobian(t, &u)?;
            if pattern.is_none() {
                let pairs: Vec<Pair<usize, usize>> = jac
                    .iter()
                    .map(|&(i, j, _)| Pair { row: i, col: j })
                    .chain((0..n).map(|i| Pair { row: i, col: i }))
                    .collect();
                let (sym, order) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
                    .map_err(|e| Error::Configuration(format!("Jacobian pattern: {e:?}")))?;
                // The Jacobian is block tridiagonal with dense blocks of
                // 2(k+1) rows: a supernodal factorisation works on those
                // blocks with dense kernels (faer's automatic choice picks
                // the slower simplicial one at these sizes).
                let params = LuSymbolicParams {
                    supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                    ..Default::default()
                };
                let lu = factorize_symbolic_lu(sym.as_ref(), params)
                    .map_err(|e| Error::Configuration(format!("symbolic LU: {e:?}")))?;
                let scratch = lu
                    .factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default())
                    .or(lu.solve_in_place_scratch::<f64>(1, Par::Seq));
                let workspace = MemBuffer::try_new(scratch)
                    .map_err(|e| Error::Configuration(format!("LU workspace: {e:?}")))?;
                pattern = Some(Pattern {
                    matrix: sym,
                    order,
                    lu,
                    workspace,
                });
            }
            let Pattern {
                matrix: sym,
                order,
                lu: symbolic_lu,
                workspace,
            } = pattern.as_mut().expect("pattern set above");
            let mut accepted = false;
            for _ in 0..30 {
                values.clear();
                values.extend(jac.iter().map(|&(_, _, v)| -v.as_f64()));
                values.extend(std::iter::repeat_n(1.0 / dtau, n));
                let a = SparseColMat::<usize, f64>::new_from_argsort(sym.clone(), order, &values)
                    .map_err(|e| Error::Configuration(format!("Jacobian assembly: {e:?}")))?;
                let stack = MemStack::new(workspace);
                symbolic_lu
                    .factorize_numeric_lu(
                        &mut numeric,
                        a.as_ref(),
                        Par::Seq,
                        stack,
                        Default::default(),
                    )
                    .map_err(|e| Error::Configuration(format!("sparse LU: {e:?}")))?;
                for i in 0..n {
                    delta[(i, 0)] = r[i].as_f64();
                }
                LuRef::new_unchecked(symbolic_lu, &numeric).solve_in_place_with_conj(
                    Conj::No,
                    delta.as_mut(),
                    Par::Seq,
                    MemStack::new(workspace),
                );
                let mut trial = u.clone();
                for i in 0..n {
                    trial[i] += T::of(delta[(i, 0)]);
                }
                let mut r_new = vec![T::zero(); len];
                match solver.operator_mut().rhs(t, &trial, &mut r_new) {
                    Ok(_) => {
                        let res_new = residual_norm(&trial[..n], &r_new[..n]);
                        if res_new.is_finite() {
                            steps.push(dtau);
                            dtau = (dtau * res / res_new.max(1e-300)).min(1e15);
                            u = trial;
                            r = r_new;
                            res = res_new;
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
                return Err(Error::SteadyNewtonNotConverged {
                    iterations,
                    residual: res,
                    tolerance: self.tolerance,
                });
            }
            iterations += 1;
            history.push(res);
        }
        solver.set_state_vector(&u)?;
        Ok(NewtonReport {
            iterations,
            history,
            pseudo_time_steps: steps,
            residual: res,
            wall: start.elapsed(),
        })
    }
}
