#!/usr/bin/env bash
# Medians of whole `basepos` runs on long paths (issue: paths as generators write them):
# a 2,116-pose wall (default grid: 134 feasible bases; --grid 20,40,20: 529) and the worst case
# of `check` (2,000 poses, every run one pose).
# Usage: tools/bench-long.sh [RUNS]   (builds the release binary and the default map first)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
cargo build --release -q -p basepos
bin=target/release/basepos
$bin plan data/paths/scenario1_flat_1800.csv >/dev/null   # builds and caches the map if missing
median() {
  local label=$1; shift
  local times=()
  for _ in $(seq 1 "$runs"); do
    local s e
    s=$(date +%s%N); "$@" >/dev/null 2>&1 || true; e=$(date +%s%N)
    times+=($(( (e - s) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk -v l="$label" -v n="$runs" '{a[NR]=$1} END {printf "%-52s median %8.1f ms over %d runs\n", l, a[int((NR+1)/2)]/1000, n}'
}
median "plan wall_2116_40mm (default grid)" $bin plan data/paths/wall_2116_40mm.csv
median "plan wall_2116_40mm (--grid 20,40,20)" $bin plan data/paths/wall_2116_40mm.csv --grid 20,40,20
median "plan raster_2116_40mm (default grid)" $bin plan data/paths/raster_2116_40mm.csv
median "check check_worst_2000 (every run one pose)" $bin check data/paths/check_worst_2000.csv
median "cover scenario4_flat_3500" $bin cover data/paths/scenario4_flat_3500.csv
median "cover panel_3200x2400 (330 poses)" $bin cover data/paths/panel_3200x2400.csv
median "cover panel_3200x2400_2000 (2,000 poses)" $bin cover data/paths/panel_3200x2400_2000.csv
median "cover blade_2600_two_faces.pcd (targets)" $bin cover data/paths/blade_2600_two_faces.pcd --spray round
median "check panel_3200x2400_2000" $bin check data/paths/panel_3200x2400_2000.csv
