//! `basepos.Path`: a path segment or target set read once (docs/path-format.md), from a file
//! or from arrays, then planned with any options.

use std::path::PathBuf;
use std::sync::Arc;

use basepos_commands::options::UnitsArg;
use basepos_commands::segment::{SegmentFile, read_segment_file};
use basepos_planner::{Units, read_path as parse_path_text};
use clap::ValueEnum;
use numpy::PyArray2;
use numpy::ndarray::Array2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{labels, rows};
use crate::errors::to_py;

/// The name the notes and errors give a path built from arrays.
const FROM_ARRAYS: &str = "<arrays>";

/// A path segment or target set: its surface points in the cell frame F0, mm.
#[pyclass(frozen, module = "basepos")]
pub struct Path {
    /// The file it was read from, or `<arrays>`.
    pub name: String,
    /// The points as read.
    pub read: Arc<SegmentFile>,
}

/// `units=` of a path: `mm`, `m`, or the format's default.
fn units_of(units: Option<&str>) -> PyResult<Option<UnitsArg>> {
    units
        .map(|u| {
            UnitsArg::from_str(u, false)
                .map_err(|_| PyValueError::new_err(format!("units: `{u}`: give \"mm\" or \"m\"")))
        })
        .transpose()
}

/// Reads a path file: a CSV path or a PCL `.pcd` point cloud (docs/path-format.md), in `units`
/// (`"mm"` or `"m"`; default mm for CSV, m for .pcd), as `basepos plan FILE` reads it.
#[pyfunction]
#[pyo3(signature = (file, units=None))]
pub fn read_path(py: Python<'_>, file: PathBuf, units: Option<&str>) -> PyResult<Path> {
    let units = units_of(units)?;
    let read = py
        .detach(|| read_segment_file(&file, units))
        .map_err(to_py)?;
    Ok(Path {
        name: file.display().to_string(),
        read: Arc::new(read),
    })
}

/// The CSV text of arrays in the path format: `x,y,z,nx,ny,nz[,ax,ay,az][,stroke]`, each number
/// written exactly (the shortest text that reads back as the same float).
fn csv_of(points: &Array2<f64>, axes: Option<&Array2<f64>>, strokes: Option<&[i64]>) -> String {
    let mut text = String::from("x,y,z,nx,ny,nz");
    text += if axes.is_some() { ",ax,ay,az" } else { "" };
    text += if strokes.is_some() { ",stroke\n" } else { "\n" };
    for (i, row) in points.rows().into_iter().enumerate() {
        let mut cells: Vec<String> = row.iter().map(f64::to_string).collect();
        if let Some(a) = axes {
            cells.extend(a.row(i).iter().map(f64::to_string));
        }
        if let Some(s) = strokes {
            cells.push(s[i].to_string());
        }
        text += &cells.join(",");
        text.push('\n');
    }
    text
}

/// The rows of `points` (n, 3) beside `normals` (n, 3), or `points` (n, 6) alone.
fn positions_and_normals(
    points: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
) -> PyResult<Array2<f64>> {
    let p = rows(points, "points", &[3, 6])?;
    match (p.ncols(), normals) {
        (6, None) => Ok(p),
        (6, Some(_)) => Err(PyValueError::new_err(
            "normals: points of shape (n, 6) hold their normals already",
        )),
        (_, None) => Err(PyValueError::new_err(
            "normals: required with points of shape (n, 3): each point needs its outward surface normal",
        )),
        (_, Some(n)) => {
            let n = rows(n, "normals", &[3])?;
            if n.nrows() != p.nrows() {
                return Err(PyValueError::new_err(format!(
                    "normals: {} rows for {} points",
                    n.nrows(),
                    p.nrows()
                )));
            }
            Ok(numpy::ndarray::concatenate![numpy::ndarray::Axis(1), p, n])
        }
    }
}

#[pymethods]
impl Path {
    /// A path from arrays: `points` (n, 3) positions in F0 with `normals` (n, 3) outward
    /// normals, or `points` (n, 6) as x,y,z,nx,ny,nz rows; optional `axes` (n, 3), the spray
    /// ellipse's long axis; optional `strokes` (n,), whole-number stroke labels in path order;
    /// `units` `"mm"` (default) or `"m"`. The rules are the CSV path format's; an error names
    /// the row (0-based).
    #[staticmethod]
    #[pyo3(signature = (points, normals=None, axes=None, strokes=None, units="mm"))]
    fn from_arrays(
        points: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        axes: Option<&Bound<'_, PyAny>>,
        strokes: Option<&Bound<'_, PyAny>>,
        units: &str,
    ) -> PyResult<Path> {
        let unit = match units_of(Some(units))? {
            Some(UnitsArg::M) => Units::Metres,
            _ => Units::Millimetres,
        };
        let p = positions_and_normals(points, normals)?;
        let n = p.nrows();
        let axes = axes.map(|a| rows(a, "axes", &[3])).transpose()?;
        if let Some(a) = axes.as_ref().filter(|a| a.nrows() != n) {
            let msg = format!("axes: {} rows for {n} points", a.nrows());
            return Err(PyValueError::new_err(msg));
        }
        let strokes = strokes.map(|s| labels(s, "strokes", n)).transpose()?;
        let text = csv_of(&p, axes.as_ref(), strokes.as_deref());
        let file = parse_path_text(&text, unit).map_err(|e| match e.line {
            0 | 1 => PyValueError::new_err(format!("points: {}", e.message)),
            line => PyValueError::new_err(format!("points: row {}: {}", line - 2, e.message)),
        })?;
        Ok(Path {
            name: FROM_ARRAYS.into(),
            read: Arc::new(SegmentFile {
                file,
                is_pcd: false,
                csv_text: Some(text),
            }),
        })
    }

    /// The points' positions in F0, (n, 3), mm.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.columns(py, |f| f.translation.vector)
    }

    /// The outward surface normals (the frames' z axes), (n, 3).
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.columns(py, |f| f.rotation.matrix().column(2).into_owned())
    }

    /// The spray ellipse's long axes (the frames' x axes), (n, 3).
    #[getter]
    fn axes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.columns(py, |f| f.rotation.matrix().column(0).into_owned())
    }

    /// The stroke of each point, numbered 0, 1, ... in path order.
    #[getter]
    fn strokes(&self) -> Vec<usize> {
        self.read.file.points.iter().map(|p| p.stroke).collect()
    }

    /// The file it was read from, or `<arrays>`.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    fn __len__(&self) -> usize {
        self.read.file.points.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "basepos.Path({:?}, {} points)",
            self.name,
            self.read.file.points.len()
        )
    }
}

impl Path {
    /// One 3-vector of each point's frame, as an (n, 3) array.
    fn columns<'py>(
        &self,
        py: Python<'py>,
        of: impl Fn(&basepos_kinematics::Pose) -> nalgebra::Vector3<f64>,
    ) -> Bound<'py, PyArray2<f64>> {
        let pts = &self.read.file.points;
        let v: Vec<_> = pts.iter().map(|p| of(&p.frame)).collect();
        PyArray2::from_owned_array(py, Array2::from_shape_fn((v.len(), 3), |(i, j)| v[i][j]))
    }
}
