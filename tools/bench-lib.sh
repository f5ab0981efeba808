# Shared by the benchmark drivers: builds the release binary, builds and caches the default map,
# and defines `median LABEL COMMAND...` (median wall time of $runs whole runs).
cd "$(dirname "${BASH_SOURCE[0]}")/.."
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
