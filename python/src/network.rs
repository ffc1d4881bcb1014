//! Networks: built vessel by vessel from Python, or read from openBF YAML
//! files.

use std::sync::Mutex;

use bloodflow1d::Error;
use bloodflow1d::io::openbf::{Momentum, OpenBfModel, OpenBfOptions, Strictness};
use bloodflow1d::network::junction::PressureContinuity;
use bloodflow1d::network::topology::VesselEnd;
use bloodflow1d::numerics::ends::Side;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver as RsNetwork, TimeStepping};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::boundary::{Boundary, ErrorSlot, take_callback_error};
use crate::errors::{IntoPy, configuration};
use crate::simulation::{SimInner, Simulation, each_sim, parse_side};
use crate::solver::{PyModel, RadialField, SolverSpec, newton, newton_report};
use crate::table::Table;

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
                Ok(match parse_side(&s)? {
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
    fn build(&self, py: Python<'_>) -> PyResult<Py<NetworkSolver>> {
        let mut slots = Vec::new();
        let r = py.detach(|| self.build_rust(&mut slots));
        let net = Simulation::settle(&slots, r)?;
        NetworkSolver::create(py, SimInner::Built(Box::new(net)), slots)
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
        net.coupling(
            bloodflow1d::network::junction::JunctionCoupling::default().continuity(self.continuity),
        );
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
            net.add_vessel(name.clone(), spec.builder(slots)?);
        }
        for j in &self.junctions {
            net.join(j.iter().copied());
        }
        net.build()
    }
}

/// A network's solver: runs, probes and state (from ``Simulation``); a
/// vessel is named by its index or name.
#[pyclass(extends = Simulation, module = "bloodflow1d")]
pub struct NetworkSolver {}

impl NetworkSolver {
    fn create(py: Python<'_>, inner: SimInner, slots: Vec<ErrorSlot>) -> PyResult<Py<Self>> {
        Py::new(
            py,
            PyClassInitializer::from(Simulation::new(inner, slots)).add_subclass(Self {}),
        )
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
    ) -> PyResult<Py<Self>> {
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
        let options = OpenBfOptions::default()
            .model(model.parse().py()?)
            .degree(degree)
            .element_length(element_length)
            .momentum(momentum);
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
        Self::create(
            py,
            SimInner::OpenBf(Box::new(net), Box::new(file)),
            Vec::new(),
        )
    }

    /// What the lenient openBF reader went past (``path:line: message``).
    #[getter]
    fn warnings(slf: PyRef<'_, Self>) -> PyResult<Vec<String>> {
        slf.as_super().openbf_warnings()
    }

    /// The steady state with the given ends replaced (a list of ``(vessel,
    /// "inlet" | "outlet", Boundary)``, e.g. the mean inflow), the network's
    /// own conditions put back after: the start of a periodic run.
    #[pyo3(signature = (ends, tolerance = None))]
    fn settle<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
        ends: Vec<(Bound<'py, PyAny>, String, Boundary)>,
        tolerance: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sim = slf.as_super();
        let newton = newton(tolerance, None).py()?;
        let mut list = Vec::with_capacity(ends.len());
        for (v, s, b) in &ends {
            list.push((sim.vessel_index(v)?, parse_side(s)?, b.spec.clone()));
        }
        // the slots of the callables among the temporary ends
        let extra: Mutex<Vec<ErrorSlot>> = Mutex::new(Vec::new());
        let r = sim.with(py, |s| {
            let mut slots = Vec::new();
            let r = each_sim!(s, s => {
                let ends = list
                    .iter()
                    .map(|(i, side, e)| (*i, *side, e.boxed(&mut slots)))
                    .collect();
                s.settle_with(&newton, ends)
            });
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

    /// The state in a vessel (name or index) at z: a dict.
    fn evaluate<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
        vessel: &Bound<'py, PyAny>,
        z: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sim = slf.as_super();
        sim.evaluate_in(py, sim.vessel_index(vessel)?, z)
    }

    /// ``n`` equally spaced samples over a vessel (name or index) as a Table.
    #[pyo3(signature = (vessel, n = 101))]
    fn sample(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        vessel: &Bound<'_, PyAny>,
        n: usize,
    ) -> PyResult<Table> {
        let sim = slf.as_super();
        sim.sample_in(py, sim.vessel_index(vessel)?, n)
    }

    /// Samples of a vessel (name or index) at the given positions as a
    /// Table.
    fn sample_at(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        vessel: &Bound<'_, PyAny>,
        z: Vec<f64>,
    ) -> PyResult<Table> {
        let sim = slf.as_super();
        sim.sample_at_in(py, sim.vessel_index(vessel)?, z)
    }

    /// The value of an end's auxiliary unknown of a vessel (name or
    /// index), by side ("inlet" or "outlet") and name: a Windkessel's
    /// ``"capacitor_pressure"``; None if that end has no unknown of the
    /// name.
    fn auxiliary(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        vessel: &Bound<'_, PyAny>,
        side: &str,
        name: &str,
    ) -> PyResult<Option<f64>> {
        let sim = slf.as_super();
        sim.auxiliary_in(py, sim.vessel_index(vessel)?, side, name)
    }

    /// Replaces the condition at a boundary end of a vessel (name or
    /// index; side "inlet" or "outlet") between runs (the state is kept;
    /// the new end starts from it).
    fn set_boundary(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        vessel: &Bound<'_, PyAny>,
        side: &str,
        end: Boundary,
    ) -> PyResult<()> {
        let sim = slf.as_super();
        sim.set_boundary_in(py, sim.vessel_index(vessel)?, parse_side(side)?, &end.spec)
    }

    /// Blood volume in a vessel (name or index).
    fn volume(slf: PyRef<'_, Self>, py: Python<'_>, vessel: &Bound<'_, PyAny>) -> PyResult<f64> {
        let sim = slf.as_super();
        sim.volume_in(py, sim.vessel_index(vessel)?)
    }

    /// Adds a probe in a vessel (name or index) at z; returns its index.
    #[pyo3(signature = (vessel, name, z, every = 1))]
    fn add_probe(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        vessel: &Bound<'_, PyAny>,
        name: String,
        z: f64,
        every: usize,
    ) -> PyResult<usize> {
        let sim = slf.as_super();
        sim.add_probe_in(py, sim.vessel_index(vessel)?, name, z, every)
    }

    /// The 2D velocity field of a vessel (name or index), as
    /// ``Solver.radial_field``.
    #[pyo3(signature = (vessel, nz = 121, nr = 21, reconstruction = "kinematic", z = None))]
    #[allow(clippy::too_many_arguments)]
    fn radial_field(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        vessel: &Bound<'_, PyAny>,
        nz: usize,
        nr: usize,
        reconstruction: &str,
        z: Option<Vec<f64>>,
    ) -> PyResult<RadialField> {
        let sim = slf.as_super();
        sim.radial_field_in(py, sim.vessel_index(vessel)?, nz, nr, reconstruction, z)
    }
}
