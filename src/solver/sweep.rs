//! Parameter sweeps: many independent cases on all cores.
//!
//! [`Sweep::run`] runs any per-case closure (a steady solve, a periodic
//! run, a network) over a slice of cases on a pool of threads and returns
//! each case's result or error in input order: a failing case does not
//! stop the others. [`Sweep::steady`] finds the steady states of many
//! cases (single vessels or networks) by Newton's method, with two
//! savings for cases on one mesh:
//!
//! - each worker thread keeps its [`NewtonWorkspace`], so the Jacobian's
//!   sparsity pattern and its symbolic LU are analysed once per thread
//!   instead of once per case;
//! - each case starts from the solution of the case before it in its chunk
//!   (a warm start), so order the cases so that neighbours are close (the
//!   fastest-varying parameter innermost, its direction reversed from one
//!   row to the next). A warm-started solve begins with a long pseudo time
//!   step ([`Sweep::warm_cfl`]: near the solution Newton's method needs no
//!   continuation); if it fails, the case is solved again from its own
//!   initial condition with the solver's settings.
//!
//! Cases are split into chunks of consecutive cases ([`Sweep::chunk`]);
//! workers take chunks as they become free. A warm start carries over
//! within a chunk only.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use crate::Real;
use crate::error::{Error, ParameterError};
use crate::numerics::newton::{NewtonReport, NewtonWorkspace, SteadySolver};
use crate::solver::{Simulation, VesselSystem};

/// What is told after every case: (cases done, cases in all).
pub type Progress = Arc<dyn Fn(usize, usize) + Send + Sync>;

/// A sweep's settings: threads, chunk size, the steady solver and its
/// savings, progress.
///
/// ```
/// use bloodflow1d::prelude::*;
/// use bloodflow1d::solver::sweep::Sweep;
/// let severities = [0.2, 0.3, 0.4, 0.5, 1.5]; // the last one is invalid
/// let results = Sweep::new().threads(2).steady(
///     &severities,
///     |&s| {
///         let vessel = Vessel::new(
///             PaperStenosis::new(6.0, 0.18, s)?,
///             SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
///             PowerLawProfile::from_gamma(9.0)?,
///             Fluid::new(1.055, 0.04)?,
///         )?;
///         SolverBuilder::new(ClassicalModel::new(vessel))
///             .elements(100)
///             .degree(1)
///             .initial_condition(InitialCondition::UniformFlow(2.29))
///             .inlet(BoundaryCondition::flow(2.29))
///             .outlet(BoundaryCondition::pressure(0.0))
///             .build()
///     },
///     |_, solver, _| Ok(solver.evaluate(0.0)?.pressure),
/// )?;
/// assert_eq!(results.len(), 5);
/// // in input order: the drop grows with the severity
/// let p: Vec<f64> = results[..4].iter().map(|r| *r.as_ref().unwrap()).collect();
/// assert!(p.windows(2).all(|w| w[1] > w[0]));
/// assert!(results[4].is_err()); // severity 1.5, reported in its place
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Clone)]
pub struct Sweep {
    threads: Option<usize>,
    chunk: usize,
    newton: SteadySolver,
    warm_start: bool,
    warm_cfl: f64,
    reuse_pattern: bool,
    progress: Option<Progress>,
}

impl core::fmt::Debug for Sweep {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Sweep")
            .field("threads", &self.threads)
            .field("chunk", &self.chunk)
            .field("newton", &self.newton)
            .field("warm_start", &self.warm_start)
            .field("warm_cfl", &self.warm_cfl)
            .field("reuse_pattern", &self.reuse_pattern)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Default for Sweep {
    fn default() -> Self {
        Self::new()
    }
}

impl Sweep {
    /// All cores, chunks of 32 cases, the default [`SteadySolver`], warm
    /// starts (with an initial pseudo time step of 1e4 explicit steps) and
    /// pattern reuse on, no progress.
    pub fn new() -> Self {
        Self {
            threads: None,
            chunk: 32,
            newton: SteadySolver::default(),
            warm_start: true,
            warm_cfl: 1e4,
            reuse_pattern: true,
            progress: None,
        }
    }

    /// The number of threads (at least 1; all cores by default).
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }

    /// The threads the sweep runs on: those set, or the default pool's
    /// (all cores, or `RAYON_NUM_THREADS`).
    pub fn thread_count(&self) -> usize {
        self.threads.unwrap_or_else(rayon::current_num_threads)
    }
    /// Consecutive cases a worker takes at once (at least 1): a warm start
    /// and a kept pattern carry over within a chunk, and smaller chunks
    /// balance the load better.
    pub fn chunk(mut self, cases: usize) -> Self {
        self.chunk = cases;
        self
    }

    /// The Newton solver of [`Sweep::steady`].
    pub fn newton(mut self, newton: SteadySolver) -> Self {
        self.newton = newton;
        self
    }

    /// Whether [`Sweep::steady`] starts each case from the solution of the
    /// one before it in its chunk (when their state vectors have one
    /// length; otherwise from the case's own initial condition).
    pub fn warm_start(mut self, on: bool) -> Self {
        self.warm_start = on;
        self
    }

    /// The initial pseudo time step of a warm-started solve, as a multiple
    /// of the explicit time step ([`SteadySolver::initial_cfl`] for it).
    pub fn warm_cfl(mut self, cfl: f64) -> Self {
        self.warm_cfl = cfl;
        self
    }

    /// Whether [`Sweep::steady`] keeps each worker's sparsity analysis
    /// from case to case ([`NewtonWorkspace`]).
    pub fn reuse_pattern(mut self, on: bool) -> Self {
        self.reuse_pattern = on;
        self
    }

    /// Called after every case with (cases done, cases in all), from the
    /// worker threads (so calls from two threads may arrive out of order).
    pub fn progress(mut self, progress: impl Fn(usize, usize) + Send + Sync + 'static) -> Self {
        self.progress = Some(Arc::new(progress));
        self
    }

    fn pool(&self) -> Result<rayon::ThreadPool, Error> {
        if self.chunk == 0 {
            return Err(ParameterError::new("chunk", 0.0, "at least one case per chunk").into());
        }
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(n) = self.threads {
            if n == 0 {
                return Err(ParameterError::new("threads", 0.0, "at least one thread").into());
            }
            builder = builder.num_threads(n);
        }
        builder
            .build()
            .map_err(|e| Error::Configuration(format!("sweep thread pool: {e}")))
    }

    /// `run(case)` for every case, in parallel; each result (or error) in
    /// the place of its case.
    pub fn run<C, R, F>(&self, cases: &[C], run: F) -> Result<Vec<Result<R, Error>>, Error>
    where
        C: Sync,
        R: Send,
        F: Fn(&C) -> Result<R, Error> + Sync,
    {
        let pool = self.pool()?;
        Ok(self.in_chunks(&pool, cases, |chunk, tell| {
            chunk
                .iter()
                .map(|case| {
                    let result = run(case);
                    tell();
                    result
                })
                .collect()
        }))
    }

    /// `work(chunk, tell)` for every chunk of `cases` on `pool` (`tell`
    /// after each case), the chunks' results joined in input order.
    fn in_chunks<C, R, W>(&self, pool: &rayon::ThreadPool, cases: &[C], work: W) -> Vec<R>
    where
        C: Sync,
        R: Send,
        W: Fn(&[C], &dyn Fn()) -> Vec<R> + Sync,
    {
        let done = AtomicUsize::new(0);
        let tell = || {
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(progress) = &self.progress {
                progress(n, cases.len());
            }
        };
        let chunks: Vec<Vec<R>> = pool.install(|| {
            cases
                .par_chunks(self.chunk)
                .map(|chunk| work(chunk, &tell))
                .collect()
        });
        chunks.into_iter().flatten().collect()
    }

    /// The steady state of every case by Newton's method: `build` makes
    /// the case's solver, the sweep solves it (with the warm start and the
    /// kept pattern, see the module docs) and `output` turns the solved
    /// solver and Newton's report into the case's result (after a failed
    /// warm start, the report of the cold solve). A failure in either, or
    /// of the solve, is that case's error.
    pub fn steady<C, T, D, R, B, O>(
        &self,
        cases: &[C],
        build: B,
        output: O,
    ) -> Result<Vec<Result<R, Error>>, Error>
    where
        C: Sync,
        R: Send,
        T: Real,
        D: VesselSystem<T>,
        B: Fn(&C) -> Result<Simulation<T, D>, Error> + Sync,
        O: Fn(&C, &Simulation<T, D>, &NewtonReport) -> Result<R, Error> + Sync,
    {
        self.newton.validate()?;
        SteadySolver {
            initial_cfl: self.warm_cfl,
            ..self.newton
        }
        .validate()
        .map_err(|_| ParameterError::new("warm_cfl", self.warm_cfl, "a positive CFL multiple"))?;
        let pool = self.pool()?;
        // one workspace per thread of the pool (each locked only by its own
        // thread, so never contended)
        let workspaces: Vec<Mutex<NewtonWorkspace>> = (0..pool.current_num_threads())
            .map(|_| Mutex::new(NewtonWorkspace::new()))
            .collect();
        Ok(self.in_chunks(&pool, cases, |chunk, tell| {
            let thread = rayon::current_thread_index().unwrap_or(0);
            let mut workspace = workspaces[thread % workspaces.len()]
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner());
            let mut previous: Option<Vec<T>> = None;
            chunk
                .iter()
                .map(|case| {
                    let result =
                        self.solve_case(case, &build, &output, &mut workspace, &mut previous);
                    tell();
                    result
                })
                .collect()
        }))
    }

    /// One case of [`Sweep::steady`], from `previous` (the last solution
    /// of the chunk, replaced by this one's) with `workspace`.
    fn solve_case<C, T, D, R, B, O>(
        &self,
        case: &C,
        build: &B,
        output: &O,
        workspace: &mut NewtonWorkspace,
        previous: &mut Option<Vec<T>>,
    ) -> Result<R, Error>
    where
        T: Real,
        D: VesselSystem<T>,
        B: Fn(&C) -> Result<Simulation<T, D>, Error>,
        O: Fn(&C, &Simulation<T, D>, &NewtonReport) -> Result<R, Error>,
    {
        let mut solver = match build(case) {
            Ok(s) => s,
            Err(e) => {
                *previous = None;
                return Err(e);
            }
        };
        let warm = self.warm_start
            && previous
                .as_deref()
                .is_some_and(|u| u.len() == solver.state_vector().len());
        let mut solved = if warm {
            let u = previous.as_deref().expect("checked above");
            let newton = SteadySolver {
                initial_cfl: self.warm_cfl,
                ..self.newton
            };
            // the neighbour's state may not even be admissible here: that
            // failure, too, goes to the cold retry
            solver
                .set_state_vector(u)
                .and_then(|()| self.solve_one(&newton, &mut solver, workspace))
        } else {
            self.solve_one(&self.newton, &mut solver, workspace)
        };
        if warm && solved.is_err() {
            // too far from the neighbour: from the case's own start
            solver = match build(case) {
                Ok(s) => s,
                Err(e) => {
                    *previous = None;
                    return Err(e);
                }
            };
            solved = self.solve_one(&self.newton, &mut solver, workspace);
        }
        let report = match solved {
            Ok(r) => r,
            Err(e) => {
                // a failed case is no start for the next one
                *previous = None;
                return Err(e);
            }
        };
        if self.warm_start {
            *previous = Some(solver.state_vector().to_vec());
        }
        output(case, &solver, &report)
    }

    fn solve_one<T: Real, D: VesselSystem<T>>(
        &self,
        newton: &SteadySolver,
        solver: &mut Simulation<T, D>,
        workspace: &mut NewtonWorkspace,
    ) -> Result<NewtonReport, Error> {
        if self.reuse_pattern {
            newton.solve_with(solver, workspace)
        } else {
            newton.solve(solver)
        }
    }
}
