//! A network's semi-discretisation: one [`DgSemidiscretization`] per
//! vessel, their junction ends coupled at every stage by
//! [`JunctionCoupling`], in one state vector that the time integrators
//! advance and the steady Newton solver solves.
//!
//! The state vector holds the steady parts of the vessels one after the
//! other (each vessel's DG coefficients and its ends' state unknowns, see
//! [`crate::numerics::semidiscretization`]), then the flows of the inertial
//! two-port elements ([`crate::network::element`]), then the running
//! integrals of the vessels in the same order; so the steady unknowns of the
//! whole network come first, as [`SteadyProblem`] requires.
//!
//! A right-hand side takes the vessels' end traces, solves every junction
//! from them, and finishes each vessel with the junction states supplied at
//! its coupled ends. The flux at a coupled end is F(u_j) of the junction
//! state (the state at the end of the Riemann problem between the trace and
//! the junction), so the volume leaving one vessel enters the others to
//! rounding (the junction shares its last mass imbalance among the ends).
//!
//! May import: the scalar, [`crate::error`], the numerics, the physics'
//! models and the network's topology and junctions.

use crate::Real;
use crate::error::NumericsError;
use crate::network::element::Element;
use crate::network::junction::{
    JunctionCoupling, JunctionEnd, JunctionPressure, JunctionScratch, JunctionSolution,
};
use crate::network::topology::{EndRole, Topology};
use crate::numerics::ends::{BoxedEnd, EndFlux, EndState, Side};
use crate::numerics::flux::NumericalFlux;
use crate::numerics::law::{State, difference_step};
use crate::numerics::newton::SteadyProblem;
use crate::numerics::semidiscretization::DgSemidiscretization;
use crate::numerics::source::SourceDiscretization;
use crate::numerics::time::SemiDiscretization;
use crate::physics::loss::TwoPort;
use crate::physics::model::Model;

/// Traces of vessels that a partial right-hand side does not advance
/// ([`NetworkSemidiscretization::rhs_active`]): the end traces (inlet,
/// outlet) of vessel `vessel` at time t.
pub(crate) trait TraceSource<T> {
    /// [u_h(0), u_h(L)] of the vessel at t.
    fn trace(&self, vessel: usize, t: T) -> [State<T>; 2];
}

/// The source for a right-hand side of every vessel: never asked.
struct NoTraces;

impl<T: Real> TraceSource<T> for NoTraces {
    fn trace(&self, _vessel: usize, _t: T) -> [State<T>; 2] {
        unreachable!("every vessel is active")
    }
}

/// The vessels of a network with their junctions (see the
/// [module docs](self)).
pub struct NetworkSemidiscretization<T: Real, M: Model<T>, F, S> {
    vessels: Vec<DgSemidiscretization<T, M, F, S>>,
    topology: Topology,
    coupling: JunctionCoupling,
    /// The junctions' own pressure laws (`None`: the coupling's continuity).
    laws: Vec<Option<std::sync::Arc<dyn JunctionPressure<T>>>>,
    /// Start of each vessel's steady block; one more entry for the end.
    steady: Vec<usize>,
    /// Start of each vessel's integrals; one more entry for the end.
    integrals: Vec<usize>,
    scratch: Vec<JunctionScratch<T>>,
    /// The last solution of each junction.
    solutions: Vec<JunctionSolution>,
    /// The largest residuals and iterations since the last reset.
    worst: JunctionSolution,
    traces: Vec<[State<T>; 2]>,
    supplied: Vec<[Option<EndState<T>>; 2]>,
    speeds: Vec<T>,
    /// Every vessel active (for the full right-hand side).
    everyone: Vec<bool>,
    /// The two-port element at each junction, if it has one.
    elements: Vec<Option<Element<T>>>,
    /// Whether inertial elements follow their quasi-steady flow (for a
    /// steady solve, [`crate::network::element`]).
    steady_elements: bool,
}

impl<T, M, F, S> NetworkSemidiscretization<T, M, F, S>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    /// Joins the vessels (in the topology's order; their coupled ends hold
    /// [`SuppliedEnd`](crate::numerics::ends::SuppliedEnd) placeholders)
    /// at the topology's junctions.
    ///
    /// # Panics
    ///
    /// If the number of vessels differs from the topology's.
    pub fn new(
        vessels: Vec<DgSemidiscretization<T, M, F, S>>,
        topology: Topology,
        coupling: JunctionCoupling,
    ) -> Self {
        let n = vessels.len();
        assert_eq!(
            n,
            topology.vessels(),
            "NetworkSemidiscretization::new: {n} vessels for a topology of {}",
            topology.vessels()
        );
        let scratch = topology
            .junctions()
            .iter()
            .map(|ends| JunctionScratch::new(ends.len()))
            .collect();
        let solutions = vec![JunctionSolution::default(); topology.junctions().len()];
        let elements = topology.junctions().iter().map(|_| None).collect();
        let laws = topology.junctions().iter().map(|_| None).collect();
        let mut s = Self {
            elements,
            steady_elements: false,
            traces: vec![[State::zeros(); 2]; n],
            supplied: vec![[None; 2]; n],
            speeds: vec![T::zero(); n],
            everyone: vec![true; n],
            vessels,
            topology,
            coupling,
            laws,
            steady: Vec::new(),
            integrals: Vec::new(),
            scratch,
            solutions,
            worst: JunctionSolution::default(),
        };
        s.lay_out();
        s
    }

    /// Places every vessel's steady block and integrals (see the
    /// [module docs](self)).
    fn lay_out(&mut self) {
        let n = self.vessels.len();
        self.steady.clear();
        self.integrals.clear();
        let mut next = 0;
        for v in &self.vessels {
            self.steady.push(next);
            next += v.steady_len();
        }
        self.steady.push(next);
        for e in self.elements.iter_mut().flatten() {
            e.state = e.is_inertial().then(|| {
                next += 1;
                next - 1
            });
        }
        for v in &self.vessels {
            self.integrals.push(next);
            next += v.len() - v.steady_len();
        }
        self.integrals.push(next);
        debug_assert_eq!(self.steady.len(), n + 1);
    }

    /// Replaces the condition at a boundary end of vessel `i` (see
    /// [`DgSemidiscretization::replace_end`]): returns the network's new
    /// state vector (everything else carried over from `u`) and the
    /// condition replaced. An end in a junction cannot be replaced.
    pub fn replace_end(
        &mut self,
        i: usize,
        side: Side,
        end: BoxedEnd<T, M>,
        t: T,
        u: &[T],
    ) -> Result<(Vec<T>, BoxedEnd<T, M>), crate::error::Error> {
        let at = crate::network::topology::VesselEnd { vessel: i, side };
        if i >= self.vessels.len() || self.topology.role(at) != EndRole::Boundary {
            return Err(crate::error::Error::Configuration(format!(
                "the {} of vessel {i} is not a boundary of the network",
                side.name()
            )));
        }
        let states: Vec<Vec<T>> = (0..self.vessels.len())
            .map(|k| self.vessel_state(k, u))
            .collect();
        let flows: Vec<Option<T>> = self
            .elements
            .iter()
            .map(|e| e.as_ref().and_then(|e| e.state).map(|k| u[k]))
            .collect();
        let (new_state, previous) = self.vessels[i].replace_end(side, end, t, &states[i])?;
        self.lay_out();
        let mut v = vec![T::zero(); self.len()];
        for (k, state) in states.iter().enumerate() {
            let state = if k == i { &new_state } else { state };
            self.set_vessel_state(k, state, &mut v);
        }
        for (e, q) in self.elements.iter().zip(flows) {
            if let (Some(k), Some(q)) = (e.as_ref().and_then(|e| e.state), q) {
                v[k] = q;
            }
        }
        Ok((v, previous))
    }

    /// The vessels' semi-discretisations.
    pub fn vessels(&self) -> &[DgSemidiscretization<T, M, F, S>] {
        &self.vessels
    }

    /// The vessels' semi-discretisations, mutably.
    pub fn vessels_mut(&mut self) -> &mut [DgSemidiscretization<T, M, F, S>] {
        &mut self.vessels
    }

    /// The topology.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// The junction settings.
    pub fn coupling(&self) -> &JunctionCoupling {
        &self.coupling
    }

    /// The junction settings, mutably.
    pub fn coupling_mut(&mut self) -> &mut JunctionCoupling {
        &mut self.coupling
    }

    /// Puts the two-port element `port` at junction `j`, which must join
    /// exactly two ends: the flow leaves the junction's first end and enters
    /// its second. An inertial element adds its flow to the state vector, so
    /// this is done before any state vector is made (by
    /// [`crate::solver::network::NetworkBuilder::join_through`]). Fails if
    /// the element's inertance is negative or not finite, or if it was built
    /// for another blood density than its ends' vessels.
    pub(crate) fn set_element(
        &mut self,
        j: usize,
        port: Box<dyn TwoPort<T>>,
    ) -> Result<(), crate::error::Error> {
        let ends = self.topology.junctions().get(j).ok_or_else(|| {
            crate::error::Error::Configuration(format!(
                "there is no junction {j} for the {} element",
                port.name()
            ))
        })?;
        if ends.len() != 2 {
            return Err(crate::error::Error::Configuration(format!(
                "the {} element joins two ends, but junction {j} has {}",
                port.name(),
                ends.len()
            )));
        }
        let l = port.inertance();
        if !(l.is_finite() && l >= T::zero()) {
            return Err(crate::error::ParameterError::new(
                "inertance",
                l.as_f64(),
                "a finite, non-negative inertance",
            )
            .into());
        }
        if let Some(rho) = port.density() {
            for e in ends {
                let own = self.vessels[e.vessel].operator().law().density();
                if ((rho - own) / own).abs() > T::of(1e-12) {
                    return Err(crate::error::Error::Configuration(format!(
                        "the {} element was built for density {rho} but vessel {}'s blood has \
                         {own}: build it from the vessels' fluid",
                        port.name(),
                        e.vessel
                    )));
                }
            }
        }
        self.elements[j] = Some(Element::new(port));
        self.lay_out();
        Ok(())
    }

    /// Junction `j` keeps `law`'s pressure equal at its ends instead of the
    /// coupling's continuity (by
    /// [`crate::solver::network::NetworkBuilder::join_with`]).
    pub(crate) fn set_junction_pressure(
        &mut self,
        j: usize,
        law: std::sync::Arc<dyn JunctionPressure<T>>,
    ) {
        self.laws[j] = Some(law);
    }

    /// The two-port element at junction `j`, if it has one.
    pub fn element(&self, j: usize) -> Option<&Element<T>> {
        self.elements.get(j).and_then(|e| e.as_ref())
    }

    /// Puts the inertial elements in steady mode (for a steady solve: the
    /// ends take the quasi-steady flow, which the element's flow follows;
    /// the same steady state) or back.
    pub(crate) fn set_steady_elements(&mut self, steady: bool) {
        self.steady_elements = steady;
    }

    /// The flow through junction `j`'s element in the state `u`:
    /// an inertial element's unknown, or the quasi-steady flow solved from
    /// the ends' traces (the last solve's flow if that fails); `None` without
    /// an element.
    pub fn element_flow(&self, j: usize, u: &[T]) -> Option<T> {
        let e = self.elements.get(j)?.as_ref()?;
        if let Some(k) = e.state {
            return Some(u[k]);
        }
        let ends = &self.topology.junctions()[j];
        let end = |k: usize| {
            let at = ends[k];
            let trace = self.vessels[at.vessel]
                .operator()
                .end_trace(at.side, &u[self.steady_range(at.vessel)]);
            junction_end(&self.vessels, at, trace)
        };
        Some(
            e.quasi_steady_flow(&end, &self.coupling, e.flow())
                .map_or(e.flow(), |solved| solved.flow),
        )
    }

    /// Whether an element's flow is an unknown of the state vector.
    pub fn has_inertial_elements(&self) -> bool {
        self.elements.iter().flatten().any(|e| e.is_inertial())
    }

    /// Sets each inertial element's flow in `u` to the flow out of its
    /// first end's trace (a start consistent with the vessels' states).
    pub(crate) fn initialize_elements(&self, u: &mut [T]) {
        for (j, e) in self.elements.iter().enumerate() {
            if let Some(k) = e.as_ref().and_then(|e| e.state) {
                let from = self.topology.junctions()[j][0];
                let r = self.steady_range(from.vessel);
                let trace = self.vessels[from.vessel]
                    .operator()
                    .end_trace(from.side, &u[r]);
                u[k] = crate::network::junction::inflow_sign::<T>(from.side) * trace[1];
            }
        }
    }

    /// The range of vessel `i`'s steady unknowns in the state vector.
    pub fn steady_range(&self, i: usize) -> core::ops::Range<usize> {
        self.steady[i]..self.steady[i + 1]
    }

    /// The range of vessel `i`'s running integrals in the state vector.
    pub fn integral_range(&self, i: usize) -> core::ops::Range<usize> {
        self.integrals[i]..self.integrals[i + 1]
    }

    /// The index in the network's state vector of the auxiliary unknown
    /// `name` of vessel `i`'s end on `side` (see
    /// [`DgSemidiscretization::auxiliary_index`]).
    pub fn auxiliary_index(&self, i: usize, side: Side, name: &str) -> Option<usize> {
        let v = &self.vessels[i];
        let k = v.auxiliary_index(side, name)?;
        Some(if k < v.steady_len() {
            self.steady[i] + k
        } else {
            self.integrals[i] + k - v.steady_len()
        })
    }

    /// Vessel `i`'s own state vector (its steady part followed by its
    /// integrals, as [`DgSemidiscretization`] lays it out) from the
    /// network's state vector `u`.
    pub fn vessel_state(&self, i: usize, u: &[T]) -> Vec<T> {
        let mut v = u[self.steady_range(i)].to_vec();
        v.extend_from_slice(&u[self.integral_range(i)]);
        v
    }

    /// Writes vessel `i`'s own state vector `v` into the network's `u`.
    pub fn set_vessel_state(&self, i: usize, v: &[T], u: &mut [T]) {
        let n = self.vessels[i].steady_len();
        u[self.steady_range(i)].copy_from_slice(&v[..n]);
        u[self.integral_range(i)].copy_from_slice(&v[n..]);
    }

    /// The last solution of each junction (iterations and residuals of the
    /// last stage).
    pub fn junction_solutions(&self) -> &[JunctionSolution] {
        &self.solutions
    }

    /// The largest junction iterations and residuals since the last call of
    /// [`NetworkSemidiscretization::reset_junction_extremes`].
    pub fn junction_extremes(&self) -> JunctionSolution {
        self.worst
    }

    /// Forgets the extremes.
    pub fn reset_junction_extremes(&mut self) {
        self.worst = JunctionSolution::default();
    }

    /// Each vessel's stable time step for the CFL number, at the wave
    /// speeds of the last right-hand side.
    pub fn vessel_time_steps(&self, cfl: T) -> Vec<T> {
        (0..self.vessels.len())
            .map(|i| self.vessel_time_step(i, cfl))
            .collect()
    }

    /// Vessel `i`'s stable time step for the CFL number, at its wave speed
    /// of the last right-hand side.
    pub fn vessel_time_step(&self, i: usize, cfl: T) -> T {
        self.vessels[i].stable_time_step(cfl, self.speeds[i])
    }

    /// How much work the global time step costs over each vessel taking
    /// its own stable step, at the wave speeds of the last right-hand side:
    /// (Σ_i N_i / dt_min) / (Σ_i N_i / dt_i), with N_i vessel i's degrees
    /// of freedom and dt_i its stable step (1 when all vessels have the
    /// same step; the gain a multirate scheme could reach at most).
    pub fn global_step_work_ratio(&self, cfl: T) -> f64 {
        let steps = self.vessel_time_steps(cfl);
        let dt_min = steps.iter().fold(f64::INFINITY, |a, b| a.min(b.as_f64()));
        let (mut global, mut local) = (0.0, 0.0);
        for (v, dt) in self.vessels.iter().zip(&steps) {
            let n = v.operator().coefficients() as f64;
            global += n / dt_min;
            local += n / dt.as_f64();
        }
        global / local
    }

    /// Vessel `i`'s end traces in the state `u` and their rates of change
    /// for the rates `du` (of the whole network).
    pub fn end_traces_and_rates(
        &self,
        i: usize,
        u: &[T],
        du: &[T],
    ) -> ([State<T>; 2], [State<T>; 2]) {
        let r = self.steady_range(i);
        let op = self.vessels[i].operator();
        let traces = Side::BOTH.map(|side| op.end_trace(side, &u[r.clone()]));
        let rates = Side::BOTH.map(|side| op.end_trace_rate(side, &u[r.clone()], &du[r.clone()]));
        (traces, rates)
    }

    /// The right-hand side for the vessels marked `active` only (the rates
    /// of the others are zero): their traces come from `u`, the others'
    /// from `source`, and the junctions with an active end are solved from
    /// both. Returns the largest wave speed of the active vessels.
    pub(crate) fn rhs_active(
        &mut self,
        t: T,
        u: &[T],
        du: &mut [T],
        active: &[bool],
        source: &dyn TraceSource<T>,
    ) -> Result<T, NumericsError> {
        for (i, v) in self.vessels.iter_mut().enumerate() {
            self.traces[i] = if active[i] {
                let (l, r) = v
                    .traces(t, &u[self.steady[i]..self.steady[i + 1]])
                    .map_err(Self::in_domain(i))?;
                [l, r]
            } else {
                source.trace(i, t)
            };
        }
        let traces = std::mem::take(&mut self.traces);
        let result = (|| {
            for j in 0..self.topology.junctions().len() {
                if !self.topology.junctions()[j]
                    .iter()
                    .any(|e| active[e.vessel])
                {
                    continue;
                }
                self.solve_and_supply(j, t, &traces, u)?;
            }
            Ok(())
        })();
        self.traces = traces;
        result?;
        let n_steady = self.integrals[0];
        let (du_steady, du_integrals) = du.split_at_mut(n_steady);
        let mut speed = T::zero();
        for (i, v) in self.vessels.iter_mut().enumerate() {
            let (s0, s1) = (self.steady[i], self.steady[i + 1]);
            let (i0, i1) = (
                self.integrals[i] - n_steady,
                self.integrals[i + 1] - n_steady,
            );
            if !active[i] {
                du_steady[s0..s1].iter_mut().for_each(|x| *x = T::zero());
                du_integrals[i0..i1].iter_mut().for_each(|x| *x = T::zero());
                continue;
            }
            let [l, r] = &self.supplied[i];
            let [tl, tr] = self.traces[i];
            let s = v
                .finish(
                    t,
                    &u[s0..s1],
                    (tl, tr),
                    [l.as_ref(), r.as_ref()],
                    &mut du_steady[s0..s1],
                    &mut du_integrals[i0..i1],
                )
                .map_err(Self::in_domain(i))?;
            self.speeds[i] = s;
            speed = speed.max(s);
        }
        for (j, e) in self.elements.iter().enumerate() {
            if let Some((k, e)) = e.as_ref().and_then(|e| e.state.map(|k| (k, e))) {
                let solved = self.topology.junctions()[j]
                    .iter()
                    .any(|end| active[end.vessel]);
                du_steady[k] = if solved { e.rate() } else { T::zero() };
            }
        }
        Ok(speed)
    }

    fn in_domain(i: usize) -> impl Fn(NumericsError) -> NumericsError {
        move |e| NumericsError::InDomain {
            domain: i,
            source: Box::new(e),
        }
    }

    /// Solves junction `j` from `traces` (and, for an inertial element, its
    /// flow in `u`, or `flow` where given), leaving the states in its
    /// scratch.
    fn solve_junction(
        &mut self,
        j: usize,
        t: T,
        traces: &[[State<T>; 2]],
        u: &[T],
        flow: Option<T>,
    ) -> Result<JunctionSolution, NumericsError> {
        let ends = &self.topology.junctions()[j];
        let vessels = &self.vessels;
        let end = |k: usize| {
            let at = ends[k];
            junction_end(vessels, at, traces[at.vessel][at.side as usize])
        };
        let solved = match &mut self.elements[j] {
            Some(element) => {
                let q = flow.or_else(|| element.state.map(|k| u[k]));
                element
                    .solve(end, q, &self.coupling, self.steady_elements)
                    .map(|(states, sol)| {
                        self.scratch[j].states.copy_from_slice(&states);
                        sol
                    })
            }
            // the shipped continuity without a virtual call
            None => match &self.laws[j] {
                Some(law) => self.coupling.solve(law.as_ref(), end, &mut self.scratch[j]),
                None => self
                    .coupling
                    .solve(&self.coupling.continuity, end, &mut self.scratch[j]),
            },
        };
        let law = self.laws[j].as_ref().map(|l| l.name().to_owned());
        solved.map_err(|f| NumericsError::Junction {
            junction: j,
            t: t.as_f64(),
            iterations: f.iterations,
            residual: f.residual,
            reason: match law {
                Some(name) => format!("{} (the junction's own pressure law `{name}`)", f.reason),
                None => f.reason,
            },
        })
    }

    /// Solves junction `j` from `traces` and supplies its states to its ends.
    fn solve_and_supply(
        &mut self,
        j: usize,
        t: T,
        traces: &[[State<T>; 2]],
        u: &[T],
    ) -> Result<(), NumericsError> {
        let sol = self.solve_junction(j, t, traces, u, None)?;
        self.solutions[j] = sol;
        self.worst.iterations = self.worst.iterations.max(sol.iterations);
        self.worst.mass_residual = self.worst.mass_residual.max(sol.mass_residual);
        self.worst.pressure_residual = self.worst.pressure_residual.max(sol.pressure_residual);
        for (k, e) in self.topology.junctions()[j].iter().enumerate() {
            self.supplied[e.vessel][e.side as usize] = Some(EndState {
                exterior: self.scratch[j].states[k],
                flux: EndFlux::Physical,
            });
        }
        Ok(())
    }

    /// Junction `j` solved from `traces` (and the element's flow `flow`),
    /// warm-started from `areas`: its ends' lifted fluxes and its element's
    /// rate, one side of a central difference.
    fn perturbed(
        &mut self,
        j: usize,
        t: T,
        traces: &[[State<T>; 2]],
        u: &[T],
        flow: Option<T>,
        areas: &[T],
    ) -> Result<(Vec<State<T>>, T), NumericsError> {
        self.scratch[j].areas.copy_from_slice(areas);
        self.solve_junction(j, t, traces, u, flow)?;
        Ok((self.lifted_fluxes(j, traces), self.element_rate(j)))
    }

    /// The lifted end fluxes of junction `j`'s ends at the states of its
    /// last solve, with the interior traces `traces`.
    fn lifted_fluxes(&self, j: usize, traces: &[[State<T>; 2]]) -> Vec<State<T>> {
        self.topology.junctions()[j]
            .iter()
            .enumerate()
            .map(|(a, ea)| {
                let op = self.vessels[ea.vessel].operator();
                let interior = traces[ea.vessel][ea.side as usize];
                let state = EndState {
                    exterior: self.scratch[j].states[a],
                    flux: EndFlux::Physical,
                };
                let value = op.end_value(ea.side, &interior, &state);
                op.lifted_end_flux(ea.side, &interior, &value)
            })
            .collect()
    }

    /// The rate dq/dt of junction `j`'s inertial element at its last solve
    /// (0 without one).
    fn element_rate(&self, j: usize) -> T {
        self.elements[j]
            .as_ref()
            .filter(|e| e.state.is_some())
            .map_or(T::zero(), |e| e.rate())
    }

    /// Jacobian entries of the ends' coefficients: `dg[a]`, the derivative
    /// of end a's lifted flux by one unknown, spread over that unknown's
    /// `columns` (index, weight).
    fn push_end_rows(
        &self,
        ends: &[crate::network::topology::VesselEnd],
        dg: &[State<T>],
        columns: &[(usize, T)],
        out: &mut Vec<(usize, usize, T)>,
    ) {
        for (a, ea) in ends.iter().enumerate() {
            let opa = self.vessels[ea.vessel].operator();
            let ea_elem = opa.end_element(ea.side);
            for jm in 0..opa.reference_element().modes() {
                let w = opa.end_lift_weight(ea.side, jm);
                for v in 0..2 {
                    let row = self.steady[ea.vessel] + opa.coefficient_index(ea_elem, jm, v);
                    out.extend(
                        columns
                            .iter()
                            .map(|&(col, wc)| (row, col, dg[a][v] * w * wc)),
                    );
                }
            }
        }
    }
}

/// The central differences of the lifted fluxes and the element rate
/// between the `plus` and `minus` sides of a step `h`.
fn central<T: Real>(
    (plus, rate_plus): (Vec<State<T>>, T),
    (minus, rate_minus): (Vec<State<T>>, T),
    h: T,
) -> (Vec<State<T>>, T) {
    let dg = plus
        .iter()
        .zip(&minus)
        .map(|(p, m)| (p - m) / (h + h))
        .collect();
    (dg, (rate_plus - rate_minus) / (h + h))
}

/// What a junction sees of vessel end `at` whose interior trace is `interior`.
fn junction_end<'a, T, M, F, S>(
    vessels: &'a [DgSemidiscretization<T, M, F, S>],
    at: crate::network::topology::VesselEnd,
    interior: State<T>,
) -> JunctionEnd<'a, T, M>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    let op = vessels[at.vessel].operator();
    JunctionEnd {
        model: op.law(),
        point: op.end_point(at.side),
        side: at.side,
        interior,
    }
}

impl<T, M, F, S> SemiDiscretization<T> for NetworkSemidiscretization<T, M, F, S>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    fn len(&self) -> usize {
        self.integrals[self.vessels.len()]
    }

    fn rhs(&mut self, t: T, u: &[T], du: &mut [T]) -> Result<T, NumericsError> {
        let everyone = std::mem::take(&mut self.everyone);
        let result = self.rhs_active(t, u, du, &everyone, &NoTraces);
        self.everyone = everyone;
        result
    }

    /// The smallest of the vessels' stable steps, each at the wave speed
    /// its vessel had in the last right-hand side (`max_speed` is not
    /// needed).
    fn stable_time_step(&self, cfl: T, _max_speed: T) -> T {
        let dt = (0..self.vessels.len())
            .map(|i| self.vessel_time_step(i, cfl))
            .fold(T::infinity(), |a, b| a.min(b));
        // an inertial element relaxes like a stiff 0D end
        self.elements
            .iter()
            .flatten()
            .filter_map(|e| e.relaxation_time())
            .fold(dt, |dt, tau| dt.min(T::of(2.0) * cfl * tau))
    }
}

impl<T, M, F, S> SteadyProblem<T> for NetworkSemidiscretization<T, M, F, S>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    fn steady_len(&self) -> usize {
        self.integrals[0]
    }

    /// The largest of the vessels' residuals, each with its own wave speed,
    /// and of the inertial elements' (see [`Element::residual`]).
    fn residual_norm(&self, u: &[T], _speed: T, rate: &[T]) -> f64 {
        let vessels = (0..self.vessels.len())
            .map(|i| {
                let r = self.steady_range(i);
                self.vessels[i].residual_norm(&u[r.clone()], self.speeds[i], &rate[r])
            })
            .fold(0.0, f64::max);
        self.elements
            .iter()
            .flatten()
            .filter_map(|e| e.state.map(|k| e.residual(u[k], rate[k])))
            .fold(vessels, f64::max)
    }

    /// Each vessel's Jacobian without its coupled ends, then each junction's
    /// block: the lifted fluxes of all its ends differentiated by central
    /// differences in the traces of all its ends (each difference a junction
    /// solve warm-started from the base solution).
    fn jacobian_into(
        &mut self,
        t: T,
        u: &[T],
        out: &mut Vec<(usize, usize, T)>,
    ) -> Result<(), NumericsError> {
        out.clear();
        let mut block = Vec::new();
        for i in 0..self.vessels.len() {
            let skip = Side::BOTH.map(|side| {
                self.topology
                    .role(crate::network::topology::VesselEnd { vessel: i, side })
                    != EndRole::Boundary
            });
            let (s0, s1) = (self.steady[i], self.steady[i + 1]);
            self.vessels[i]
                .jacobian_without_ends(t, &u[s0..s1], skip, &mut block)
                .map_err(Self::in_domain(i))?;
            out.extend(block.iter().map(|&(r, c, v)| (r + s0, c + s0, v)));
        }
        for (i, v) in self.vessels.iter().enumerate() {
            let r = self.steady_range(i);
            let op = v.operator();
            self.traces[i] = Side::BOTH.map(|side| op.end_trace(side, &u[r.clone()]));
        }
        let base_traces = self.traces.clone();
        for j in 0..self.topology.junctions().len() {
            self.solve_junction(j, t, &base_traces, u, None)?;
            let base_areas = self.scratch[j].areas.clone();
            let ends = self.topology.junctions()[j].clone();
            let element_state = self.elements[j].as_ref().and_then(|e| e.state);
            let mut traces = base_traces.clone();
            for eb in ends.iter() {
                for c in 0..2 {
                    let u_b = base_traces[eb.vessel][eb.side as usize];
                    let h = difference_step(&u_b, c);
                    let mut at = |sign: T, this: &mut Self| {
                        traces[eb.vessel][eb.side as usize][c] = u_b[c] + sign * h;
                        this.perturbed(j, t, &traces, u, None, &base_areas)
                    };
                    let (dg, dr) = central(at(T::one(), self)?, at(-T::one(), self)?, h);
                    traces[eb.vessel][eb.side as usize] = u_b;
                    let opb = self.vessels[eb.vessel].operator();
                    let m = opb.reference_element().modes();
                    let eb_elem = opb.end_element(eb.side);
                    let mut columns: Vec<(usize, T)> = (0..m)
                        .map(|l| {
                            (
                                self.steady[eb.vessel] + opb.coefficient_index(eb_elem, l, c),
                                opb.end_trace_weight(eb.side, l),
                            )
                        })
                        .collect();
                    let own = &u[self.steady[eb.vessel]..self.steady[eb.vessel + 1]];
                    if let Some(v) = opb.end_trace_chain(eb.side, own) {
                        // the well-balanced trace moves with the element means
                        for mean in 0..2 {
                            let index = opb.coefficient_index(eb_elem, 0, mean);
                            columns.push((self.steady[eb.vessel] + index, v[(c, mean)]));
                        }
                    }
                    self.push_end_rows(&ends, &dg, &columns, out);
                    if let Some(k) = element_state {
                        out.extend(columns.iter().map(|&(col, w)| (k, col, dr * w)));
                    }
                }
            }
            // the element's own flow: its column
            if let Some(k) = element_state {
                let q = u[k];
                let h = self.elements[j]
                    .as_ref()
                    .map_or(T::one(), |e| e.flow_step());
                let (dg, dr) = central(
                    self.perturbed(j, t, &base_traces, u, Some(q + h), &base_areas)?,
                    self.perturbed(j, t, &base_traces, u, Some(q - h), &base_areas)?,
                    h,
                );
                self.push_end_rows(&ends, &dg, &[(k, T::one())], out);
                out.push((k, k, dr));
            }
            if self.elements[j].is_some() {
                // the element back at the base state (its flow is reported)
                self.solve_junction(j, t, &base_traces, u, None)?;
            }
            self.scratch[j].areas.copy_from_slice(&base_areas);
        }
        Ok(())
    }
}
