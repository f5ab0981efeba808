#!/usr/bin/env bash
# The booth benchmarks (docs/booth.md, "Speed"): the example booths, and the two- and four-robot
# booths on a finer car (about 2,500 poses, written by gen-booth --fine into target/), each
# planned 5 times; prints the poses painted and the median wall time of `basepos booth` (or its
# error).
# Usage: tools/bench-booth.sh
set -uo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p basepos -p basepos-tools
fine=target/bench-booth
mkdir -p $fine
target/release/gen-booth $fine/car --fine >/dev/null
cp data/booths/car_two_robots.toml data/booths/car_four_robots.toml $fine/
run() {
  local file=$1 times=() out
  if ! out=$(target/release/basepos booth "$file" --quiet --format json 2>&1); then
    echo "$file: $(echo "$out" | tail -1)"; return
  fi
  local poses=$(echo "$out" | jq '[.robots[].stations[].runs[] | .last - .first + 1] | add')
  for _ in 1 2 3 4 5; do
    times+=("$( { /usr/bin/time -f "%e" target/release/basepos booth "$file" --quiet --format json >/dev/null; } 2>&1 | tail -1)")
  done
  local median=$(printf '%s\n' "${times[@]}" | sort -n | sed -n 3p)
  echo "$file: $poses poses, cycle $(echo "$out" | jq '.cycle_s | . * 100 | round / 100') s, median $median s"
}
for f in data/booths/car_two_robots.toml data/booths/car_four_robots.toml $fine/car_two_robots.toml $fine/car_four_robots.toml; do
  run $f
done
