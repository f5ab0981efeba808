#!/usr/bin/env bash
# The painting-on-the-move benchmarks (docs/moving.md, "Speed"): the car side's moving pass on
# its 6 m rail (5 runs), and a 20,020-pose raster (a 9.6 m x 1.3 m wall, 52 strokes of 385 points
# 25 mm apart, written into target/) on a 10 m rail (3 runs); prints each one's median wall time
# of `basepos plan --moving` and what the pass did.
# Usage: tools/bench-moving.sh
set -uo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p basepos
dir=target/bench-moving
mkdir -p $dir
python3 - > $dir/wall_20020.csv <<'PY'
print("# A 9.6 m x 1.3 m wall facing -y at y = 0: 52 strokes x 385 points, 25 mm apart (tools/bench-moving.sh).")
print("x,y,z,nx,ny,nz,ax,ay,az,stroke")
for k in range(52):
    z = 400.0 + 25.0 * k
    for i in range(385):
        s = -4800.0 + 25.0 * i
        x = s if k % 2 == 0 else -s
        print(f"{x:.3f},0.000,{z:.3f},0,-1,0,0,0,1,{k}")
PY
run() {
  local runs=$1 name=$2; shift 2
  local times=() out
  if ! out=$(target/release/basepos plan "$@" --format json 2>/dev/null); then
    echo "$name: $(echo "$out" | jq -c '.moving.breaks[0]')"; return
  fi
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%e" -o $dir/time.txt target/release/basepos plan "$@" --format json >/dev/null 2>&1
    times+=("$(tail -1 $dir/time.txt)")
  done
  local median=$(printf '%s\n' "${times[@]}" | sort -n | sed -n "$(( (runs + 1) / 2 ))p")
  echo "$name: $(echo "$out" | jq -c '{poses: (.best.t_s | length), duration_s: (.moving.best.duration_s | . * 100 | round / 100), rail_travel_mm: (.moving.best.rail_travel_mm | round), plan_ms: (.timing_ms.total | round)}'), median $median s"
}
run 5 "car side, 6 m rail" data/paths/car_side_4500x1000.csv --candidates=rail:-3000,-1500,0,3000,-1500,0,100 --yaw face --moving
run 3 "20,020-pose wall, 10 m rail" $dir/wall_20020.csv --candidates=rail:-5000,-1500,0,5000,-1500,0,100 --yaw face --moving
