//! `graspforge._native`: the few entry points the Python package (`python/graspforge`)
//! is built on. Meshes come in as NumPy arrays and go through the same cleaning as a
//! mesh file (`mesh::load::from_arrays`); synthesis runs the library's one object job
//! (`library::object::synthesize_object`, what `graspforge synth` runs) with the
//! Python lock released; errors are `graspforge.GraspforgeError` with the CLI's
//! one-line message. Options arrive as JSON text (the Python layer checks and
//! names them), records leave as JSON Lines.

use std::path::PathBuf;

use numpy::{PyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

use graspforge::api;

create_exception!(
    _native,
    GraspforgeError,
    PyException,
    "graspforge refused the input or failed: the CLI's one-line message."
);

fn error(e: anyhow::Error) -> PyErr {
    GraspforgeError::new_err(format!("{e:#}"))
}

/// An (N, 3) array as rows, checked: C-contiguous or not, any N >= 0.
fn rows<T: numpy::Element + Copy>(a: &PyReadonlyArray2<'_, T>, what: &str) -> PyResult<Vec<[T; 3]>> {
    let shape = a.shape();
    if shape[1] != 3 {
        return Err(GraspforgeError::new_err(format!(
            "{what} must have shape (N, 3), not {shape:?}"
        )));
    }
    let v = a.as_array();
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// The cleaned mesh of a file: (vertices (N, 3) float64 flat, faces (M, 3) int64 flat)
/// and the loader's warnings.
#[pyfunction]
#[pyo3(signature = (path, units = "m", scale = 1.0))]
fn load_mesh<'py>(
    py: Python<'py>,
    path: PathBuf,
    units: &str,
    scale: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>, Vec<String>)> {
    let (mesh, warnings) = py.detach(|| api::load_mesh(&path, units, scale)).map_err(error)?;
    let (v, f) = api::mesh_arrays(&mesh);
    Ok((PyArray1::from_vec(py, v), PyArray1::from_vec(py, f), warnings))
}

/// The grasps of one object: the records (JSON Lines), the sensor centres of every
/// grasp (G x 18 x 3, flat) and loading's warnings.
#[pyfunction]
fn synthesize<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    options: &str,
) -> PyResult<(String, Bound<'py, PyArray1<f64>>, Vec<String>)> {
    let v = rows(&vertices, "vertices")?;
    let f = rows(&faces, "faces")?;
    let options = options.to_string();
    let s = py.detach(move || api::synthesize(&v, &f, &options)).map_err(error)?;
    Ok((s.records, PyArray1::from_vec(py, s.centres), s.warnings))
}

/// One of the library's calls on records and a mesh, the lock released.
fn on_mesh(
    py: Python<'_>,
    records: String,
    vertices: &PyReadonlyArray2<'_, f64>,
    faces: &PyReadonlyArray2<'_, i64>,
    options: &str,
    call: fn(&str, &[[f64; 3]], &[[i64; 3]], &str) -> anyhow::Result<String>,
) -> PyResult<String> {
    let v = rows(vertices, "vertices")?;
    let f = rows(faces, "faces")?;
    let options = options.to_string();
    py.detach(move || call(&records, &v, &f, &options)).map_err(error)
}

/// `graspforge eval --json` of records (JSON Lines) on a mesh, as JSON Lines.
#[pyfunction]
fn evaluate<'py>(
    py: Python<'py>,
    records: String,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    options: &str,
) -> PyResult<String> {
    on_mesh(py, records, &vertices, &faces, options, api::evaluate)
}

/// `graspforge quality --json` of records (JSON Lines) on a mesh, as JSON.
#[pyfunction]
fn quality<'py>(
    py: Python<'py>,
    records: String,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    options: &str,
) -> PyResult<String> {
    on_mesh(py, records, &vertices, &faces, options, api::quality)
}

/// `graspforge train` of files: the model set (JSON) and the summary (JSON).
#[pyfunction]
fn train(py: Python<'_>, inputs: Vec<String>, options: String) -> PyResult<(String, String)> {
    py.detach(move || api::train(&inputs, &options)).map_err(error)
}

/// `graspforge export` of records into a folder; the line it prints.
#[pyfunction]
#[pyo3(signature = (records, out, vertices, faces, options))]
fn export<'py>(
    py: Python<'py>,
    records: String,
    out: String,
    vertices: Option<PyReadonlyArray2<'py, f64>>,
    faces: Option<PyReadonlyArray2<'py, i64>>,
    options: String,
) -> PyResult<String> {
    let object = match (vertices, faces) {
        (Some(v), Some(f)) => Some((rows(&v, "vertices")?, rows(&f, "faces")?)),
        _ => None,
    };
    py.detach(move || {
        let object = object.as_ref().map(|(v, f)| (&v[..], &f[..]));
        api::export(&records, &out, object, &options)
    })
    .map_err(error)
}

/// A hand (an id such as `default-right`, or a hand file) as JSON: its id, side,
/// length, joints and sensors.
#[pyfunction]
fn hand(py: Python<'_>, spec: String) -> PyResult<String> {
    py.detach(move || api::hand_json(&spec)).map_err(error)
}

/// Readies a library run; its objects (JSON).
#[pyfunction]
fn library_begin(py: Python<'_>, input: String, out: String, options: String, resume: bool) -> PyResult<String> {
    py.detach(move || api::library_begin(&input, &out, &options, resume))
        .map_err(error)
}

/// One object of a library, made and committed (JSON).
#[pyfunction]
fn library_object(py: Python<'_>, input: String, out: String, options: String, id: String) -> PyResult<String> {
    py.detach(move || api::library_object(&input, &out, &options, &id))
        .map_err(error)
}

/// Ends a library run; its summary (JSON).
#[pyfunction]
fn library_finish(py: Python<'_>, input: String, out: String, options: String, tally: String) -> PyResult<String> {
    py.detach(move || api::library_finish(&input, &out, &options, &tally))
        .map_err(error)
}

/// Whether a library holds an object, committed.
#[pyfunction]
fn library_is_done(out: String, id: String) -> bool {
    api::library_is_done(&out, &id)
}

/// The options `synthesize` takes by name (JSON keys), as the library lists them.
#[pyfunction]
fn synth_options() -> Vec<&'static str> {
    let mut all = api::SYNTH_OPTIONS.to_vec();
    all.extend(["units", "scale"]);
    all
}

/// graspforge's version.
#[pyfunction]
fn version() -> &'static str {
    graspforge::PROGRAM_VERSION
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("GraspforgeError", m.py().get_type::<GraspforgeError>())?;
    m.add_function(wrap_pyfunction!(load_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(synthesize, m)?)?;
    m.add_function(wrap_pyfunction!(hand, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(quality, m)?)?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add_function(wrap_pyfunction!(export, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(synth_options, m)?)?;
    m.add_function(wrap_pyfunction!(library_begin, m)?)?;
    m.add_function(wrap_pyfunction!(library_object, m)?)?;
    m.add_function(wrap_pyfunction!(library_finish, m)?)?;
    m.add_function(wrap_pyfunction!(library_is_done, m)?)?;
    Ok(())
}
