//! Parameter sweeps: many independent steady cases on all cores, the GIL
//! released for the whole batch.

use std::sync::{Arc, Mutex};

use bloodflow1d::Error;
use bloodflow1d::physics::geometry::Geometry as _;
use bloodflow1d::solver::Quantity;
use bloodflow1d::solver::sweep::Sweep;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::boundary::{ErrorSlot, take_callback_error};
use crate::errors::{IntoPy, configuration, to_py};
use crate::network::Network;
use crate::solver::{SolverSpec, newton};

/// One case's outputs: samples at the requested fractions of the length,
/// Newton's iterations and residual.
struct CaseResult {
    values: Vec<[f64; 4]>,
    iterations: usize,
    residual: f64,
}

/// What a steady sweep returns, case by case in input order.
///
/// ``pressure``, ``flow``, ``area``, ``velocity``: arrays of shape (cases,
/// points) at the requested fractions of each vessel's length (NaN for a
/// failed case); ``iterations``, ``residual``: Newton's, per case;
/// ``ok``: whether the case solved; ``errors``: the exception of each
/// failed case (None where it solved); ``wall_s``: the sweep's wall time.
#[pyclass(frozen, module = "bloodflow1d")]
pub struct SweepResult {
    #[pyo3(get)]
    pressure: Py<PyAny>,
    #[pyo3(get)]
    flow: Py<PyAny>,
    #[pyo3(get)]
    area: Py<PyAny>,
    #[pyo3(get)]
    velocity: Py<PyAny>,
    #[pyo3(get)]
    iterations: Py<PyAny>,
    #[pyo3(get)]
    residual: Py<PyAny>,
    #[pyo3(get)]
    ok: Py<PyAny>,
    #[pyo3(get)]
    errors: Vec<Option<Py<PyAny>>>,
    #[pyo3(get)]
    fractions: Vec<f64>,
    #[pyo3(get)]
    wall_s: f64,
    #[pyo3(get)]
    threads: usize,
}

#[pymethods]
impl SweepResult {
    fn __len__(&self) -> usize {
        self.errors.len()
    }

    /// Cases that failed.
    #[getter]
    fn failures(&self) -> usize {
        self.errors.iter().filter(|e| e.is_some()).count()
    }

    /// A pandas DataFrame: one row per case, columns ``pressure_<k>``,
    /// ``flow_<k>``, ``area_<k>``, ``velocity_<k>`` for the k-th fraction,
    /// ``iterations``, ``residual``, ``ok``, ``error`` (the message).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = PyDict::new(py);
        for (name, a) in [
            ("pressure", &self.pressure),
            ("flow", &self.flow),
            ("area", &self.area),
            ("velocity", &self.velocity),
        ] {
            let a = a.bind(py);
            for k in 0..self.fractions.len() {
                d.set_item(
                    format!("{name}_{k}"),
                    a.get_item((pyo3::types::PySlice::full(py), k))?,
                )?;
            }
        }
        d.set_item("iterations", &self.iterations)?;
        d.set_item("residual", &self.residual)?;
        d.set_item("ok", &self.ok)?;
        let messages: Vec<Option<String>> = self
            .errors
            .iter()
            .map(|e| e.as_ref().map(|e| e.bind(py).to_string()))
            .collect();
        d.set_item("error", messages)?;
        py.import("pandas")?.call_method1("DataFrame", (d,))
    }

    fn __repr__(&self) -> String {
        format!(
            "SweepResult({} cases, {} failed, {:.3} s on {} threads)",
            self.errors.len(),
            self.failures(),
            self.wall_s,
            self.threads
        )
    }
}

/// Per-case values at m points for four quantities, filled case by case
/// (NaN where a case failed), as numpy arrays of shape (cases, points).
struct Grids {
    n: usize,
    m: usize,
    columns: [Vec<f64>; 4],
}

impl Grids {
    fn new(n: usize, m: usize) -> Self {
        Self {
            n,
            m,
            columns: std::array::from_fn(|_| vec![f64::NAN; n * m]),
        }
    }

    /// Case i's values, one `[q0, q1, q2, q3]` per point.
    fn set(&mut self, i: usize, values: &[[f64; 4]]) {
        for (k, v) in values.iter().enumerate() {
            for (q, col) in self.columns.iter_mut().enumerate() {
                col[i * self.m + k] = v[q];
            }
        }
    }

    fn into_arrays(self, py: Python<'_>) -> PyResult<[Py<PyAny>; 4]> {
        let (n, m) = (self.n, self.m);
        let [a, b, c, d] = self.columns.map(|v| {
            PyArray1::from_vec(py, v)
                .reshape([n, m])
                .map(|a| a.into_any().unbind())
        });
        Ok([a?, b?, c?, d?])
    }
}

/// Solves the steady state of every case by Newton's method on a thread
/// pool (all cores by default) and returns the results in input order;
/// a failing case is reported in its place and the others go on.
///
/// Cases on one mesh reuse each worker's sparsity analysis (symbolic LU)
/// and start from the previous case's solution in their chunk
/// (``warm_start``), retrying cold if that fails. ``fractions``: where to
/// sample each case, as fractions of its vessel's length (default inlet
/// and outlet). ``progress``: True prints a line to stderr as cases
/// finish, a callable gets ``(done, total)``.
#[pyfunction]
#[pyo3(signature = (cases, *, fractions = None, threads = None, chunk = None,
    warm_start = true, reuse_pattern = true, tolerance = None, max_iterations = None,
    progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_steady(
    py: Python<'_>,
    cases: Vec<SolverSpec>,
    fractions: Option<Vec<f64>>,
    threads: Option<usize>,
    chunk: Option<usize>,
    warm_start: bool,
    reuse_pattern: bool,
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<SweepResult> {
    let fractions = fractions.unwrap_or_else(|| vec![0.0, 1.0]);
    check_fractions(&fractions)?;
    if let Some(i) = cases.iter().position(|c| !c.is_llf()) {
        return Err(configuration(format!(
            "case {i}: sweeps use the local Lax-Friedrichs flux (flux=\"llf\")"
        )));
    }
    let mut sweep = Sweep::new()
        .warm_start(warm_start)
        .reuse_pattern(reuse_pattern)
        .newton(newton(tolerance, max_iterations).py()?);
    if let Some(t) = threads {
        sweep = sweep.threads(t);
    }
    if let Some(c) = chunk {
        sweep = sweep.chunk(c);
    }
    sweep = with_progress(sweep, progress, cases.len())?;
    // each case's Python callables report to the case's own slots
    let slots: Vec<Mutex<Vec<ErrorSlot>>> = cases.iter().map(|_| Mutex::default()).collect();
    let indexed: Vec<(usize, &SolverSpec)> = cases.iter().enumerate().collect();
    let threads_used = sweep.thread_count();
    let start = std::time::Instant::now();
    let results = py.detach(|| {
        sweep.steady(
            &indexed,
            |&(i, spec)| {
                let mut own = Vec::new();
                let b = spec.builder(&mut own)?;
                if let Ok(mut s) = slots[i].lock() {
                    s.extend(own);
                }
                b.build()
            },
            |&(_, spec), solver, report| {
                let l = spec.vessel.geometry.length();
                let values = fractions
                    .iter()
                    .map(|f| {
                        let s = solver.evaluate(f * l)?;
                        Ok([s.pressure, s.flow, s.area, s.velocity])
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                Ok(CaseResult {
                    values,
                    iterations: report.iterations,
                    residual: report.residual,
                })
            },
        )
    });
    let wall_s = start.elapsed().as_secs_f64();
    let results = results.py()?;
    let n = results.len();
    let mut grids = Grids::new(n, fractions.len());
    let mut iterations = vec![0_i64; n];
    let mut residual = vec![f64::NAN; n];
    let mut ok = vec![false; n];
    let mut errors = Vec::with_capacity(n);
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(c) => {
                grids.set(i, &c.values);
                iterations[i] = c.iterations as i64;
                residual[i] = c.residual;
                ok[i] = true;
                errors.push(None);
            }
            Err(e) => errors.push(Some(case_error(py, e, &slots[i]))),
        }
    }
    let [pressure, flow, area, velocity] = grids.into_arrays(py)?;
    Ok(SweepResult {
        pressure,
        flow,
        area,
        velocity,
        iterations: PyArray1::from_vec(py, iterations).into_any().unbind(),
        residual: PyArray1::from_vec(py, residual).into_any().unbind(),
        ok: PyArray1::from_vec(py, ok).into_any().unbind(),
        errors,
        fractions,
        wall_s,
        threads: threads_used,
    })
}

/// A failed case's exception: that of its Python callable if one raised,
/// else the crate error's.
fn case_error(py: Python<'_>, e: Error, slots: &Mutex<Vec<ErrorSlot>>) -> Py<PyAny> {
    let callback = slots.lock().ok().and_then(|s| take_callback_error(&s));
    callback
        .unwrap_or_else(|| to_py(e))
        .into_value(py)
        .into_any()
}

/// One periodic case: built (its callables' slots added to `slots`),
/// probed and run.
fn run_periodic_case(
    case: &PeriodicCase,
    slots: &mut Vec<ErrorSlot>,
    fractions: &[f64],
    criterion: bloodflow1d::prelude::PeriodicCriterion<f64>,
    waveforms: bool,
) -> Result<PeriodicRow, Error> {
    match case {
        PeriodicCase::Vessel(spec) => {
            let mut s = spec.builder(slots)?.build()?;
            let l = spec.vessel.geometry.length();
            for (k, f) in fractions.iter().enumerate() {
                s.add_probe(format!("f{k}"), f * l, 1)?;
            }
            let r = s.run_periodic(criterion)?;
            Ok(periodic_row(s.probes(), &r, waveforms))
        }
        PeriodicCase::Network(net) => {
            let mut s = net.build_rust(slots)?;
            s.add_standard_probes(1)?;
            let r = s.run_periodic(criterion)?;
            Ok(periodic_row(s.probes(), &r, waveforms))
        }
    }
}

/// Fractions of a length must lie in [0, 1].
fn check_fractions(fractions: &[f64]) -> PyResult<()> {
    match fractions.iter().find(|f| !(0.0..=1.0).contains(*f)) {
        Some(f) => Err(to_py(
            bloodflow1d::ParameterError::new("fractions", *f, "fractions of the length in [0, 1]")
                .into(),
        )),
        None => Ok(()),
    }
}

/// The sweep with the progress report asked for: None, True (a line on
/// stderr every 5 %) or a callable `(done, total)`.
fn with_progress(
    sweep: Sweep,
    progress: Option<Bound<'_, PyAny>>,
    cases: usize,
) -> PyResult<Sweep> {
    Ok(match progress {
        None => sweep,
        Some(p) if p.is_callable() => {
            let p: Arc<Py<PyAny>> = Arc::new(p.unbind());
            sweep.progress(move |done, total| {
                Python::attach(|py| {
                    // a failing progress callback must not stop the sweep
                    let _ = p.call1(py, (done, total));
                })
            })
        }
        Some(p) if p.extract::<bool>()? => {
            let every = (cases / 20).max(1);
            sweep.progress(move |done, total| {
                if done % every == 0 || done == total {
                    eprintln!("sweep: {done}/{total} cases");
                }
            })
        }
        Some(_) => sweep,
    })
}

/// A case of a periodic sweep: one vessel or a network.
#[derive(Clone)]
enum PeriodicCase {
    Vessel(Box<SolverSpec>),
    Network(Network),
}

/// One periodic case's outputs: per probe the last cycle's statistics
/// (and, on request, its waveforms).
struct PeriodicRow {
    names: Vec<String>,
    /// max p, min p, time-mean p, time-mean Q per probe.
    stats: Vec<[f64; 4]>,
    cycles: usize,
    change: f64,
    distance: f64,
    wall: f64,
    waveforms: Option<Vec<bloodflow1d::solver::TimeSeries<f64>>>,
}

fn periodic_row(
    probes: &[bloodflow1d::solver::TimeSeries<f64>],
    report: &bloodflow1d::prelude::RunReport<f64>,
    waveforms: bool,
) -> PeriodicRow {
    PeriodicRow {
        names: probes.iter().map(|p| p.probe.name.clone()).collect(),
        stats: probes
            .iter()
            .map(|p| {
                [
                    p.pressure.iter().cloned().fold(f64::MIN, f64::max),
                    p.pressure.iter().cloned().fold(f64::MAX, f64::min),
                    p.time_mean(Quantity::Pressure),
                    p.time_mean(Quantity::Flow),
                ]
            })
            .collect(),
        cycles: report.cycles.unwrap_or(0),
        change: report.periodic_change.unwrap_or(f64::NAN),
        distance: report.periodic_distance.unwrap_or(f64::NAN),
        wall: report.wall.as_secs_f64(),
        waveforms: waveforms.then(|| probes.to_vec()),
    }
}

/// What a periodic sweep returns, case by case in input order.
///
/// ``probe_names``: the probes (of the first case that ran; every case of a
/// sweep should have the same); ``p_max``, ``p_min``, ``p_mean``,
/// ``q_mean``: the last cycle's systolic, diastolic and time-mean
/// pressure and time-mean flow, arrays of shape (cases, probes), NaN for a
/// failed case; ``cycles``, ``periodic_change``, ``periodic_distance``
/// (NaN before a third cycle), ``case_wall_s`` per case;
/// ``ok``, ``errors``, ``wall_s`` as for ``SweepResult``; ``waveforms``:
/// per case a dict probe name -> Table of the last cycle (with
/// ``waveforms=True``; None otherwise).
#[pyclass(frozen, module = "bloodflow1d")]
pub struct PeriodicSweepResult {
    #[pyo3(get)]
    probe_names: Vec<String>,
    #[pyo3(get)]
    p_max: Py<PyAny>,
    #[pyo3(get)]
    p_min: Py<PyAny>,
    #[pyo3(get)]
    p_mean: Py<PyAny>,
    #[pyo3(get)]
    q_mean: Py<PyAny>,
    #[pyo3(get)]
    cycles: Py<PyAny>,
    #[pyo3(get)]
    periodic_change: Py<PyAny>,
    #[pyo3(get)]
    periodic_distance: Py<PyAny>,
    #[pyo3(get)]
    case_wall_s: Py<PyAny>,
    #[pyo3(get)]
    ok: Py<PyAny>,
    #[pyo3(get)]
    errors: Vec<Option<Py<PyAny>>>,
    #[pyo3(get)]
    waveforms: Option<Vec<Option<Py<PyAny>>>>,
    #[pyo3(get)]
    wall_s: f64,
}

#[pymethods]
impl PeriodicSweepResult {
    fn __len__(&self) -> usize {
        self.errors.len()
    }

    /// Cases that failed.
    #[getter]
    fn failures(&self) -> usize {
        self.errors.iter().filter(|e| e.is_some()).count()
    }

    fn __repr__(&self) -> String {
        format!(
            "PeriodicSweepResult({} cases, {} failed, {} probes, {:.3} s)",
            self.errors.len(),
            self.failures(),
            self.probe_names.len(),
            self.wall_s
        )
    }
}

/// Runs every case (a ``SolverSpec`` or a ``Network``) to its periodic
/// state on a thread pool (all cores by default), results in input order
/// and a failed case's exception in its place.
///
/// A vessel is probed at ``fractions`` of its length (default inlet,
/// middle, outlet; probes named ``f0``, ``f1``, ...); a network at every
/// vessel's inlet, middle and outlet (``<vessel>/inlet`` ...).
/// ``tolerance``, ``measure`` etc. as ``Solver.run_periodic`` (default 1
/// mmHg in Pa from the periodic state, by the estimated distance).
/// ``chunk`` defaults to 1 case per task (periodic runs gain nothing from
/// a neighbour).
#[pyfunction]
#[pyo3(signature = (cases, *, fractions = None, tolerance = None, max_cycles = None,
    samples_per_cycle = None, measure = "distance", waveforms = false, threads = None, chunk = 1,
    progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_periodic(
    py: Python<'_>,
    cases: Vec<Bound<'_, PyAny>>,
    fractions: Option<Vec<f64>>,
    tolerance: Option<f64>,
    max_cycles: Option<usize>,
    samples_per_cycle: Option<usize>,
    measure: &str,
    waveforms: bool,
    threads: Option<usize>,
    chunk: usize,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<PeriodicSweepResult> {
    let fractions = fractions.unwrap_or_else(|| vec![0.0, 0.5, 1.0]);
    check_fractions(&fractions)?;
    let cases = cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if let Ok(s) = c.extract::<SolverSpec>() {
                Ok(PeriodicCase::Vessel(Box::new(s)))
            } else if let Ok(n) = c.extract::<PyRef<'_, Network>>() {
                Ok(PeriodicCase::Network(n.clone()))
            } else {
                Err(configuration(format!(
                    "case {i}: a SolverSpec or a Network, not {}",
                    c.get_type().name()?
                )))
            }
        })
        .collect::<PyResult<Vec<_>>>()?;
    let slots: Vec<Mutex<Vec<ErrorSlot>>> = cases.iter().map(|_| Mutex::default()).collect();
    let indexed: Vec<(usize, &PeriodicCase)> = cases.iter().enumerate().collect();
    let criterion =
        crate::solver::periodic(tolerance, max_cycles, samples_per_cycle, None, measure)?;
    let mut sweep = with_progress(Sweep::new().chunk(chunk.max(1)), progress, cases.len())?;
    if let Some(t) = threads {
        sweep = sweep.threads(t);
    }
    let start = std::time::Instant::now();
    let results = py.detach(|| {
        sweep.run(&indexed, |&(i, case)| {
            let mut own = Vec::new();
            let r = run_periodic_case(case, &mut own, &fractions, criterion, waveforms);
            if let Ok(mut s) = slots[i].lock() {
                s.extend(own);
            }
            r
        })
    });
    let wall_s = start.elapsed().as_secs_f64();
    let results = results.py()?;
    let names = results
        .iter()
        .find_map(|r| r.as_ref().ok().map(|r| r.names.clone()))
        .unwrap_or_default();
    let n = results.len();
    let mut grids = Grids::new(n, names.len());
    let mut cycles = vec![0_i64; n];
    let mut change = vec![f64::NAN; n];
    let mut distance = vec![f64::NAN; n];
    let mut case_wall = vec![f64::NAN; n];
    let mut ok = vec![false; n];
    let mut errors = Vec::with_capacity(n);
    let mut curves = Vec::with_capacity(n);
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(row) if row.names == names => {
                grids.set(i, &row.stats);
                cycles[i] = row.cycles as i64;
                change[i] = row.change;
                distance[i] = row.distance;
                case_wall[i] = row.wall;
                ok[i] = true;
                errors.push(None);
                curves.push(match &row.waveforms {
                    Some(w) => Some(crate::simulation::probes_dict(py, w)?.into_any().unbind()),
                    None => None,
                });
            }
            Ok(row) => {
                errors.push(Some(
                    configuration(format!(
                        "case {i}: its probes {:?} differ from the sweep's {:?}",
                        row.names, names
                    ))
                    .into_value(py)
                    .into_any(),
                ));
                curves.push(None);
            }
            Err(e) => {
                errors.push(Some(case_error(py, e, &slots[i])));
                curves.push(None);
            }
        }
    }
    let [p_max, p_min, p_mean, q_mean] = grids.into_arrays(py)?;
    Ok(PeriodicSweepResult {
        probe_names: names,
        p_max,
        p_min,
        p_mean,
        q_mean,
        cycles: PyArray1::from_vec(py, cycles).into_any().unbind(),
        periodic_change: PyArray1::from_vec(py, change).into_any().unbind(),
        periodic_distance: PyArray1::from_vec(py, distance).into_any().unbind(),
        case_wall_s: PyArray1::from_vec(py, case_wall).into_any().unbind(),
        ok: PyArray1::from_vec(py, ok).into_any().unbind(),
        errors,
        waveforms: waveforms.then_some(curves),
        wall_s,
    })
}
