//! The readers of a results folder: CSV time series through the library's reader (the same
//! checks and errors as `icedem plot`), and the binary frame store, each frame's columns
//! handed to NumPy as the arrays they were read into (no copy per particle).

use std::path::PathBuf;

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guarded, results_error};

/// Reads a CSV time series: `(columns, values)` with `values` a float64 array of one row per
/// line and one column per header name.
#[pyfunction]
pub fn read_csv(py: Python<'_>, path: PathBuf) -> PyResult<(Vec<String>, Py<PyArray2<f64>>)> {
    guarded(|| {
        let table = icedem::output::read_csv(&path).map_err(results_error)?;
        let (rows, cols) = (table.rows.len(), table.columns.len());
        let flat: Vec<f64> = table.rows.into_iter().flatten().collect();
        let values = Array2::from_shape_vec((rows, cols), flat).map_err(results_error)?;
        Ok((table.columns, values.into_pyarray(py).unbind()))
    })
}

/// The frame store (`frames.bin` + `frames.idx`) of a results folder, one frame read at a time.
#[pyclass(module = "icedem._icedem")]
pub struct FrameStore {
    store: icedem::output::FrameStore,
}

/// An `n × 3` array of per-particle vectors, taking over their buffer.
fn vectors<'py>(py: Python<'py>, v: Vec<[f32; 3]>) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let n = v.len();
    let a = Array2::from_shape_vec((n, 3), v.into_flattened()).map_err(results_error)?;
    Ok(a.into_pyarray(py))
}

#[pymethods]
impl FrameStore {
    /// Opens the frame store of the results folder `dir` (`frames.bin`, or the `.partial`
    /// of an unfinished run), checked to be the store of the folder's run.
    #[new]
    fn new(dir: PathBuf) -> PyResult<Self> {
        guarded(|| {
            let store = icedem::output::FrameStore::open_in(&dir).map_err(results_error)?;
            Ok(FrameStore { store })
        })
    }

    fn __len__(&self) -> usize {
        self.store.frame_count()
    }

    /// Particles in every frame [-].
    #[getter]
    fn particle_count(&self) -> u64 {
        self.store.particle_count()
    }

    /// What the reader noted (an unfinished run's store, a last frame cut short).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.store.warnings().to_vec()
    }

    /// The time of every frame [s].
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let t: Vec<f64> = (0..self.store.frame_count())
            .filter_map(|k| self.store.time(k))
            .collect();
        Array1::from(t).into_pyarray(py)
    }

    /// The last frame at or before `time` [s] (the first frame before it); `None` without frames.
    fn frame_at(&self, time: f64) -> Option<usize> {
        self.store.frame_at(time)
    }

    /// Frame `k` as a dict: `time` [s], `step`, `origin` and `structure_displacement` [m],
    /// and the per-particle arrays `positions` (absolute, float64, n × 3) [m], `offsets`
    /// (float32 as stored, relative to `origin`) [m], `velocities` [m/s],
    /// `angular_velocities` [rad/s] (n × 3 float32), `diameters` [m] (float32; 0: crushed
    /// away), `bodies` and `broken_bonds` (uint32).
    fn read<'py>(&mut self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyDict>> {
        let f = guarded(|| self.store.read_frame(k).map_err(results_error))?;
        let d = PyDict::new(py);
        let o = f.origin;
        let absolute: Vec<f64> = f
            .positions
            .iter()
            .flat_map(|p| [o.x + p[0] as f64, o.y + p[1] as f64, o.z + p[2] as f64])
            .collect();
        let n = f.positions.len();
        let absolute = Array2::from_shape_vec((n, 3), absolute).map_err(results_error)?;
        d.set_item("time", f.time)?;
        d.set_item("step", f.step)?;
        d.set_item("origin", o.to_array())?;
        d.set_item(
            "structure_displacement",
            f.structure_displacement.to_array(),
        )?;
        d.set_item("positions", absolute.into_pyarray(py))?;
        d.set_item("offsets", vectors(py, f.positions)?)?;
        d.set_item("velocities", vectors(py, f.velocities)?)?;
        d.set_item("angular_velocities", vectors(py, f.angular_velocities)?)?;
        d.set_item("diameters", Array1::from(f.diameters).into_pyarray(py))?;
        d.set_item("bodies", Array1::from(f.bodies).into_pyarray(py))?;
        d.set_item(
            "broken_bonds",
            Array1::from(f.broken_bonds).into_pyarray(py),
        )?;
        Ok(d)
    }
}
