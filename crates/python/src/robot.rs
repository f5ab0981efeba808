//! `basepos.Robot`: a robot file (or the bundled IRB 5500) with its forward and inverse
//! kinematics (method section 3), poses as 4x4 arrays in mm.

use std::path::PathBuf;

use basepos_commands::robot::{RobotSource, load_robot};
use basepos_kinematics::{Data, Joints, Pose};
use nalgebra::{Matrix4, Rotation3, Translation3};
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{matrix4, vector};
use crate::errors::to_py;

/// A robot: the bundled IRB 5500, a robot file (TOML, docs/robot-file.md) or a URDF
/// (docs/urdf.md).
#[pyclass(frozen, module = "basepos")]
pub struct Robot {
    /// Its file and URDF options (no file for the bundled robot).
    pub source: RobotSource,
    /// Its model.
    pub model: basepos_kinematics::Robot,
}

/// A 4x4 homogeneous matrix as a pose, checked: finite, a rotation block within 1e-6 of
/// orthonormal, bottom row 0 0 0 1.
fn pose_of(m: &Matrix4<f64>, name: &str) -> PyResult<Pose> {
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    let off = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max();
    let bottom = m.fixed_view::<1, 4>(3, 0);
    if off > 1e-6
        || (bottom - nalgebra::RowVector4::new(0.0, 0.0, 0.0, 1.0))
            .abs()
            .max()
            > 1e-9
    {
        return Err(PyValueError::new_err(format!(
            "{name}: not a rigid transform (a rotation block and a bottom row 0 0 0 1)"
        )));
    }
    if r.determinant() < 0.0 {
        return Err(PyValueError::new_err(format!(
            "{name}: its rotation block is a reflection"
        )));
    }
    let t = Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]);
    Ok(Pose::from_parts(t, Rotation3::from_matrix_unchecked(r)))
}

#[pymethods]
impl Robot {
    /// The bundled IRB 5500 (`path=None`), the robot file at `path`, or a URDF with its
    /// `overlay` file and `flange_link`.
    #[new]
    #[pyo3(signature = (path=None, overlay=None, flange_link=None))]
    fn new(
        py: Python<'_>,
        path: Option<PathBuf>,
        overlay: Option<PathBuf>,
        flange_link: Option<String>,
    ) -> PyResult<Robot> {
        let source = RobotSource {
            robot: path,
            robot_overlay: overlay,
            flange_link,
            ..RobotSource::default()
        };
        let model = py.detach(|| load_robot(&source)).map_err(to_py)?;
        Ok(Robot { source, model })
    }

    /// The TCP pose (or the flange's, with `flange=True`) in the robot frame F1 for joint values
    /// `q_deg` (6, degrees), as a 4x4 array in mm.
    #[pyo3(signature = (q_deg, flange=false))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q_deg: &Bound<'py, PyAny>,
        flange: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = vector::<6>(q_deg, "q_deg")?;
        let q = Joints::from_iterator(q.iter().map(|d| d.to_radians()));
        let pose = match flange {
            true => self.model.flange(&q),
            false => self.model.tcp(&q),
        };
        let m = pose.to_homogeneous();
        Ok(PyArray2::from_owned_array(
            py,
            numpy::ndarray::Array2::from_shape_fn((4, 4), |(i, j)| m[(i, j)]),
        ))
    }

    /// Every IK branch within the joint limits for a TCP pose (or a flange pose, with
    /// `flange=True`) in F1, a 4x4 array in mm: an (n, 6) array of joint values, degrees.
    #[pyo3(signature = (pose, flange=false))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        flange: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = matrix4(pose, "pose")?;
        let target = pose_of(&m, "pose")?;
        let target = match flange {
            true => target,
            false => self.model.flange_target(&target),
        };
        let solutions = self.model.ik_all(&target, &mut Data::default());
        let rows = solutions.as_slice();
        Ok(PyArray2::from_owned_array(
            py,
            numpy::ndarray::Array2::from_shape_fn((rows.len(), 6), |(i, j)| {
                rows[i].joints[j].to_degrees()
            }),
        ))
    }

    /// The robot file it was read from (`None` for the bundled IRB 5500).
    #[getter]
    fn path(&self) -> Option<String> {
        self.source.robot.as_ref().map(|f| f.display().to_string())
    }

    fn __repr__(&self) -> String {
        let mut args = Vec::new();
        if let Some(f) = &self.source.robot {
            args.push(format!("{:?}", f.display().to_string()));
        }
        if let Some(o) = &self.source.robot_overlay {
            args.push(format!("overlay={:?}", o.display().to_string()));
        }
        if let Some(l) = &self.source.flange_link {
            args.push(format!("flange_link={l:?}"));
        }
        format!("basepos.Robot({})", args.join(", "))
    }
}
