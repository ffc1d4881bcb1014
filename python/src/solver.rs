//! A vessel's solver: its specification (data, cheap to copy, the input of
//! sweeps) and the built solver with its runs.

use bloodflow1d::Error;
use bloodflow1d::numerics::flux::Hll;
use bloodflow1d::numerics::newton::{NewtonReport, SteadySolver};
use bloodflow1d::numerics::time::ShuOsherTableau;
use bloodflow1d::numerics::well_balanced::Scheme;
use bloodflow1d::physics::any_model::ModelKind;
use bloodflow1d::physics::loss::{AnyLoss, WithLoss};
use bloodflow1d::physics::vessel_model::VesselModel;
use bloodflow1d::prelude::{
    InitialCondition, PeriodicCriterion, RunReport, Sample, Side, SolverBuilder, State,
};
use bloodflow1d::radial::RadialField as RsField;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::boundary::{Boundary, ErrorSlot};
use crate::errors::{IntoPy, configuration};
use crate::loss::Loss;
use crate::physics::{PyVesselType, Vessel};
use crate::simulation::{SimInner, Simulation, each_sim};
use crate::table::Table;

/// The model type behind every Python solver.
pub type PyModel = VesselModel<f64>;

/// The numerical flux, chosen at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flux {
    Llf,
    Hll,
}

/// The time stepper of a name (``ssp-rk3``, ``ssp-rk2``, ``rk4``,
/// ``forward-euler``).
pub fn tableau(name: &str) -> PyResult<ShuOsherTableau<f64>> {
    name.parse().py()
}

/// The initial state of a run: ``Initial.rest()`` (A = A0, Q = 0; the
/// default), ``Initial.rest_at(p)``, ``Initial.uniform_flow(q)`` or
/// ``Initial.function(f)`` with ``f(z) -> (A, Q)``.
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct Initial {
    kind: InitialKind,
}

#[derive(Clone)]
enum InitialKind {
    Rest,
    RestAt(f64),
    UniformFlow(f64),
    Function(std::sync::Arc<Py<PyAny>>),
}

#[pymethods]
impl Initial {
    /// A = A0(z), Q = 0.
    #[staticmethod]
    fn rest() -> Self {
        Self {
            kind: InitialKind::Rest,
        }
    }
    /// At rest at the pressure p everywhere.
    #[staticmethod]
    fn rest_at(pressure: f64) -> Self {
        Self {
            kind: InitialKind::RestAt(pressure),
        }
    }
    /// A = A0(z), Q = q.
    #[staticmethod]
    fn uniform_flow(flow: f64) -> Self {
        Self {
            kind: InitialKind::UniformFlow(flow),
        }
    }
    /// Any state f(z) -> (A, Q), projected onto the DG space when the solver
    /// is built.
    #[staticmethod]
    fn function(f: Py<PyAny>) -> Self {
        Self {
            kind: InitialKind::Function(std::sync::Arc::new(f)),
        }
    }
}

/// Everything a solver is built from: the vessel, the model and the
/// discretisation. Data only: cheap to copy, safe to send to other threads
/// (the input of ``sweep_steady``). ``build()`` makes the ``Solver``.
///
/// Defaults are the Rust builder's: P2 on 100 uniform elements, local
/// Lax-Friedrichs flux, SSP-RK3 at CFL 0.5, the plain scheme, at rest, no
/// stenosis loss (``loss=``, a ``Loss``).
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct SolverSpec {
    pub vessel: PyVesselType,
    pub model: ModelKind,
    elements: Option<usize>,
    nodes: Option<Vec<f64>>,
    pub degree: usize,
    quadrature_points: Option<usize>,
    cfl: Option<f64>,
    time_step: Option<f64>,
    stepper: ShuOsherTableau<f64>,
    flux: Flux,
    scheme: Scheme,
    inlet: Option<Boundary>,
    outlet: Option<Boundary>,
    initial: InitialKind,
    loss: Option<Loss>,
}

impl SolverSpec {
    /// The builder of one solver with the local Lax-Friedrichs flux (a
    /// Python initial function takes the GIL when the builder runs it);
    /// the slots of its Python callables are added to `slots`.
    pub fn builder(
        &self,
        slots: &mut Vec<ErrorSlot>,
    ) -> Result<SolverBuilder<f64, PyModel>, Error> {
        let loss = match &self.loss {
            Some(l) => l.on(&self.vessel)?,
            None => AnyLoss::None,
        };
        let model = WithLoss::new(self.model.build(self.vessel.clone()), loss)?;
        let mut b = SolverBuilder::new(model).degree(self.degree);
        if let Some(n) = self.elements {
            b = b.elements(n);
        }
        if let Some(nodes) = &self.nodes {
            b = b.nodes(nodes.clone());
        }
        if let Some(q) = self.quadrature_points {
            b = b.quadrature_points(q);
        }
        if let Some(c) = self.cfl {
            b = b.cfl(c);
        }
        if let Some(dt) = self.time_step {
            b = b.fixed_time_step(dt);
        }
        // a run setting only where given (a network refuses a vessel's)
        if self.time_settings().contains(&"time_stepper") {
            b = b.time_stepper(self.stepper.clone());
        }
        b = b.scheme(self.scheme);
        if let Some(i) = &self.inlet {
            b = b.inlet(i.spec.boxed::<PyModel>(slots));
        }
        if let Some(o) = &self.outlet {
            b = b.outlet(o.spec.boxed::<PyModel>(slots));
        }
        Ok(match &self.initial {
            InitialKind::Rest => b,
            InitialKind::RestAt(p) => b.initial_condition(InitialCondition::RestAt(*p)),
            InitialKind::UniformFlow(q) => b.initial_condition(InitialCondition::UniformFlow(*q)),
            InitialKind::Function(f) => {
                let f = f.clone();
                let slot: ErrorSlot = Default::default();
                slots.push(slot.clone());
                b.initial_state(move |z| {
                    Python::attach(|py| {
                        match f.call1(py, (z,)).and_then(|v| v.extract::<(f64, f64)>(py)) {
                            Ok((a, q)) => State::new(a, q),
                            Err(e) => {
                                if let Ok(mut s) = slot.lock() {
                                    s.get_or_insert(e);
                                }
                                // NaN is refused by the builder with the position
                                State::new(f64::NAN, f64::NAN)
                            }
                        }
                    })
                })
            }
        })
    }

    /// The time settings given (a network refuses them on its vessels:
    /// its time step and stepper are its own).
    pub fn time_settings(&self) -> Vec<&'static str> {
        let mut given = Vec::new();
        if self.cfl.is_some() {
            given.push("cfl");
        }
        if self.time_step.is_some() {
            given.push("time_step");
        }
        if self.stepper.name != ShuOsherTableau::<f64>::from(bloodflow1d::prelude::SspRk3).name {
            given.push("time_stepper");
        }
        given
    }

    /// Whether the flux is the local Lax-Friedrichs one (networks need it).
    pub fn is_llf(&self) -> bool {
        self.flux == Flux::Llf
    }

    /// Builds one solver; the slots of its Python callables are added to
    /// `slots`.
    pub fn build_inner(&self, slots: &mut Vec<ErrorSlot>) -> Result<SimInner, Error> {
        let b = self.builder(slots)?;
        Ok(match self.flux {
            Flux::Llf => SimInner::Llf(Box::new(b.build()?)),
            Flux::Hll => SimInner::Hll(Box::new(b.numerical_flux(Hll).build()?)),
        })
    }
}

#[pymethods]
impl SolverSpec {
    #[new]
    #[pyo3(signature = (
        vessel, *, model = "extended", elements = None, nodes = None, degree = 2,
        quadrature_points = None, cfl = None, time_step = None, time_stepper = "ssp-rk3",
        flux = "llf", scheme = "plain", inlet = None, outlet = None, initial = None, loss = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        vessel: Vessel,
        model: &str,
        elements: Option<usize>,
        nodes: Option<Vec<f64>>,
        degree: usize,
        quadrature_points: Option<usize>,
        cfl: Option<f64>,
        time_step: Option<f64>,
        time_stepper: &str,
        flux: &str,
        scheme: &str,
        inlet: Option<Boundary>,
        outlet: Option<Boundary>,
        initial: Option<Initial>,
        loss: Option<Loss>,
    ) -> PyResult<Self> {
        if elements.is_some() && nodes.is_some() {
            return Err(configuration(
                "give either elements (a uniform mesh) or nodes, not both",
            ));
        }
        if cfl.is_some() && time_step.is_some() {
            return Err(configuration(
                "give either cfl (a stable step from the wave speeds) or time_step (fixed), not both",
            ));
        }
        let flux = match flux {
            "llf" | "local-lax-friedrichs" => Flux::Llf,
            "hll" => Flux::Hll,
            other => {
                return Err(configuration(format!(
                    "unknown numerical flux `{other}` (expected one of: llf, hll)"
                )));
            }
        };
        Ok(Self {
            vessel: vessel.inner,
            model: model.parse().py()?,
            elements,
            nodes,
            degree,
            quadrature_points,
            cfl,
            time_step,
            stepper: tableau(time_stepper)?,
            flux,
            scheme: scheme.parse().py()?,
            inlet,
            outlet,
            initial: initial.map_or(InitialKind::Rest, |i| i.kind),
            loss,
        })
    }

    /// Builds the solver (validates every setting).
    fn build(&self, py: Python<'_>) -> PyResult<Py<Solver>> {
        Solver::create(py, self.clone())
    }

    /// The model's name.
    #[getter]
    fn model(&self) -> &'static str {
        self.model.name()
    }

    /// The vessel's length L.
    #[getter]
    fn length(&self) -> f64 {
        bloodflow1d::physics::geometry::Geometry::length(&self.vessel.geometry)
    }

    /// The polynomial degree.
    #[getter]
    fn degree(&self) -> usize {
        self.degree
    }

    /// The stenosis loss (``None`` without one).
    #[getter]
    fn loss(&self) -> Option<Loss> {
        self.loss.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "SolverSpec(model={}, degree={}, elements={:?}, flux={:?}, time_stepper={}, scheme={}, \
             loss={})",
            self.model.name(),
            self.degree,
            self.elements,
            self.flux,
            self.stepper.name,
            self.scheme.name(),
            self.loss.as_ref().map_or("None".into(), |l| l.__repr__())
        )
    }
}

/// A run's report as a dict: t, steps, wall_s, stop, and (where they apply)
/// residual, cycles, periodic_change, periodic_distance.
pub fn run_report<'py>(py: Python<'py>, r: &RunReport<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", r.t)?;
    d.set_item("steps", r.steps)?;
    d.set_item("wall_s", r.wall.as_secs_f64())?;
    d.set_item("stop", r.stop.name())?;
    d.set_item("residual", r.residual)?;
    d.set_item("cycles", r.cycles)?;
    d.set_item("periodic_change", r.periodic_change)?;
    d.set_item("periodic_distance", r.periodic_distance)?;
    Ok(d)
}

/// Newton's report as a dict: iterations, residual, target, tolerance,
/// floor, history, wall_s.
pub fn newton_report<'py>(py: Python<'py>, r: &NewtonReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("iterations", r.iterations)?;
    d.set_item("residual", r.residual)?;
    d.set_item("target", r.target)?;
    d.set_item("tolerance", r.tolerance)?;
    d.set_item("floor", r.floor)?;
    d.set_item("history", r.history.clone())?;
    d.set_item("wall_s", r.wall.as_secs_f64())?;
    Ok(d)
}

/// Samples as a table: z, area, flow, velocity, pressure.
pub fn samples_table(py: Python<'_>, s: &[Sample<f64>]) -> Table {
    Table::new(
        py,
        vec![
            ("z", s.iter().map(|s| s.z).collect()),
            ("area", s.iter().map(|s| s.area).collect()),
            ("flow", s.iter().map(|s| s.flow).collect()),
            ("velocity", s.iter().map(|s| s.velocity).collect()),
            ("pressure", s.iter().map(|s| s.pressure).collect()),
        ],
    )
}

/// One sample as a dict.
pub fn sample_dict<'py>(py: Python<'py>, s: &Sample<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("z", s.z)?;
    d.set_item("area", s.area)?;
    d.set_item("flow", s.flow)?;
    d.set_item("velocity", s.velocity)?;
    d.set_item("pressure", s.pressure)?;
    Ok(d)
}

/// Newton's settings from the Python arguments (the Rust defaults where
/// absent).
pub fn newton(
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
) -> Result<SteadySolver, Error> {
    let mut s = match tolerance {
        Some(t) => SteadySolver::with_tolerance(t)?,
        None => SteadySolver::default(),
    };
    if let Some(m) = max_iterations {
        s.max_iterations = m;
    }
    s.validate()?;
    Ok(s)
}

/// The periodic criterion from the Python arguments (the Rust defaults where
/// absent: the inlet's period, 1 mmHg in Pa, 30 cycles, 100 samples);
/// `measure` is `distance` (the default) or `change`.
pub fn periodic(
    tolerance: Option<f64>,
    max_cycles: Option<usize>,
    samples_per_cycle: Option<usize>,
    period: Option<f64>,
    measure: &str,
) -> PyResult<PeriodicCriterion<f64>> {
    let mut c = PeriodicCriterion::default().measure(measure.parse().py()?);
    if let Some(t) = tolerance {
        c.tolerance = t;
    }
    if let Some(m) = max_cycles {
        c.max_cycles = m;
    }
    if let Some(s) = samples_per_cycle {
        c.samples_per_cycle = s;
    }
    c.period = period;
    Ok(c)
}

/// A vessel's solver: runs (transient, steady, periodic; from
/// ``Simulation``), samples, probes and the radial field.
#[pyclass(extends = Simulation, module = "bloodflow1d")]
pub struct Solver {
    pub spec: SolverSpec,
}

impl Solver {
    /// Builds from a specification.
    pub fn create(py: Python<'_>, spec: SolverSpec) -> PyResult<Py<Self>> {
        let init = Self::initializer(py, spec)?;
        Py::new(py, init)
    }

    fn initializer(py: Python<'_>, spec: SolverSpec) -> PyResult<PyClassInitializer<Self>> {
        let mut slots = Vec::new();
        let inner = py.detach(|| spec.build_inner(&mut slots));
        let inner = Simulation::settle(&slots, inner)?;
        Ok(PyClassInitializer::from(Simulation::new(inner, slots)).add_subclass(Self { spec }))
    }
}

#[pymethods]
impl Solver {
    /// Builds a solver: the same arguments as ``SolverSpec`` (which checks
    /// them), then ``SolverSpec.build()``.
    #[new]
    #[pyo3(
        signature = (*args, **kwargs),
        text_signature = "(vessel, *, model='extended', elements=None, nodes=None, degree=2, quadrature_points=None, cfl=None, time_step=None, time_stepper='ssp-rk3', flux='llf', scheme='plain', inlet=None, outlet=None, initial=None, loss=None)"
    )]
    fn new(
        py: Python<'_>,
        args: &Bound<'_, pyo3::types::PyTuple>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let spec: SolverSpec = py.get_type::<SolverSpec>().call(args, kwargs)?.extract()?;
        Self::initializer(py, spec)
    }

    /// The specification it was built from (ends replaced later by
    /// ``set_inlet`` / ``set_outlet`` are not in it).
    #[getter]
    fn spec(&self) -> SolverSpec {
        self.spec.clone()
    }

    /// The mesh's nodes, a numpy array.
    #[getter]
    fn nodes<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let v = slf.as_super().with(
            py,
            |s| each_sim!(s, s => Ok(s.vessel(0)?.mesh().nodes().to_vec())),
        )?;
        Ok(numpy::PyArray1::from_vec(py, v))
    }

    /// Blood volume in the vessel, the integral of A over [0, L].
    fn volume(slf: PyRef<'_, Self>, py: Python<'_>) -> PyResult<f64> {
        slf.as_super().volume_in(py, 0)
    }

    /// Replaces the inlet's condition between runs (the state is kept; the
    /// new end starts from it): a steady inflow to settle, say, then the
    /// periodic one.
    fn set_inlet(slf: PyRef<'_, Self>, py: Python<'_>, inlet: Boundary) -> PyResult<()> {
        slf.as_super()
            .set_boundary_in(py, 0, Side::Left, &inlet.spec)
    }

    /// Replaces the outlet's condition between runs.
    fn set_outlet(slf: PyRef<'_, Self>, py: Python<'_>, outlet: Boundary) -> PyResult<()> {
        slf.as_super()
            .set_boundary_in(py, 0, Side::Right, &outlet.spec)
    }

    /// The represented state at z: a dict of z, area, flow, velocity,
    /// pressure.
    fn evaluate<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
        z: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        slf.as_super().evaluate_in(py, 0, z)
    }

    /// ``n`` equally spaced samples over [0, L] as a Table (z, area, flow,
    /// velocity, pressure).
    #[pyo3(signature = (n = 601))]
    fn sample(slf: PyRef<'_, Self>, py: Python<'_>, n: usize) -> PyResult<Table> {
        slf.as_super().sample_in(py, 0, n)
    }

    /// Samples at the given positions as a Table.
    fn sample_at(slf: PyRef<'_, Self>, py: Python<'_>, z: Vec<f64>) -> PyResult<Table> {
        slf.as_super().sample_at_in(py, 0, z)
    }

    /// Adds a probe at z recording every ``every`` steps; returns its index
    /// (names are unique: ``probes()`` is a dict by name).
    #[pyo3(signature = (name, z, every = 1))]
    fn add_probe(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        name: String,
        z: f64,
        every: usize,
    ) -> PyResult<usize> {
        slf.as_super().add_probe_in(py, 0, name, z, every)
    }

    /// The value of an end's auxiliary unknown, by side ("inlet" or
    /// "outlet") and name: a Windkessel's ``"capacitor_pressure"``; None if
    /// that end has no unknown of the name.
    fn auxiliary(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        side: &str,
        name: &str,
    ) -> PyResult<Option<f64>> {
        slf.as_super().auxiliary_in(py, 0, side, name)
    }

    /// The 2D velocity field u_z, u_r over (z, r) from the current state:
    /// ``nz`` sections (or the positions ``z``) with ``nr`` radial points,
    /// by the ``reconstruction`` "kinematic" (default), "momentum" or
    /// "paper-code". Sections where the momentum ODE meets a resonance get
    /// NaN (their errors in ``gaps``).
    #[pyo3(signature = (nz = 121, nr = 21, reconstruction = "kinematic", z = None))]
    fn radial_field(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        nz: usize,
        nr: usize,
        reconstruction: &str,
        z: Option<Vec<f64>>,
    ) -> PyResult<RadialField> {
        slf.as_super()
            .radial_field_in(py, 0, nz, nr, reconstruction, z)
    }

    /// Writes ``n`` samples to a CSV file, with the columns of ``sample``
    /// (z, area, flow, velocity, pressure).
    #[pyo3(signature = (path, n = 601))]
    fn write_csv(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        path: std::path::PathBuf,
        n: usize,
    ) -> PyResult<()> {
        slf.as_super()
            .with(py, |s| each_sim!(s, s => s.vessel(0)?.write_csv(&path, n)))
    }

    fn __repr__(&self) -> String {
        format!("Solver({})", self.spec.__repr__())
    }
}

/// The reconstructed 2D velocity field: ``z``, ``radius``, ``pressure`` per
/// section (shape (nz,)), ``r``, ``axial``, ``radial`` (shape (nz, nr)).
#[pyclass(frozen, module = "bloodflow1d")]
pub struct RadialField {
    field: RsField<f64>,
    /// Messages of the sections skipped at a resonance.
    #[pyo3(get)]
    gaps: Vec<String>,
}

impl RadialField {
    /// A field with the messages of the sections skipped at a resonance.
    pub fn new(field: RsField<f64>, gaps: Vec<String>) -> Self {
        Self { field, gaps }
    }
}

fn grid<'py>(
    py: Python<'py>,
    v: &[f64],
    nz: usize,
    nr: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    use numpy::PyArrayMethods;
    numpy::PyArray1::from_slice(py, v).reshape([nz, nr])
}

#[pymethods]
impl RadialField {
    /// Axial stations.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.field.z)
    }
    /// Lumen radius at each station.
    #[getter]
    fn radius<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.field.radius)
    }
    /// Pressure at each station.
    #[getter]
    fn pressure<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.field.pressure)
    }
    /// Radii r[i, j].
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        grid(py, &self.field.r, self.field.nz, self.field.nr)
    }
    /// u_z[i, j].
    #[getter]
    fn axial<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        grid(py, &self.field.axial, self.field.nz, self.field.nr)
    }
    /// u_r[i, j].
    #[getter]
    fn radial<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        grid(py, &self.field.radial, self.field.nz, self.field.nr)
    }
    /// Writes the field as CSV (z, r, u_z, u_r, p).
    fn write_csv(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.field.write_csv(path).py()
    }
    /// Writes the field as a ParaView VTK structured grid.
    fn write_vtk(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.field.write_vtk(path).py()
    }
}
