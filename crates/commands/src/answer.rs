//! The answers of `plan`, `check` and `cover` for a loaded segment (method sections 2, 4-7, 10, 11 and
//! 14): the options that shape them beyond the segment's, the planner called once, and the
//! JSON of `docs/json.md`.

use anyhow::{Result, bail};
use basepos_planner::check::{SegmentCheck, check};
use basepos_planner::cover::{Cover, CoverSettings, cover};
pub use basepos_planner::moving::MovingCover;
use basepos_planner::moving::{MovingPlan, PassMotion, moving_cover, plan_moving};
use basepos_planner::plan::{
    Assessed, Plan, RankBy, Refined, SearchSpace, SpeedSettings, evaluate_base, refine,
};
use basepos_planner::speed::SpeedProfile;
use basepos_planner::{Prefilter, Track, plan};
use clap::Args;
use nalgebra::Vector3;

use crate::options::{SegmentArgs, SpeedArg, count, numbers};
use crate::output::{CoverOut, GivenBaseOut, MovingOut, PlanOut, RefinedOut, joints_deg, to_json};
use crate::segment::Segment;
use crate::text::{given_base_text, moving_text, plan_text, refined_text};

/// The options of `plan` that shape its answer (the CLI adds the files it writes).
#[derive(Args)]
pub struct PlanOptions {
    /// Plain search without the reachability map.
    #[arg(long, conflicts_with = "map")]
    pub no_map: bool,
    /// How many ranked entries to print (each with its gun speed).
    #[arg(long, default_value = "10", value_parser = count, allow_negative_numbers = true)]
    pub top: usize,
    /// Also list every candidate with its status.
    #[arg(long)]
    pub all: bool,
    #[allow(missing_docs)] // clap shows a flattened group's own options, not this field.
    #[command(flatten)]
    pub speed: SpeedArg,
    /// Rank the feasible bases by xi* (the paper's) or by the deviation of the gun speed (then
    /// xi*).
    #[arg(long, value_enum, default_value = "xi")]
    pub rank_by: RankByArg,
    /// Evaluate this one base position (F0, mm; optionally turned by YAW degrees about z)
    /// instead of the grid: feasible or why not, its criteria, and with `--grid` or
    /// `--candidates` its xi* against that set's feasible bases.
    #[arg(long, value_name = "X,Y,Z[,YAW]", allow_hyphen_values = true)]
    pub base: Option<String>,
    /// Refine the best base between the candidates: a local search from the best few over the
    /// position (and the yaw, with a yaw range or `face`), scored against the grid's
    /// normalisation (docs/method.md section 14). The track, module and report are the refined
    /// base's; the grid's best is reported beside it.
    #[arg(long, conflicts_with = "base")]
    pub refine: bool,
    #[allow(missing_docs)] // clap shows a flattened group's own options, not this field.
    #[command(flatten)]
    pub motion: crate::motion_args::MotionArgs,
}

/// `--rank-by`.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum RankByArg {
    /// xi*, the paper's ranking.
    Xi,
    /// The time-weighted deviation of the gun speed, then xi*.
    Speed,
}

impl PlanOptions {
    /// The segment's speed settings with this plan's speed, run-up and ranking.
    pub fn speed_settings(&self, base: SpeedSettings) -> Result<SpeedSettings> {
        self.speed.settings(SpeedSettings {
            profiled: self.top,
            rank_by: match self.rank_by {
                RankByArg::Xi => RankBy::Xi,
                RankByArg::Speed => RankBy::Speed,
            },
            ..base
        })
    }

    /// Whether the answer searches a candidate set (and so may use the map): always without
    /// `--base`; with it, when a grid, a candidate set or a yaw is given to score it against.
    pub fn searches(&self, segment: &SegmentArgs) -> bool {
        self.base.is_none()
            || segment.grid.is_some()
            || segment.candidates != "cone"
            || segment.yaw.is_some()
    }

    /// `--base X,Y,Z[,YAW]`: a position in mm and, when given, a yaw in degrees.
    pub fn base_and_yaw(&self) -> Result<Option<(Vector3<f64>, Option<f64>)>> {
        let Some(text) = &self.base else {
            return Ok(None);
        };
        if text.split(',').count() == 4 {
            let [x, y, z, yaw] = numbers::<4>(text, "base")?;
            if yaw.abs() > 360.0 {
                bail!("--base {text}: yaw {yaw} deg is beyond +-360");
            }
            return Ok(Some((Vector3::new(x, y, z), Some(yaw))));
        }
        let [x, y, z] = numbers::<3>(text, "base")?;
        Ok(Some((Vector3::new(x, y, z), None)))
    }
}

/// What `plan` answered.
pub enum PlanAnswer {
    /// The candidate set searched and ranked; with `--refine`, the refined base (none when no
    /// base is feasible) and the refinement's wall time, ms.
    Searched {
        /// The ranked search.
        plan: Plan,
        /// The refinement, when asked.
        refined: Option<(Option<Refined>, f64)>,
    },
    /// One given base (`--base`), scored against the set's feasible bases when one is given.
    Given {
        /// The base's verdict, track and criteria.
        given: Assessed,
        /// Its position in F0, mm.
        base_mm: Vector3<f64>,
        /// Its yaw about F0's z axis, degrees.
        yaw_deg: f64,
        /// The set it is scored against.
        grid: Option<Plan>,
    },
    /// A moving pass (`--moving`, `--conveyor`): every candidate's pass, ranked.
    Moving(MovingPlan),
}

/// The planned base: position (mm), yaw (degrees), track and gun speed.
pub type Planned<'a> = (&'a Vector3<f64>, f64, &'a Track, Option<&'a SpeedProfile>);

/// Plans `seg` (read with the options `a`) with the options `o`; `prefilter` serves the search
/// (see [`PlanOptions::searches`]).
pub fn plan_answer(
    a: &SegmentArgs,
    seg: &Segment,
    o: &PlanOptions,
    prefilter: Option<&dyn Prefilter>,
) -> Result<PlanAnswer> {
    if let Some(motion) = o.motion.motion(seg)? {
        if o.base.is_some() || o.refine {
            bail!(
                "--moving and --conveyor plan every candidate's pass; they go without --base and --refine"
            );
        }
        let moving = plan_moving(&seg.model, &seg.points, &seg.settings, prefilter, &motion)?;
        return Ok(PlanAnswer::Moving(moving));
    }
    let search = || search_plan(seg, prefilter);
    let Some((base_mm, given_yaw)) = o.base_and_yaw()? else {
        let plan = search();
        let refined = o.refine.then(|| {
            let t = std::time::Instant::now();
            let r = refine(&seg.model, &seg.points, &seg.settings, &plan);
            (r, t.elapsed().as_secs_f64() * 1e3)
        });
        return Ok(PlanAnswer::Searched { plan, refined });
    };
    let yaw_deg = match given_yaw {
        Some(y) => y,
        None => given_base_yaws(seg, a.yaw.is_some())(base_mm).map_err(|e| {
            anyhow::anyhow!(
                "--base {} --yaw {}: {e}: give it as --base X,Y,Z,YAW",
                o.base.as_deref().unwrap_or_default(),
                a.yaw.as_deref().unwrap_or_default()
            )
        })?,
    };
    let grid = o.searches(a).then(search);
    let turned = seg.model.with_base_yaw(yaw_deg);
    let given = evaluate_base(&turned, &seg.points, &seg.settings, &base_mm, grid.as_ref());
    Ok(PlanAnswer::Given {
        given,
        base_mm,
        yaw_deg,
        grid,
    })
}

/// The candidate set of `seg` searched and ranked, as `plan` does without `--base` or
/// `--refine` (each path of a batch).
pub fn search_plan(seg: &Segment, prefilter: Option<&dyn Prefilter>) -> Plan {
    plan(&seg.model, &seg.points, &seg.settings, prefilter)
}

/// Whether `seg` fits one base, and if not, how to cut it (`basepos check`, method section 9).
pub fn check_answer(seg: &Segment, prefilter: Option<&dyn Prefilter>) -> SegmentCheck {
    check(&seg.model, &seg.points, &seg.settings, prefilter)
}

/// A yaw rule (`MIN,MAX,STEP`) that gives one given base several yaws (how many).
#[derive(Debug, thiserror::Error)]
#[error("the yaw rule gives a base {0} yaws, and a given base has one")]
pub struct SeveralYaws(pub usize);

/// The yaw (degrees) of a base given without one, as a function of its position: 0 without a
/// yaw rule, else the one yaw the rule of `seg`'s settings gives it (`face` turns it toward the
/// surface's centre). The path's grid is found once, for any number of bases.
pub fn given_base_yaws(
    seg: &Segment,
    has_yaw_rule: bool,
) -> impl Fn(Vector3<f64>) -> std::result::Result<f64, SeveralYaws> + use<> {
    let rule = has_yaw_rule.then(|| SearchSpace::yaws_at(&seg.model, &seg.points, &seg.settings));
    move |base_mm| match rule.as_ref().map(|yaws| yaws(base_mm)).as_deref() {
        None => Ok(0.0),
        Some([y]) => Ok(*y),
        Some(several) => Err(SeveralYaws(several.len())),
    }
}

impl PlanAnswer {
    /// The base it plans, when one is feasible: the refined base with `--refine`, else the
    /// best candidate, or the given base. The files written (`--rapid`, `--joints-out`,
    /// `--report`) are this base's.
    pub fn planned(&self) -> Option<Planned<'_>> {
        match self {
            PlanAnswer::Searched {
                refined: Some((Some(r), _)),
                ..
            } => Some((&r.position_mm, r.yaw_deg, &r.track, r.speed.as_ref())),
            PlanAnswer::Searched { plan, .. } | PlanAnswer::Moving(MovingPlan { plan, .. }) => {
                plan.best().map(|b| {
                    let t = &b.feasible.track;
                    let c = &b.candidate;
                    (&c.position_mm, c.yaw_deg, t, b.feasible.speed.as_ref())
                })
            }
            PlanAnswer::Given {
                given,
                base_mm,
                yaw_deg,
                ..
            } => given
                .track
                .as_ref()
                .ok()
                .map(|t| (base_mm, *yaw_deg, t, given.speed.as_ref())),
        }
    }

    /// The answer as `basepos plan --format text` prints it: the ranking (with the refined base
    /// after it), or the given base's verdict and criteria.
    pub fn text(&self, seg: &Segment, o: &PlanOptions) -> String {
        let cell = seg.settings.cell.as_deref();
        match self {
            PlanAnswer::Searched { plan, refined } => {
                let extra = refined
                    .as_ref()
                    .map_or(String::new(), |(r, ms)| refined_text(plan, r.as_ref(), *ms));
                plan_text(plan, o.top, o.all, seg) + &extra
            }
            PlanAnswer::Given {
                given,
                yaw_deg,
                grid,
                ..
            } => given_base_text(given, *yaw_deg, grid.as_ref(), cell),
            PlanAnswer::Moving(m) => plan_text(&m.plan, o.top, o.all, seg) + &moving_text(m),
        }
    }

    /// The planned pass's motion, on a moving plan.
    pub fn motion(&self) -> Option<&PassMotion> {
        match self {
            PlanAnswer::Moving(m) => m.best_motion(),
            _ => None,
        }
    }

    /// The planned base's track as `--joints-out` writes it: `t_s,pose,q1..q6` (the time the
    /// pose is painted, s, when the gun speed is known; then degrees), or none without a
    /// feasible base.
    pub fn joints_csv(&self) -> Option<String> {
        let (_, _, track, speed) = self.planned()?;
        let rail = self.motion().and_then(|m| m.rail.as_ref());
        let mut csv = String::from("t_s,pose,q1,q2,q3,q4,q5,q6");
        csv.push_str(if rail.is_some() { ",rail_mm\n" } else { "\n" });
        for (i, row) in joints_deg(track).iter().enumerate() {
            let v: Vec<String> = row.iter().map(|x| format!("{x:.6}")).collect();
            let t = speed.map_or(String::new(), |s| format!("{:.4}", s.pose_times_s[i]));
            let r = rail.map_or(String::new(), |r| format!(",{:.3}", r.rail_mm[i]));
            csv.push_str(&format!("{t},{i},{}{r}\n", v.join(",")));
        }
        Some(csv)
    }

    /// The answer as `basepos plan --format json` prints it (one line, no newline).
    pub fn json(&self, seg: &Segment, o: &PlanOptions) -> String {
        let cell = seg.settings.cell.as_deref();
        match self {
            PlanAnswer::Searched { plan, refined } => {
                let source = seg.model.axes().map(|a| a.source.as_str());
                let out = PlanOut::new(plan, o.top, o.all, source, cell)
                    .with_mesh_time(seg.mesh_ms)
                    .with_refined(
                        refined
                            .as_ref()
                            .map(|(r, ms)| r.as_ref().map(|r| RefinedOut::new(r, *ms))),
                    );
                to_json(&out)
            }
            PlanAnswer::Given {
                given,
                yaw_deg,
                grid,
                ..
            } => to_json(&GivenBaseOut::new(given, *yaw_deg, grid.as_ref(), cell)),
            PlanAnswer::Moving(m) => {
                let source = seg.model.axes().map(|a| a.source.as_str());
                let out = PlanOut::new(&m.plan, o.top, o.all, source, cell)
                    .with_mesh_time(seg.mesh_ms)
                    .with_moving(MovingOut::new(m));
                to_json(&out)
            }
        }
    }
}

/// The options of `cover` that shape its answer (the CLI adds the files it writes).
#[derive(Args)]
pub struct CoverOptions {
    /// Poses within this distance of a cut (mm) belong to both sides, for spray overlap.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub overlap: f64,
    #[allow(missing_docs)] // clap shows a flattened group's own options, not this field.
    #[command(flatten)]
    pub speed: SpeedArg,
    #[allow(missing_docs)] // clap shows a flattened group's own options, not this field.
    #[command(flatten)]
    pub motion: crate::motion_args::MotionArgs,
}

impl CoverOptions {
    /// The cover's settings, checked: a non-negative overlap.
    pub fn settings(&self) -> Result<CoverSettings> {
        if !(self.overlap.is_finite() && self.overlap >= 0.0) {
            bail!(
                "--overlap {}: must be a non-negative number of mm",
                crate::options::typed(self.overlap)
            );
        }
        Ok(CoverSettings {
            overlap_mm: self.overlap,
        })
    }
}

/// Covers `seg` with the fewest stations (`seg`'s speed settings already set from `o`).
pub fn cover_answer(
    seg: &Segment,
    o: &CoverOptions,
    prefilter: Option<&dyn Prefilter>,
) -> Result<Cover> {
    let settings = o.settings()?;
    Ok(cover(
        &seg.model,
        &seg.points,
        &seg.settings,
        &settings,
        prefilter,
    ))
}

/// The fewest moving passes of `seg` (`cover --moving`), or `None` without `--moving`.
pub fn moving_cover_answer(
    seg: &Segment,
    o: &CoverOptions,
    prefilter: Option<&dyn Prefilter>,
) -> Result<Option<MovingCover>> {
    if !o.motion.moving {
        if o.motion.conveyor.is_some() {
            bail!("cover --conveyor: a cover's passes are a rail's; give --moving with it");
        }
        return Ok(None);
    }
    if o.overlap > 0.0 {
        bail!(
            "cover --moving cuts the path into consecutive passes; --overlap is a station cover's"
        );
    }
    let motion = o.motion.motion(seg)?.expect("--moving asks for a motion");
    Ok(Some(moving_cover(
        &seg.model,
        &seg.points,
        &seg.settings,
        prefilter,
        &motion,
    )?))
}

/// The cover as `basepos cover --format json` prints it without `--out-dir`.
pub fn cover_json(found: &Cover) -> String {
    to_json(&CoverOut::new(found, &vec![None; found.stations.len()]))
}
