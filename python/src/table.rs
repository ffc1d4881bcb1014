//! Columns of equal length as numpy arrays, with `to_pandas()`.

use numpy::PyArray1;
use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Named columns of equal length (numpy arrays): ``table["pressure"]`` or
/// ``table.pressure``; ``table.columns`` lists the names; ``to_pandas()``
/// and ``to_dict()`` convert.
#[pyclass(frozen, module = "bloodflow1d")]
pub struct Table {
    names: Vec<String>,
    arrays: Vec<Py<PyAny>>,
    len: usize,
}

impl Table {
    /// A table of the given columns (all of one length).
    pub fn new(py: Python<'_>, columns: Vec<(&str, Vec<f64>)>) -> Self {
        let len = columns.first().map_or(0, |c| c.1.len());
        let (names, arrays) = columns
            .into_iter()
            .map(|(n, v)| {
                debug_assert_eq!(v.len(), len);
                (n.to_string(), PyArray1::from_vec(py, v).into_any().unbind())
            })
            .unzip();
        Self { names, arrays, len }
    }

    fn column(&self, py: Python<'_>, name: &str) -> Option<Py<PyAny>> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.arrays[i].clone_ref(py))
    }
}

#[pymethods]
impl Table {
    /// The column names, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.names.clone()
    }

    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.column(py, name).ok_or_else(|| {
            PyKeyError::new_err(format!("no column `{name}` (have {:?})", self.names))
        })
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.column(py, name).ok_or_else(|| {
            PyAttributeError::new_err(format!("no column `{name}` (have {:?})", self.names))
        })
    }

    fn __len__(&self) -> usize {
        self.len
    }

    fn __contains__(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name)
    }

    /// The columns as a dict of numpy arrays.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (n, a) in self.names.iter().zip(&self.arrays) {
            d.set_item(n, a.clone_ref(py))?;
        }
        Ok(d)
    }

    /// A pandas DataFrame of the columns (pandas must be installed).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas")?;
        pandas.call_method1("DataFrame", (self.to_dict(py)?,))
    }

    fn __repr__(&self) -> String {
        format!("Table({} rows: {})", self.len, self.names.join(", "))
    }
}
