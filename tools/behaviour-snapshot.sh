#!/usr/bin/env bash
# The planner's answers on the bundled scenarios, for a refactoring that must not change them:
# `plan --all`, `check` and `cover` as JSON, with and without the map and with meshes, each
# with its wall times removed. Usage: tools/behaviour-snapshot.sh OUT_DIR [BINARY]
# (default target/release/basepos); then `diff -r` two such folders.
set -euo pipefail
out=${1:?usage: tools/behaviour-snapshot.sh OUT_DIR [BINARY]}
bin=${2:-target/release/basepos}
cd "$(dirname "${BASH_SOURCE[0]}")/.."
mkdir -p "$out"
untimed() { jq -S 'del(.. | .timing_ms?, .mesh_load_ms?)'; }
run() {
  local name=$1; shift
  "$bin" "$@" --format json 2>/dev/null | untimed >"$out/$name.json" || true
}
for s in 1_flat_1800 2_right_1800 3_left_1800 4_flat_3500; do
  p=data/paths/scenario$s.csv
  run "plan_all_map_$s" plan "$p" --all
  run "plan_all_nomap_$s" plan "$p" --all --no-map
  run "check_$s" check "$p"
  run "cover_$s" cover "$p"
done
meshes=(--part data/parts/scenario1_plate.stl --obstacle data/parts/booth_wall.stl)
run plan_all_meshes_1 plan data/paths/scenario1_flat_1800.csv --all "${meshes[@]}"
run plan_all_meshes_nomap_1 plan data/paths/scenario1_flat_1800.csv --all --no-map "${meshes[@]}"
run check_meshes_1 check data/paths/scenario1_flat_1800.csv "${meshes[@]}"
run cover_meshes_4 cover data/paths/scenario4_flat_3500.csv --part data/parts/scenario4_plate.stl
run plan_strokes plan data/paths/raster_strokes_along.csv --all --speed 800
run cover_blade cover data/paths/blade_two_faces.pcd --spray round
run check_blade check data/paths/blade_two_faces.pcd --spray round
run plan_base plan data/paths/scenario1_flat_1800.csv --base=-1504.5,326.1,1173.6 --grid 10,20,20
ls "$out" | wc -l
