#!/usr/bin/env bash
# Renders `--report` files in headless Chromium (installed from Debian by this script when
# missing) and writes PNG screenshots of the 3-D view and of the plots into docs/:
#   docs/report-door-view.png, docs/report-door-plots.png   (plan of a vertical panel, part, wall)
#   docs/report-scenario1-view.png, docs/report-scenario1-plots.png   (plan with meshes)
#   docs/report-scenario4-cover-view.png, docs/report-scenario4-cover-plots.png
# Usage: tools/report-screenshots.sh   (from the repository root)
set -euo pipefail
if ! command -v chromium >/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
cargo build --release -q -p basepos
bin=target/release/basepos
out=$(mktemp -d)
$bin plan data/paths/door_panel_1200x800.csv --part data/parts/door_panel.stl \
    --obstacle data/parts/door_booth_wall.stl --report "$out/door.html" >/dev/null
$bin plan data/paths/scenario1_flat_1800.csv --part data/parts/scenario1_plate.stl \
    --part data/parts/car_body_box.stl --obstacle data/parts/booth_wall.stl \
    --report "$out/scenario1.html" >/dev/null
$bin cover data/paths/scenario4_flat_3500.csv --part data/parts/scenario4_plate.stl \
    --report "$out/scenario4-cover.html" >/dev/null || true   # exit 1: more than one station
shoot() { # html fragment png height
    chromium --headless=new --no-sandbox --disable-gpu --hide-scrollbars \
        --window-size=1200,"$4" --virtual-time-budget=3000 \
        --screenshot="$3" "file://$1$2" >/dev/null 2>&1
    echo "wrote $3"
}
for name in door scenario1 scenario4-cover; do
    shoot "$out/$name.html" "#only-view-section" "docs/report-$name-view.png" 840
    shoot "$out/$name.html" "#only-plots" "docs/report-$name-plots.png" 1850
done
