//! Helpers shared by the end-to-end tests: the binary, the repository's files, a small map and
//! temporary files. Each test file uses some of them.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn repo(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

pub fn test_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("basepos-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary with its default map folder inside the test's temporary folder.
pub fn basepos(args: &[&str]) -> Output {
    basepos_with(args, &[])
}

/// [`basepos`] with more environment variables.
pub fn basepos_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_basepos"))
        .args(args)
        .env("BASEPOS_MAP_DIR", test_dir().join("cache"))
        .envs(env.iter().copied())
        .output()
        .expect("runs")
}

/// `basepos map build` of a small map (coarse resolution, same guarantee) to `out`.
pub fn build_small_map(out: &str) -> Output {
    basepos(&[
        "map",
        "build",
        "--out",
        out,
        "--cell-mm",
        "80",
        "--direction-cells",
        "16",
        "--arm-step-deg",
        "2",
        "--wrist-step-deg",
        "4",
    ])
}

/// A small map (coarse resolution, same guarantee), built once per test run.
pub fn small_map() -> String {
    static MAP: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    MAP.get_or_init(|| {
        let out = test_dir()
            .join("small.bpmap")
            .to_string_lossy()
            .into_owned();
        let o = build_small_map(&out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    })
    .clone()
}

pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}: {}{}",
        out.status,
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// Whether a run answered (feasible, exit 0, or infeasible, exit 1) rather than failed.
pub fn answered(out: &Output) -> bool {
    matches!(out.status.code(), Some(0 | 1))
}

/// The JSON answer of a run that answered, feasible or not (exit 0 or 1).
pub fn json_answer(out: &Output) -> serde_json::Value {
    assert!(answered(out), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// The JSON answer of a run that answered "infeasible" (exit 1).
pub fn json_infeasible(out: &Output) -> serde_json::Value {
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

pub fn tmp(name: &str, text: &str) -> String {
    let p = test_dir().join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// The default map's cache location (`basepos map path`), seeded with the small map so that
/// the README's first command runs as it does once its map is cached.
pub fn seed_default_map() {
    static SEEDED: std::sync::OnceLock<()> = std::sync::OnceLock::new();
    SEEDED.get_or_init(|| {
        let out = basepos(&["map", "path"]);
        assert!(out.status.success());
        let path = PathBuf::from(String::from_utf8(out.stdout).unwrap().trim());
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::copy(small_map(), &path).unwrap();
    });
}

/// The bundled robot with q2 and q3 narrowed (20..40 and -10..10 degrees), written to `name`:
/// its map builds in a moment, for tests of the map cache.
pub fn narrow_robot(name: &str) -> String {
    let robot = std::fs::read_to_string(repo("data/robots/irb5500.toml")).unwrap();
    let narrow = robot
        .replacen("q2 = [-65.0, 150.0]", "q2 = [20.0, 40.0]", 1)
        .replacen("q3 = [-70.0, 70.0]", "q3 = [-10.0, 10.0]", 1);
    tmp(name, &narrow)
}

/// Makes a FIFO (a named pipe) at `path`.
pub fn mkfifo(path: &std::path::Path) {
    let made = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(made.success(), "mkfifo {}", path.display());
}

/// The points of a CSV path file of `x,y,z,nx,ny,nz,...` rows (the repository's examples):
/// (position, normal) per pose.
pub fn path_points(path: &str) -> Vec<(nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (
                nalgebra::Vector3::new(v[0], v[1], v[2]),
                nalgebra::Vector3::new(v[3], v[4], v[5]),
            )
        })
        .collect()
}
