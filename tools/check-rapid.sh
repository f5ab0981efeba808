#!/usr/bin/env bash
# Writes RAPID modules for the bundled examples and checks them with the `rapidchecker` Python
# package (a RAPID grammar and format checker), installed into target/pyenv from PyPI. A
# cross-check only: neither the product nor its tests need Python.
# Usage: tools/check-rapid.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p basepos
env=target/pyenv
[ -x $env/bin/python ] || python3 -m venv $env
$env/bin/pip install -q rapidchecker==0.1.5
out=target/rapid
mkdir -p $out
for f in scenario1_flat_1800 raster_strokes_along raster_strokes_travel; do
  target/release/basepos plan data/paths/$f.csv --rapid $out/$f.mod --spray symmetric --rapid-tool-load 7.5,0,0,120 >/dev/null
done
target/release/basepos plan data/paths/scenario1_flat_1800.csv --base=-1504.5,326.1,1173.6 --rapid $out/given_base.mod --rapid-tool-load 7.5 --rapid-base wobj >/dev/null
target/release/basepos plan data/paths/wall_facing_x_1200x1000.csv --yaw face --rapid $out/vehicle.mod --rapid-base wobj --rapid-tool-load 7.5 >/dev/null
target/release/basepos cover data/paths/panel_3200x2400.csv --out-dir $out/cover --rapid-tool-load 7.5 --rapid-track-axes a,-,c >/dev/null || true
target/release/basepos cover data/paths/car_side_4500x1000.csv --candidates=rail:-3000,-1500,0,3000,-1500,0,100 --yaw face --out-dir $out/rail --rapid-tool-load 7.5 >/dev/null || true
# A booth: one task per robot, with interlocks.
target/release/basepos booth data/booths/car_two_robots.toml --out-dir $out/booth --rapid-tool-load 7.5 --quiet >/dev/null
target/release/basepos booth data/booths/car_four_robots.toml --out-dir $out/booth4 --rapid-tool-load 7.5 --quiet >/dev/null
# Painting on the move: the rail along the car side (each target with its own extax), the
# passes of a slow rail, and a hood on a conveyor with the rail following it (wConveyor).
rail="--candidates=rail:-3000,-1500,0,3000,-1500,0,100 --yaw face"
target/release/basepos plan data/paths/car_side_4500x1000.csv $rail --moving --rapid $out/moving_rail.mod --rapid-tool-load 7.5 >/dev/null
target/release/basepos cover data/paths/car_side_4500x1000.csv $rail --moving --rail-speed 200 --out-dir $out/passes --rapid-tool-load 7.5 >/dev/null || true
target/release/basepos plan data/paths/hood_1400x1150.csv --candidates=rail:-1800,-6000,0,-1800,12000,0,100 --yaw face --moving --conveyor 0,100,0 --rapid $out/moving_conveyor.mod --rapid-tool-load 7.5 >/dev/null
# A raster whose strokes jump a hole: split, the gun off across the gap.
awk -F, 'NR<=3 || !($10>=6 && $10<=9 && $1>-550 && $1<550) || $1=="x"' data/paths/hood_1400x1150.csv > $out/hood_hole.csv
target/release/basepos plan $out/hood_hole.csv --no-map --rapid $out/hood_hole.mod --rapid-tool-load 7.5 2>/dev/null >/dev/null
# rapidchecker checks the files it is given (a folder: only its *.sys); it prints the errors and
# exits 1 on any. A deliberately broken copy must fail, so that a silent pass means something.
$env/bin/python -m rapidchecker $out/*.mod $out/cover/*.mod $out/rail/*.mod $out/booth/*.mod $out/booth4/*.mod $out/passes/*.mod tests/golden/*.mod
sed 's/ENDPROC/ENDPRC/' $out/scenario1_flat_1800.mod > $out/broken.txt
if $env/bin/python -m rapidchecker $out/broken.txt >/dev/null; then
  echo "rapidchecker passed a broken module: the check means nothing" >&2; exit 1
fi
echo "rapidchecker: $(ls $out/*.mod $out/cover/*.mod $out/rail/*.mod $out/booth/*.mod $out/booth4/*.mod $out/passes/*.mod tests/golden/*.mod | wc -l) modules, no error"
