#!/usr/bin/env bash
# Medians of whole `basepos` runs on long paths and covers: a 2,116-pose wall (default grid: 134
# feasible bases; --grid 20,40,20: 529), the worst case of `check` (2,000 poses, every run one
# pose), and `cover` of scenario 4, the 3.2 m x 2.4 m panel (330 and 2,000 poses) and a blade.
# Usage: tools/bench-long.sh [RUNS]   (builds the release binary and the default map first)
set -euo pipefail
runs=${1:-5}
source "$(dirname "$0")/bench-lib.sh"
median "plan wall_2116_40mm (default grid)" $bin plan data/paths/wall_2116_40mm.csv
median "plan wall_2116_40mm (--grid 20,40,20)" $bin plan data/paths/wall_2116_40mm.csv --grid 20,40,20
median "plan raster_2116_40mm (default grid)" $bin plan data/paths/raster_2116_40mm.csv
median "check check_worst_2000 (every run one pose)" $bin check data/paths/check_worst_2000.csv
median "cover scenario4_flat_3500" $bin cover data/paths/scenario4_flat_3500.csv
median "cover panel_3200x2400 (330 poses)" $bin cover data/paths/panel_3200x2400.csv
median "cover panel_3200x2400_2000 (2,000 poses)" $bin cover data/paths/panel_3200x2400_2000.csv
median "cover blade_2600_two_faces.pcd (targets)" $bin cover data/paths/blade_2600_two_faces.pcd --spray round
median "check panel_3200x2400_2000" $bin check data/paths/panel_3200x2400_2000.csv
