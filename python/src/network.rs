//! Networks: built vessel by vessel from Python, or read from openBF YAML
//! files.

use std::sync::Mutex;

use bloodflow1d::io::openbf::{
    Momentum, OpenBfModel, OpenBfOptions, OpenBfVesselModel, Strictness,
};
use bloodflow1d::network::junction::PressureContinuity;
use bloodflow1d::network::topology::VesselEnd;
use bloodflow1d::numerics::ends::Side;
use bloodflow1d::solver::End;
use bloodflow1d::solver::TimeSeries;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver as RsNetwork, TimeStepping};
use bloodflow1d::{Error, ParameterError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::boundary::{Boundary, ErrorSlot, take_callback_error};
use crate::errors::{IntoPy, configuration, to_py};
use crate::observe::PyObserver;
use crate::solver::{
    PyModel, SolverSpec, newton, newton_report, periodic, run_report, sample_dict,
};
use crate::table::Table;

/// "inlet" or "outlet" as a side.
pub fn side(name: &str) -> PyResult<Side> {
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

/// A network solver of either origin.
enum NetInner {
    Built(Box<RsNetwork<f64, PyModel>>),
    OpenBf(Box<RsNetwork<f64, OpenBfVesselModel>>, Box<OpenBfModel>),
}

macro_rules! each_net {
    ($inner:expr, $s:ident => $body:expr) => {
        match $inner {
            NetInner::Built($s) => $body,
            NetInner::OpenBf($s, _) => $body,
        }
    };
}

/// Vessels joined at junctions, built from Python: ``add_vessel(name,
/// spec)`` (the spec's inlet and outlet only at ends that are boundaries of
/// the network), ``join([(i, "outlet"), (j, "inlet"), ...])``, then
/// ``build()``. Every vessel uses the local Lax-Friedrichs flux; the time
/// step and stepper are the network's (``cfl`` or ``time_step``,
/// ``time_stepper``), not the vessels'.
#[pyclass(module = "bloodflow1d")]
#[derive(Clone)]
pub struct Network {
    vessels: Vec<(String, SolverSpec)>,
    junctions: Vec<Vec<VesselEnd>>,
    continuity: PressureContinuity,
    multirate: Option<usize>,
    cfl: Option<f64>,
    time_step: Option<f64>,
    stepper: bloodflow1d::numerics::time::ShuOsherTableau<f64>,
}

#[pymethods]
impl Network {
    /// An empty network; ``continuity`` "total" (default: p + rho U^2/2
    /// continuous at junctions) or "static"; ``multirate`` the number of
    /// rate levels for multirate stepping across vessels (None: one global
    /// step); ``cfl`` (default 0.5) or a fixed ``time_step``;
    /// ``time_stepper`` as for ``SolverSpec``.
    #[new]
    #[pyo3(signature = (continuity = "total", multirate = None, cfl = None, time_step = None,
        time_stepper = "ssp-rk3"))]
    fn new(
        continuity: &str,
        multirate: Option<usize>,
        cfl: Option<f64>,
        time_step: Option<f64>,
        time_stepper: &str,
    ) -> PyResult<Self> {
        if cfl.is_some() && time_step.is_some() {
            return Err(configuration(
                "give either cfl (a stable step from the wave speeds) or time_step (fixed), not both",
            ));
        }
        let continuity = match continuity {
            "total" => PressureContinuity::Total,
            "static" => PressureContinuity::Static,
            other => {
                return Err(configuration(format!(
                    "unknown pressure continuity `{other}` (expected total or static)"
                )));
            }
        };
        Ok(Self {
            vessels: Vec::new(),
            junctions: Vec::new(),
            continuity,
            multirate,
            cfl,
            time_step,
            stepper: crate::solver::tableau(time_stepper)?,
        })
    }

    /// Adds a vessel; returns its index.
    fn add_vessel(&mut self, name: String, spec: SolverSpec) -> PyResult<usize> {
        let given = spec.time_settings();
        if !given.is_empty() {
            return Err(configuration(format!(
                "vessel `{name}`: {} belong to the network (Network(cfl=..., time_step=..., \
                 time_stepper=...)), not to its vessels",
                given.join(", ")
            )));
        }
        if !spec.is_llf() {
            return Err(configuration(format!(
                "vessel `{name}`: networks use the local Lax-Friedrichs flux (flux=\"llf\")"
            )));
        }
        self.vessels.push((name, spec));
        Ok(self.vessels.len() - 1)
    }

    /// Joins the given ends, each ``(vessel index, "inlet" | "outlet")``.
    fn join(&mut self, ends: Vec<(usize, String)>) -> PyResult<()> {
        let ends = ends
            .into_iter()
            .map(|(i, s)| {
                Ok(match side(&s)? {
                    Side::Left => VesselEnd::inlet(i),
                    Side::Right => VesselEnd::outlet(i),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        self.junctions.push(ends);
        Ok(())
    }

    /// Builds the network's solver (validates the topology: every end a
    /// boundary with a condition or in exactly one junction).
    fn build(&self, py: Python<'_>) -> PyResult<NetworkSolver> {
        let mut slots = Vec::new();
        let r = py.detach(|| self.build_rust(&mut slots));
        if let Some(e) = take_callback_error(&slots) {
            return Err(e);
        }
        Ok(NetworkSolver {
            inner: Mutex::new(NetInner::Built(Box::new(r.py()?))),
            slots,
        })
    }

    /// Vessels added so far.
    fn __len__(&self) -> usize {
        self.vessels.len()
    }
}

impl Network {
    /// The Rust network solver (the GIL is not needed); the slots of its
    /// Python callables are added to `slots`.
    pub fn build_rust(&self, slots: &mut Vec<ErrorSlot>) -> Result<RsNetwork<f64, PyModel>, Error> {
        let mut net = NetworkBuilder::new();
        net.coupling(bloodflow1d::network::junction::JunctionCoupling {
            continuity: self.continuity,
            ..Default::default()
        });
        if let Some(c) = self.cfl {
            net.cfl(c);
        }
        if let Some(dt) = self.time_step {
            net.fixed_time_step(dt);
        }
        net.time_stepper(self.stepper.clone());
        if let Some(levels) = self.multirate {
            net.time_stepping(TimeStepping::Multirate { max_levels: levels });
        }
        for (name, spec) in &self.vessels {
            net.add_vessel(name.clone(), spec.builder(slots));
        }
        for j in &self.junctions {
            net.join(j.iter().copied());
        }
        net.build()
    }
}

/// A network's solver: runs, probes (by vessel), samples.
#[pyclass(module = "bloodflow1d")]
pub struct NetworkSolver {
    inner: Mutex<NetInner>,
    slots: Vec<ErrorSlot>,
}

impl NetworkSolver {
    fn with<R: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut NetInner) -> Result<R, Error> + Send,
    ) -> PyResult<R> {
        let r = py.detach(|| {
            let mut inner = crate::errors::acquire(&self.inner)?;
            f(&mut inner)
        });
        if let Some(e) = take_callback_error(&self.slots) {
            return Err(e);
        }
        r.map_err(to_py)
    }

    /// A vessel's index by name or index.
    fn index(inner: &NetInner, vessel: &Bound<'_, PyAny>) -> PyResult<usize> {
        let names = each_net!(inner, s => s.vessel_names().to_vec());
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

    fn vessel_index(&self, vessel: &Bound<'_, PyAny>) -> PyResult<usize> {
        let inner = crate::errors::acquire(&self.inner).py()?;
        Self::index(&inner, vessel)
    }
}

#[pymethods]
impl NetworkSolver {
    /// Reads an openBF YAML model and builds its network (SI units).
    /// ``lenient`` warns about unknown keys instead of refusing them (for
    /// openBF's own files that misspell keys; the warnings are in
    /// ``warnings``). ``model`` "classical" (default) or "extended" in every
    /// vessel, ``degree``, ``element_length`` (m), ``momentum`` "openbf"
    /// (alpha = 1, default) or "profile". ``from_steady`` starts from the
    /// steady state at the mean inflow, Windkessel capacitors charged.
    #[staticmethod]
    #[pyo3(signature = (path, *, lenient = false, model = "classical", degree = 2,
        element_length = 0.02, momentum = "openbf", from_steady = false))]
    #[allow(clippy::too_many_arguments)]
    fn from_openbf(
        py: Python<'_>,
        path: std::path::PathBuf,
        lenient: bool,
        model: &str,
        degree: usize,
        element_length: f64,
        momentum: &str,
        from_steady: bool,
    ) -> PyResult<Self> {
        let strictness = if lenient {
            Strictness::Lenient
        } else {
            Strictness::Strict
        };
        let momentum = match momentum {
            "openbf" => Momentum::OpenBf,
            "profile" => Momentum::Profile,
            other => {
                return Err(configuration(format!(
                    "unknown momentum `{other}` (expected openbf or profile)"
                )));
            }
        };
        let options = OpenBfOptions {
            model: model.parse().py()?,
            degree,
            element_length,
            momentum,
            ..Default::default()
        };
        let (net, file) = py
            .detach(|| -> Result<_, Error> {
                let file = OpenBfModel::read(&path, strictness)?;
                let mut net = file.network(&options)?.build()?;
                if from_steady {
                    file.settle(&mut net, &Default::default())?;
                }
                Ok((net, file))
            })
            .py()?;
        Ok(Self {
            inner: Mutex::new(NetInner::OpenBf(Box::new(net), Box::new(file))),
            slots: Vec::new(),
        })
    }

    /// What the lenient openBF reader went past (``path:line: message``).
    #[getter]
    fn warnings(&self) -> PyResult<Vec<String>> {
        let inner = crate::errors::acquire(&self.inner).py()?;
        Ok(match &*inner {
            NetInner::OpenBf(_, file) => file.warnings.iter().map(|w| w.to_string()).collect(),
            NetInner::Built(_) => Vec::new(),
        })
    }

    /// The vessels' names, by index.
    #[getter]
    fn vessel_names(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.with(py, |s| Ok(each_net!(s, s => s.vessel_names().to_vec())))
    }

    /// The current time.
    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(each_net!(s, s => s.time())))
    }

    /// Steps taken.
    #[getter]
    fn steps(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |s| Ok(each_net!(s, s => s.steps())))
    }

    /// Degrees of freedom of all vessels.
    #[getter]
    fn degrees_of_freedom(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |s| Ok(each_net!(s, s => s.degrees_of_freedom())))
    }

    /// Advances to time t (``progress``, Ctrl-C: as ``Solver.advance_to``).
    #[pyo3(signature = (t, progress = false))]
    fn advance_to<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        progress: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut obs = PyObserver::new(progress, "network advance_to");
        let r = self.with(py, |s| each_net!(s, s => s.advance_to_with(t, &mut obs)));
        run_report(py, &obs.result(r)?)
    }

    /// Takes n steps.
    fn advance_steps<'py>(&self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyDict>> {
        let r = self.with(py, |s| each_net!(s, s => s.advance_steps(n)))?;
        run_report(py, &r)
    }

    /// The network's steady state by Newton's method (junctions inside the
    /// residual).
    #[pyo3(signature = (tolerance = None, max_iterations = None))]
    fn steady<'py>(
        &self,
        py: Python<'py>,
        tolerance: Option<f64>,
        max_iterations: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let newton = newton(tolerance, max_iterations).py()?;
        let r = self.with(py, |s| each_net!(s, s => newton.solve(s)))?;
        newton_report(py, &r)
    }

    /// The steady state with the given ends replaced (a list of ``(vessel,
    /// "inlet" | "outlet", Boundary)``, e.g. the mean inflow), the network's
    /// own conditions put back after: the start of a periodic run.
    #[pyo3(signature = (ends, tolerance = None))]
    fn settle<'py>(
        &self,
        py: Python<'py>,
        ends: Vec<(Bound<'py, PyAny>, String, Boundary)>,
        tolerance: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let newton = newton(tolerance, None).py()?;
        let mut list = Vec::with_capacity(ends.len());
        for (v, s, b) in &ends {
            list.push((self.vessel_index(v)?, side(s)?, b.spec.clone()));
        }
        // the slots of the callables among the temporary ends
        let extra: Mutex<Vec<ErrorSlot>> = Mutex::new(Vec::new());
        let r = self.with(py, |s| {
            let mut slots = Vec::new();
            let r = match s {
                NetInner::Built(n) => {
                    let ends: Vec<(usize, Side, End<f64, PyModel>)> = list
                        .iter()
                        .map(|(i, s, e)| (*i, *s, e.boxed(&mut slots)))
                        .collect();
                    n.settle_with(&newton, ends)
                }
                NetInner::OpenBf(n, _) => {
                    let ends: Vec<(usize, Side, End<f64, OpenBfVesselModel>)> = list
                        .iter()
                        .map(|(i, s, e)| (*i, *s, e.boxed(&mut slots)))
                        .collect();
                    n.settle_with(&newton, ends)
                }
            };
            if let Ok(mut e) = extra.lock() {
                *e = slots;
            }
            r
        });
        let extra = extra.into_inner().unwrap_or_default();
        if let Some(e) = take_callback_error(&extra) {
            return Err(e);
        }
        newton_report(py, &r?)
    }

    /// Cardiac cycles to the periodic state (see ``Solver.run_periodic``);
    /// without probes, every vessel's inlet, middle and outlet are probed.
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
        let c = periodic(tolerance, max_cycles, samples_per_cycle, period, measure)?;
        let mut obs = PyObserver::new(progress, "network run_periodic");
        let r = self.with(py, |s| each_net!(s, s => s.run_periodic_with(c, &mut obs)));
        run_report(py, &obs.result(r)?)
    }

    /// The state in a vessel (name or index) at z: a dict.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        vessel: &Bound<'py, PyAny>,
        z: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let i = self.vessel_index(vessel)?;
        let s = self.with(py, |s| each_net!(s, s => s.evaluate(i, z)))?;
        sample_dict(py, &s)
    }

    /// ``n`` equally spaced samples over a vessel (name or index) as a Table.
    #[pyo3(signature = (vessel, n = 101))]
    fn sample(&self, py: Python<'_>, vessel: &Bound<'_, PyAny>, n: usize) -> PyResult<Table> {
        let i = self.vessel_index(vessel)?;
        if n < 2 {
            return Err(to_py(
                ParameterError::new("n", n as f64, "at least 2 samples").into(),
            ));
        }
        let s = self.with(py, |s| {
            each_net!(s, s => {
                let l = bloodflow1d::prelude::BalanceLaw::length(s.model(i));
                (0..n)
                    .map(|k| s.evaluate(i, l * k as f64 / (n - 1) as f64))
                    .collect::<Result<Vec<_>, _>>()
            })
        })?;
        Ok(crate::solver::samples_table(py, &s))
    }

    /// Blood volume in a vessel (name or index).
    fn volume(&self, py: Python<'_>, vessel: &Bound<'_, PyAny>) -> PyResult<f64> {
        let i = self.vessel_index(vessel)?;
        self.with(py, |s| Ok(each_net!(s, s => s.volume(i))))
    }

    /// The last time step.
    #[getter]
    fn last_time_step(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(each_net!(s, s => s.last_time_step())))
    }

    /// Removes the probes.
    fn clear_probes(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |s| {
            each_net!(s, s => s.clear_probes());
            Ok(())
        })
    }

    /// Adds a probe in a vessel (name or index) at z; returns its index.
    #[pyo3(signature = (vessel, name, z, every = 1))]
    fn add_probe(
        &self,
        py: Python<'_>,
        vessel: &Bound<'_, PyAny>,
        name: String,
        z: f64,
        every: usize,
    ) -> PyResult<usize> {
        let i = self.vessel_index(vessel)?;
        self.with(py, |s| {
            each_net!(s, s => {
                unique_probe(s.probes(), &name)?;
                s.add_probe(i, name, z, every)
            })
        })
    }

    /// Probes at every vessel's inlet, middle and outlet (named
    /// ``<vessel>/inlet`` and so on).
    #[pyo3(signature = (every = 1))]
    fn add_standard_probes(&self, py: Python<'_>, every: usize) -> PyResult<()> {
        self.with(py, |s| each_net!(s, s => s.add_standard_probes(every)))
    }

    /// The probes' records: a dict of probe name -> Table.
    fn probes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let series = self.with(py, |s| Ok(each_net!(s, s => s.probes().to_vec())))?;
        probes_dict(py, &series)
    }
}
