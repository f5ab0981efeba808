//! End-to-end tests of `basepos`: one test binary, a module per feature. The binary under test
//! is the package's own (`CARGO_BIN_EXE_basepos`); the workspace links once, and the small
//! map ([`util::small_map`]) is built once per run.

mod util;

mod bad_input;
mod batch;
mod booth;
mod candidates;
mod check;
mod cover;
mod fuzz_corpus;
mod hardening;
mod map;
mod meshes;
mod moving;
mod outputs;
mod path_formats;
mod plan;
mod plan_with_map;
mod report;
mod robot;
mod speed_rapid;
mod turned_cell;
mod urdf;
