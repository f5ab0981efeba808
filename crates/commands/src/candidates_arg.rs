//! `--candidates` and `--yaw`: where the robot may stand and how it is turned (docs/method.md
//! section 14), parsed and checked before any work.

use std::path::Path;

use anyhow::{Result, bail};
use basepos_outfile::escape::one_line;
use basepos_planner::PlatformBox;
use basepos_planner::candidates::{CandidateSet, MAX_SET_CANDIDATES, YawRule, read_bases};
use nalgebra::Vector3;

use crate::options::numbers;

/// Largest file of bases read, bytes.
const MAX_BASES_FILE_BYTES: u64 = 256 << 20;

/// Most yaws of a `--yaw MIN,MAX,STEP` range.
pub const MAX_YAWS: usize = 720;

/// `--candidates SET`: `cone`, `box:STEP_MM`, `rail:X1,Y1,Z1,X2,Y2,Z2,STEP_MM` or a CSV file.
pub fn candidate_set(text: &str, platform: Option<&PlatformBox>) -> Result<CandidateSet> {
    if text == "cone" {
        return Ok(CandidateSet::Cone);
    }
    if let Some(step) = text.strip_prefix("box:") {
        let [step] = numbers::<1>(step, "candidates box")?;
        let Some(region) = platform else {
            bail!(
                "--candidates box:{step}: a box grid fills the platform: give --platform XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX"
            );
        };
        return CandidateSet::lattice(*region, step)
            .map_err(|e| anyhow::anyhow!("--candidates {text}: {e}"));
    }
    if let Some(rest) = text.strip_prefix("rail:") {
        let v = numbers::<7>(rest, "candidates rail")?;
        let (from, to) = (
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        );
        return CandidateSet::rail(from, to, v[6])
            .map_err(|e| anyhow::anyhow!("--candidates {text}: {e}"));
    }
    let path = Path::new(text);
    if !path.is_file() {
        bail!(
            "--candidates {}: not `cone`, `box:STEP_MM`, `rail:X1,Y1,Z1,X2,Y2,Z2,STEP_MM`, nor a file of bases",
            one_line(text)
        );
    }
    let bytes = basepos_outfile::input::read_bounded(path, MAX_BASES_FILE_BYTES, "file of bases")
        .map_err(|e| anyhow::anyhow!("--candidates {e}"))?;
    let text = String::from_utf8(bytes)
        .map_err(|e| anyhow::anyhow!("--candidates {}: not UTF-8 text ({e})", path.display()))?;
    let rows =
        read_bases(&text).map_err(|e| anyhow::anyhow!("--candidates {}: {e}", path.display()))?;
    Ok(CandidateSet::Listed(rows))
}

/// `--yaw`: `face`, one angle, or `MIN,MAX,STEP` degrees (both ends included when the step
/// reaches them; a full turn's end, MAX = MIN + 360, is left out as the same yaw).
pub fn yaw_rule(text: Option<&str>) -> Result<YawRule> {
    let Some(text) = text else {
        return Ok(YawRule::default());
    };
    if text == "face" {
        return Ok(YawRule::Face);
    }
    let parts = text.split(',').count();
    let (min, max, step) = match parts {
        1 => {
            let [y] = numbers::<1>(text, "yaw")?;
            (y, y, 1.0)
        }
        3 => {
            let [a, b, s] = numbers::<3>(text, "yaw")?;
            (a, b, s)
        }
        _ => bail!(
            "--yaw {}: give `face`, DEG, or MIN,MAX,STEP in degrees",
            one_line(text)
        ),
    };
    if min.abs() > 360.0 || max.abs() > 360.0 || max < min {
        bail!("--yaw {text}: need -360 <= MIN <= MAX <= 360 degrees");
    }
    if step.is_nan() || step <= 0.0 {
        bail!("--yaw {text}: STEP must be a positive number of degrees");
    }
    let count = ((max - min) / step + 1e-9).floor() as usize + 1;
    if count > MAX_YAWS {
        bail!("--yaw {text}: {count} yaws; at most {MAX_YAWS}");
    }
    let full_turn = (max - min - 360.0).abs() < 1e-9;
    let yaws: Vec<f64> = (0..count)
        .map(|i| min + i as f64 * step)
        .filter(|y| !(full_turn && (y - max).abs() < 1e-9))
        .collect();
    Ok(YawRule::Each(yaws))
}

/// Refuses a set and a yaw rule whose product exceeds the planner's limit, before any work.
pub fn check_count(set: &CandidateSet, yaw: &YawRule, cone_distinct: usize) -> Result<()> {
    let per = match yaw {
        YawRule::Each(y) => y.len().max(1),
        YawRule::Face => 1,
    };
    let positions = set.positions(cone_distinct);
    let n = positions.saturating_mul(per);
    if n > MAX_SET_CANDIDATES {
        bail!(
            "{positions} positions of {} at {per} yaw(s) are {n} candidates; at most {MAX_SET_CANDIDATES} are planned (docs/limits.md)",
            set.describe()
        );
    }
    Ok(())
}

/// Whether the settings may turn a base (a yaw rule other than 0, or a listed yaw).
pub fn turns(settings: &basepos_planner::PlanSettings) -> bool {
    use basepos_planner::candidates::{CandidateSet, YawRule};
    let listed = match &settings.candidates {
        CandidateSet::Listed(rows) => rows.iter().any(|r| r.yaw_deg.is_some_and(|y| y != 0.0)),
        _ => false,
    };
    listed || settings.yaw != YawRule::default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_ranges_leave_out_the_repeated_full_turn() {
        let YawRule::Each(y) = yaw_rule(Some("-180,180,15")).unwrap() else {
            panic!()
        };
        assert_eq!(y.len(), 24);
        assert_eq!((y[0], y[23]), (-180.0, 165.0));
        assert_eq!(yaw_rule(Some("90")).unwrap(), YawRule::Each(vec![90.0]));
        assert_eq!(yaw_rule(Some("face")).unwrap(), YawRule::Face);
        for bad in ["0,10", "10,0,5", "0,10,0", "0,400,10", "x", "0,360,0.1"] {
            assert!(yaw_rule(Some(bad)).is_err(), "{bad}");
        }
    }
}
