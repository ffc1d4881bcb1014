//! The one driver from Python: ``Simulation``, the base class of ``Solver``
//! (one vessel) and ``NetworkSolver``, holding either kind of the crate's
//! `Simulation` and the runs, probes and state that both have. The
//! subclasses keep what they differ in: how a vessel is named in a call
//! (a single vessel needs none) and how they are built.

use std::sync::Mutex;

use bloodflow1d::io::openbf::{OpenBfModel, OpenBfVesselModel};
use bloodflow1d::numerics::ends::Side;
use bloodflow1d::numerics::flux::{Hll, LocalLaxFriedrichs};
use bloodflow1d::prelude::{BalanceLaw, PeriodicCriterion, SteadyCriterion};
use bloodflow1d::radial::{RadialField as RsField, ReconstructionMethod};
use bloodflow1d::solver::Solver as RsSolver;
use bloodflow1d::solver::TimeSeries;
use bloodflow1d::solver::network::NetworkSolver as RsNetwork;
use bloodflow1d::{Error, ParameterError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::boundary::{EndSpec, ErrorSlot, take_callback_error};
use crate::errors::{configuration, to_py};
use crate::observe::PyObserver;
use crate::solver::{
    PyModel, RadialField, newton, newton_report, periodic, run_report, sample_dict, samples_table,
};
use crate::table::Table;

/// A built simulation of any kind.
pub enum SimInner {
    /// One vessel, local Lax–Friedrichs flux.
    Llf(Box<RsSolver<f64, PyModel, LocalLaxFriedrichs>>),
    /// One vessel, HLL flux.
    Hll(Box<RsSolver<f64, PyModel, Hll>>),
    /// A network built from Python.
    Built(Box<RsNetwork<f64, PyModel>>),
    /// A network read from an openBF file (the file kept for its warnings
    /// and its mean inflow).
    OpenBf(Box<RsNetwork<f64, OpenBfVesselModel>>, Box<OpenBfModel>),
}

/// Runs `$body` with `$s` bound to the simulation, whatever its kind.
macro_rules! each_sim {
    ($inner:expr, $s:ident => $body:expr) => {
        match $inner {
            SimInner::Llf($s) => $body,
            SimInner::Hll($s) => $body,
            SimInner::Built($s) => $body,
            SimInner::OpenBf($s, _) => $body,
        }
    };
}
pub(crate) use each_sim;

/// The runs, probes and state that one vessel and a network share (the
/// base class of ``Solver`` and ``NetworkSolver``).
///
/// The GIL is released while it computes; a Python callable among its
/// waveforms takes it back for each call. An error raises the exception of
/// its kind (``NonPhysicalStateError`` with ``t``, ``z``, ``area``,
/// ``flow``...); an exception raised by a callable is raised as it was.
#[pyclass(subclass, module = "bloodflow1d")]
pub struct Simulation {
    inner: Mutex<SimInner>,
    slots: Mutex<Vec<ErrorSlot>>,
}

impl Simulation {
    /// A simulation of `inner`, whose Python callables report into `slots`.
    pub fn new(inner: SimInner, slots: Vec<ErrorSlot>) -> Self {
        Self {
            inner: Mutex::new(inner),
            slots: Mutex::new(slots),
        }
    }

    /// The result, with a callable's exception first.
    pub fn settle<T>(slots: &[ErrorSlot], r: Result<T, Error>) -> PyResult<T> {
        if let Some(e) = take_callback_error(slots) {
            return Err(e);
        }
        r.map_err(to_py)
    }

    /// Runs `f` on the simulation without the GIL.
    pub fn with<R: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut SimInner) -> Result<R, Error> + Send,
    ) -> PyResult<R> {
        let r = py.detach(|| {
            let mut inner = crate::errors::acquire(&self.inner)?;
            f(&mut inner)
        });
        let slots = self
            .slots
            .lock()
            .map_err(|_| configuration("the solver was poisoned by a panic"))?;
        Self::settle(&slots, r)
    }

    /// Keeps the slots of callables added after the build.
    fn keep_slots(&self, more: Vec<ErrorSlot>) -> PyResult<()> {
        self.slots
            .lock()
            .map_err(|_| configuration("the solver was poisoned by a panic"))?
            .extend(more);
        Ok(())
    }

    /// The index of a vessel given by index or name.
    pub fn vessel_index(&self, vessel: &Bound<'_, PyAny>) -> PyResult<usize> {
        let inner = crate::errors::acquire(&self.inner).map_err(to_py)?;
        let names = each_sim!(&*inner, s => s.vessel_names().to_vec());
        if let Ok(i) = vessel.extract::<usize>() {
            if i < names.len() {
                return Ok(i);
            }
            return Err(to_py(
                ParameterError::new("vessel", i as f64, "a vessel index of the network").into(),
            ));
        }
        let name: String = vessel.extract()?;
        names.iter().position(|n| *n == name).ok_or_else(|| {
            configuration(format!(
                "no vessel `{name}` in the network (have {})",
                names.join(", ")
            ))
        })
    }

    /// What the lenient openBF reader went past, if the simulation is an
    /// openBF model's.
    pub fn openbf_warnings(&self) -> PyResult<Vec<String>> {
        let inner = crate::errors::acquire(&self.inner).map_err(to_py)?;
        Ok(match &*inner {
            SimInner::OpenBf(_, file) => file.warnings.iter().map(|w| w.to_string()).collect(),
            _ => Vec::new(),
        })
    }

    /// The state of vessel `i` at z, as a dict.
    pub fn evaluate_in<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        z: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = self.with(py, |s| each_sim!(s, s => s.vessel(i)?.evaluate(z)))?;
        sample_dict(py, &s)
    }

    /// `n` samples of vessel `i` as a Table.
    pub fn sample_in(&self, py: Python<'_>, i: usize, n: usize) -> PyResult<Table> {
        let s = self.with(py, |s| each_sim!(s, s => s.vessel(i)?.sample(n)))?;
        Ok(samples_table(py, &s))
    }

    /// Samples of vessel `i` at the positions `z` as a Table.
    pub fn sample_at_in(&self, py: Python<'_>, i: usize, z: Vec<f64>) -> PyResult<Table> {
        let s = self.with(py, |s| {
            each_sim!(s, s => {
                let v = s.vessel(i)?;
                z.iter().map(|&z| v.evaluate(z)).collect::<Result<Vec<_>, _>>()
            })
        })?;
        Ok(samples_table(py, &s))
    }

    /// Vessel `i`'s volume.
    pub fn volume_in(&self, py: Python<'_>, i: usize) -> PyResult<f64> {
        self.with(py, |s| each_sim!(s, s => Ok(s.vessel(i)?.volume())))
    }

    /// A probe in vessel `i`; returns its index.
    pub fn add_probe_in(
        &self,
        py: Python<'_>,
        i: usize,
        name: String,
        z: f64,
        every: usize,
    ) -> PyResult<usize> {
        self.with(py, |s| {
            each_sim!(s, s => {
                unique_probe(s.probes(), &name)?;
                s.add_vessel_probe(i, name, z, every)
            })
        })
    }

    /// The auxiliary unknown `name` of vessel `i`'s end `side`.
    pub fn auxiliary_in(
        &self,
        py: Python<'_>,
        i: usize,
        side: &str,
        name: &str,
    ) -> PyResult<Option<f64>> {
        let side = parse_side(side)?;
        self.with(
            py,
            |s| each_sim!(s, s => Ok(s.vessel(i)?.auxiliary(side, name))),
        )
    }

    /// Replaces the condition at vessel `i`'s end `side`.
    pub fn set_boundary_in(
        &self,
        py: Python<'_>,
        i: usize,
        side: Side,
        end: &EndSpec,
    ) -> PyResult<()> {
        let mut new_slots = Vec::new();
        let slots = &mut new_slots;
        let r = self.with(
            py,
            move |s| each_sim!(s, s => s.set_boundary(i, side, end.boxed(slots)).map(drop)),
        );
        // the new end's callables report into these from now on (kept only
        // if the end was installed)
        if let Some(e) = take_callback_error(&new_slots) {
            return Err(e);
        }
        r?;
        self.keep_slots(new_slots)
    }

    /// The radial field of vessel `i` (see ``Solver.radial_field``).
    pub fn radial_field_in(
        &self,
        py: Python<'_>,
        i: usize,
        nz: usize,
        nr: usize,
        reconstruction: &str,
        z: Option<Vec<f64>>,
    ) -> PyResult<RadialField> {
        let method: ReconstructionMethod = reconstruction.parse().map_err(to_py)?;
        let (field, gaps) = self.with(py, |s| {
            each_sim!(s, s => {
                let view = s.vessel(i)?;
                let length = view.model().length();
                let vessel = view.model().vessel().ok_or_else(|| {
                    Error::Configuration(format!(
                        "the model of vessel `{}` has no velocity profile to reconstruct",
                        view.name()
                    ))
                })?;
                let (closure, nu) = (vessel.closure, vessel.fluid.kinematic_viscosity());
                let z = match &z {
                    Some(z) => z.clone(),
                    // the last section exactly at L (k L/(nz - 1) may round past it)
                    None if nz >= 2 => (0..nz)
                        .map(|k| if k == nz - 1 { length } else { length * k as f64 / (nz - 1) as f64 })
                        .collect(),
                    None => {
                        return Err(ParameterError::new("nz", nz as f64, "at least 2 sections").into());
                    }
                };
                let pressure = z
                    .iter()
                    .map(|&z| view.evaluate(z).map(|e| e.pressure))
                    .collect::<Result<Vec<_>, _>>()?;
                let sections = s.vessel_sections(i, &z)?;
                let recon = method.reconstruction(closure, nu, length)?;
                RsField::from_sections_skipping_resonances(&recon, &sections, &pressure, nr)
            })
        })?;
        Ok(RadialField::new(
            field,
            gaps.into_iter().map(|e| e.to_string()).collect(),
        ))
    }
}

#[pymethods]
impl Simulation {
    /// The current time.
    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(each_sim!(s, s => s.time())))
    }

    /// Steps taken.
    #[getter]
    fn steps(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |s| Ok(each_sim!(s, s => s.steps())))
    }

    /// The last time step.
    #[getter]
    fn last_time_step(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(each_sim!(s, s => s.last_time_step())))
    }

    /// Degrees of freedom of all vessels (2 per basis function per
    /// element).
    #[getter]
    fn degrees_of_freedom(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |s| Ok(each_sim!(s, s => s.degrees_of_freedom())))
    }

    /// The vessels' names, by index (a single vessel is ``vessel``).
    #[getter]
    fn vessel_names(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.with(py, |s| Ok(each_sim!(s, s => s.vessel_names().to_vec())))
    }

    /// Advances to time t (explicit steps); returns the run's report.
    /// ``progress`` prints a line every 5 s; Ctrl-C stops the run (the
    /// solver keeps its last step) and raises KeyboardInterrupt.
    #[pyo3(signature = (t, progress = false))]
    fn advance_to<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        progress: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut obs = PyObserver::new(progress, "advance_to");
        let r = self.with(py, |s| each_sim!(s, s => s.advance_to_with(t, &mut obs)));
        run_report(py, &obs.result(r)?)
    }

    /// Takes n explicit steps.
    fn advance_steps<'py>(&self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyDict>> {
        let r = self.with(py, |s| each_sim!(s, s => s.advance_steps(n)))?;
        run_report(py, &r)
    }

    /// The steady state by Newton's method with pseudo-transient
    /// continuation (tolerance: relative residual per unit time, default
    /// 1e-10, or the round-off floor if larger; a network's junctions are
    /// solved inside the residual); returns Newton's report.
    #[pyo3(signature = (tolerance = None, max_iterations = None))]
    fn steady<'py>(
        &self,
        py: Python<'py>,
        tolerance: Option<f64>,
        max_iterations: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let newton = newton(tolerance, max_iterations).map_err(to_py)?;
        let r = self.with(py, |s| each_sim!(s, s => newton.solve(s)))?;
        newton_report(py, &r)
    }

    /// Explicit time marching until the relative change per unit time is
    /// below ``tolerance`` (default 1e-8); reaching the time ``max_time``
    /// (absolute, default 100 time units) first is an error.
    #[pyo3(signature = (tolerance = None, max_time = None, progress = false))]
    fn run_to_steady<'py>(
        &self,
        py: Python<'py>,
        tolerance: Option<f64>,
        max_time: Option<f64>,
        progress: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = SteadyCriterion::default();
        let c = SteadyCriterion::default()
            .tolerance(tolerance.unwrap_or(d.tolerance))
            .max_time(max_time.unwrap_or(d.max_time));
        let mut obs = PyObserver::new(progress, "run_to_steady");
        let r = self.with(py, |s| each_sim!(s, s => s.run_to_steady_with(c, &mut obs)));
        run_report(py, &obs.result(r)?)
    }

    /// Cardiac cycles until the ``measure`` is below ``tolerance`` at every
    /// probe (default 1 mmHg in Pa, 133.322: give it in your units).
    /// ``measure="distance"`` (the default) bounds the distance from the
    /// periodic state estimated from the last two RMS pressure changes
    /// between cycles (at least three cycles; unlike the change alone, it
    /// accounts for a slowly charging Windkessel's remaining charge);
    /// ``"change"`` the last change itself (openBF's test). The
    /// report has ``periodic_change`` and, from the third cycle,
    /// ``periodic_distance``. Without probes, every vessel's inlet, middle
    /// and outlet are probed; after the run the probes hold the last cycle.
    #[pyo3(signature = (tolerance = None, max_cycles = None, samples_per_cycle = None,
        period = None, progress = false, *, measure = "distance"))]
    #[allow(clippy::too_many_arguments)]
    fn run_periodic<'py>(
        &self,
        py: Python<'py>,
        tolerance: Option<f64>,
        max_cycles: Option<usize>,
        samples_per_cycle: Option<usize>,
        period: Option<f64>,
        progress: bool,
        measure: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let c: PeriodicCriterion<f64> =
            periodic(tolerance, max_cycles, samples_per_cycle, period, measure)?;
        let mut obs = PyObserver::new(progress, "run_periodic");
        let r = self.with(py, |s| each_sim!(s, s => s.run_periodic_with(c, &mut obs)));
        run_report(py, &obs.result(r)?)
    }

    /// Probes at every vessel's inlet, middle and outlet: named ``inlet``,
    /// ``mid``, ``outlet`` for one vessel, ``<vessel>/inlet`` and so on in
    /// a network.
    #[pyo3(signature = (every = 1))]
    fn add_standard_probes(&self, py: Python<'_>, every: usize) -> PyResult<()> {
        self.with(py, |s| each_sim!(s, s => s.add_standard_probes(every)))
    }

    /// Forgets what the probes recorded (they keep recording).
    fn clear_probes(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |s| {
            each_sim!(s, s => s.clear_probes());
            Ok(())
        })
    }

    /// The probes' records: a dict of name -> Table (t, pressure, flow,
    /// area, velocity).
    fn probes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let series = self.with(py, |s| Ok(each_sim!(s, s => s.probes().to_vec())))?;
        probes_dict(py, &series)
    }

    /// The whole state vector (every vessel's DG modes, then auxiliary
    /// unknowns and integrals), a numpy array.
    fn state_vector<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let v = self.with(py, |s| Ok(each_sim!(s, s => s.state_vector().to_vec())))?;
        Ok(numpy::PyArray1::from_vec(py, v))
    }

    /// Replaces the state (same length as ``state_vector()``).
    fn set_state_vector(&self, py: Python<'_>, u: Vec<f64>) -> PyResult<()> {
        self.with(py, |s| each_sim!(s, s => s.set_state_vector(&u)))
    }
}

/// "inlet" or "outlet" as a side.
pub fn parse_side(name: &str) -> PyResult<Side> {
    match name {
        "inlet" | "left" => Ok(Side::Left),
        "outlet" | "right" => Ok(Side::Right),
        other => Err(configuration(format!(
            "unknown end `{other}` (expected inlet or outlet)"
        ))),
    }
}

/// A probe's name must not be taken (the records are a dict by name).
pub fn unique_probe(probes: &[TimeSeries<f64>], name: &str) -> Result<(), Error> {
    if probes.iter().any(|p| p.probe.name == name) {
        return Err(Error::Configuration(format!(
            "a probe named `{name}` exists already (names key the probes' records)"
        )));
    }
    Ok(())
}

/// Probe records as a dict of name -> Table.
pub fn probes_dict<'py>(
    py: Python<'py>,
    series: &[TimeSeries<f64>],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for s in series {
        let t = Table::new(
            py,
            vec![
                ("t", s.t.clone()),
                ("pressure", s.pressure.clone()),
                ("flow", s.flow.clone()),
                ("area", s.area.clone()),
                ("velocity", s.velocity.clone()),
            ],
        );
        d.set_item(&s.probe.name, Py::new(py, t)?)?;
    }
    Ok(d)
}
