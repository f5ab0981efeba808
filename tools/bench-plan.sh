#!/usr/bin/env bash
# Median wall time of whole `basepos` runs (the numbers quoted in the issues' notes).
# Usage: tools/bench-plan.sh [RUNS]   (builds the release binary and the default map first)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-11}
cargo build --release -q -p basepos
bin=target/release/basepos
$bin plan data/paths/scenario1_flat_1800.csv >/dev/null   # builds and caches the map if missing
median() {
  local label=$1; shift
  local times=()
  for _ in $(seq 1 "$runs"); do
    local s e
    s=$(date +%s%N); "$@" >/dev/null || true; e=$(date +%s%N)
    times+=($(( (e - s) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk -v l="$label" -v n="$runs" '{a[NR]=$1} END {printf "%-44s median %8.1f ms over %d runs\n", l, a[int((NR+1)/2)]/1000, n}'
}
for s in 1 2 3 4; do
  f=$(ls data/paths/scenario${s}_*.csv)
  median "plan scenario $s (map)" $bin plan "$f"
  median "plan scenario $s (--no-map)" $bin plan "$f" --no-map
done
median "check scenario 1 (feasible verdict)" $bin check data/paths/scenario1_flat_1800.csv
median "check scenario 4 (verdict and full cut)" $bin check data/paths/scenario4_flat_3500.csv
