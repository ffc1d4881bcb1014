//! The Newton steady solver applied to a [`Solver`].

use crate::Real;
use crate::error::Error;
use crate::numerics::flux::NumericalFlux;
use crate::numerics::newton::{NewtonReport, NewtonWorkspace, SteadySolver};
use crate::numerics::source::SourceDiscretization;
use crate::physics::model::Model;
use crate::solver::Solver;

impl SteadySolver {
    /// Drives `solver` to its steady state in place (its DG coefficients
    /// and the ends' state unknowns, a Windkessel's capacitor pressure
    /// say). On failure the solver keeps the best state reached (the
    /// smallest residual) and the error carries the residual history. Any
    /// source discretisation that provides its Jacobian
    /// ([`SourceDiscretization::source_jacobian`]) is accepted.
    pub fn solve<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>(
        &self,
        solver: &mut Solver<T, M, F, S>,
    ) -> Result<NewtonReport, Error> {
        self.solve_with(solver, &mut NewtonWorkspace::new())
    }

    /// [`SteadySolver::solve`] with the sparsity analysis of the Newton
    /// systems kept in `workspace` and reused by the next solve of the same
    /// pattern (the same mesh, degree and ends).
    pub fn solve_with<
        T: Real,
        M: Model<T>,
        F: NumericalFlux<T, M>,
        S: SourceDiscretization<T, M>,
    >(
        &self,
        solver: &mut Solver<T, M, F, S>,
        workspace: &mut NewtonWorkspace,
    ) -> Result<NewtonReport, Error> {
        let t = solver.time();
        self.solve_problem_with(&mut solver.system, t, &mut solver.u, workspace)
    }
}
