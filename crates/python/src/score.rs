//! `basepos.score_bases`: many given bases scored at once, each as `basepos plan --base` scores
//! it (method sections 4-6: its track or why it has none, and the raw criteria xi1..xi3), in
//! parallel in Rust.

use basepos_commands::output::{FailureOut, name_of};
use basepos_planner::plan::evaluate_bases;
use basepos_planner::{Failure, Track};
use nalgebra::Vector3;
use numpy::ndarray::{Array1, Array2};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::rows;
use crate::{Input, PlanCall, detached, options};
use basepos_commands::answer::given_base_yaws;
use basepos_commands::segment::Segment;

/// The most bases one call scores: its answer and the tracks it computes stay well under a
/// gigabyte (10^6 bases, about 100 bytes each in the answer).
const MAX_BASES: usize = 1_000_000;

/// Bases scored between two checks for Ctrl-C (about a tenth of a second on two cores).
const CHUNK_BASES: usize = 2048;

/// One base's verdict: its criteria when feasible, else the failing pose and rule.
enum Verdict {
    /// Feasible, with [xi1, xi2, xi3].
    Feasible(Vec<f64>),
    /// Infeasible at this pose (`None`: a pedestal collision, no pose) by this rule.
    Infeasible(Option<usize>, String),
}

/// The verdict of `plan --base` as its JSON gives it.
fn verdict_of(failure: &FailureOut) -> Verdict {
    Verdict::Infeasible(failure.pose, name_of(&failure.reason))
}

/// Scores each base of `bases`, an (m, 3) array of positions in F0 (mm) or (m, 4) with a yaw
/// in degrees, for the path `path`, with the options `plan` takes (but `base` and `refine`);
/// `yaw=` turns (m, 3) bases by its rule (`"face"`, or one angle), as `plan --base X,Y,Z --yaw`.
/// Returns a dict of arrays: `feasible` (m,) bool; `pose` (m,) int, the failing pose (0-based;
/// -1 when feasible or when no pose is to blame); `reason` (m,) str, the rule it breaks ("" when
/// feasible); `xi` (m, 3) float, the raw criteria (NaN when infeasible).
#[pyfunction]
#[pyo3(signature = (path, bases, **options))]
pub fn score_bases<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    bases: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let bases = rows(bases, "bases", &[3, 4])?;
    let input = Input::of(path)?;
    let call: PlanCall = options::parse(&input.words("plan", options)?)?;
    if call.plan.base.is_some() || call.plan.refine {
        return Err(PyValueError::new_err(
            "base, refine: score_bases takes its bases from `bases`; plan() takes these",
        ));
    }
    if let Some(row) =
        (0..bases.nrows()).find(|&i| bases.ncols() == 4 && bases[[i, 3]].abs() > 360.0)
    {
        let msg = format!(
            "bases: row {row}: yaw {} deg is beyond +-360",
            bases[[row, 3]]
        );
        return Err(PyValueError::new_err(msg));
    }
    let yaw_rule = call.segment.yaw.is_some();
    if yaw_rule && bases.ncols() == 4 {
        return Err(PyValueError::new_err(
            "yaw: the bases carry their own yaws (column 4); give yaw= only with (m, 3) bases",
        ));
    }
    if bases.nrows() > MAX_BASES {
        let msg = format!(
            "bases: {} rows; score_bases takes at most {MAX_BASES} at once (call it in chunks)",
            bases.nrows()
        );
        return Err(PyValueError::new_err(msg));
    }
    let (seg, given) = detached(py, |notes| {
        let mut seg = input.segment(&call.segment, notes)?;
        seg.settings.speed = call.plan.speed_settings(seg.settings.speed)?;
        let given = given_bases(&seg, &bases, yaw_rule)?;
        Ok((seg, given))
    })?;
    let cell = seg.settings.cell.as_deref();
    let verdict = |t: &Result<Track, Failure>| match t {
        Ok(t) => Verdict::Feasible(t.xi.values().to_vec()),
        Err(f) => verdict_of(&FailureOut::new(f, cell)),
    };
    // In chunks, so that Ctrl-C (a KeyboardInterrupt) acts between them, not at the end.
    let mut verdicts = Vec::with_capacity(given.len());
    for chunk in given.chunks(CHUNK_BASES) {
        let tracks = py.detach(|| evaluate_bases(&seg.model, &seg.points, &seg.settings, chunk));
        verdicts.extend(tracks.iter().map(verdict));
        py.check_signals()?;
    }
    answer(py, &verdicts)
}

/// The bases of the rows of `bases`, each with its yaw: column 4, else the one yaw the yaw
/// rule gives it (with `yaw=`), else 0.
fn given_bases(
    seg: &Segment,
    bases: &Array2<f64>,
    yaw_rule: bool,
) -> anyhow::Result<Vec<(Vector3<f64>, f64)>> {
    let yaw_at = given_base_yaws(seg, yaw_rule);
    let base = |(row, b): (usize, numpy::ndarray::ArrayView1<f64>)| {
        let position = Vector3::new(b[0], b[1], b[2]);
        let yaw = match b.get(3) {
            Some(&yaw) => yaw,
            None => yaw_at(position).map_err(|e| {
                anyhow::anyhow!("bases: row {row}: yaw: {e}: give bases a column 4")
            })?,
        };
        Ok((position, yaw))
    };
    bases.rows().into_iter().enumerate().map(base).collect()
}

/// The verdicts as the dict of arrays `score_bases` returns.
fn answer<'py>(py: Python<'py>, verdicts: &[Verdict]) -> PyResult<Bound<'py, PyDict>> {
    let m = verdicts.len();
    let feasible = Array1::from_shape_fn(m, |i| matches!(verdicts[i], Verdict::Feasible(_)));
    let pose = Array1::from_shape_fn(m, |i| match &verdicts[i] {
        Verdict::Infeasible(Some(p), _) => *p as i64,
        _ => -1,
    });
    let k = basepos_planner::criteria::CRITERIA.len();
    let xi = Array2::from_shape_fn((m, k), |(i, j)| match &verdicts[i] {
        Verdict::Feasible(xi) => xi[j],
        Verdict::Infeasible(..) => f64::NAN,
    });
    let reason: Vec<&str> = verdicts
        .iter()
        .map(|v| match v {
            Verdict::Feasible(_) => "",
            Verdict::Infeasible(_, r) => r.as_str(),
        })
        .collect();
    let out = PyDict::new(py);
    out.set_item("feasible", PyArray1::from_owned_array(py, feasible))?;
    out.set_item("pose", PyArray1::from_owned_array(py, pose))?;
    out.set_item("reason", reason)?;
    out.set_item("xi", PyArray2::from_owned_array(py, xi))?;
    Ok(out)
}
