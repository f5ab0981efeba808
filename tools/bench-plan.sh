#!/usr/bin/env bash
# Median wall time of whole `basepos` runs (the numbers quoted in the issues' notes).
# Usage: tools/bench-plan.sh [RUNS]   (builds the release binary and the default map first)
set -euo pipefail
runs=${1:-11}
source "$(dirname "$0")/bench-lib.sh"
for s in 1 2 3 4; do
  f=$(ls data/paths/scenario${s}_*.csv)
  median "plan scenario $s (map)" $bin plan "$f"
  median "plan scenario $s (--no-map)" $bin plan "$f" --no-map
done
median "check scenario 1 (feasible verdict)" $bin check data/paths/scenario1_flat_1800.csv
median "check scenario 4 (verdict and full cut)" $bin check data/paths/scenario4_flat_3500.csv
