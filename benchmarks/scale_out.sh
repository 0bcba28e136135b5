#!/usr/bin/env bash
# Strong scaling of `voxmatch mine` on one machine: both miners with 1 and 2 threads in one
# process and with 1 and 2 MPI ranks of one thread, on the same dataset, maps off; each figure
# the median wall time of REPEATS runs (default 3), and each output compared byte for byte
# with the one-thread run's. Also the gathered bytes per detection (the cost model's v), and
# the machine's own limit: two independent one-thread runs at once, each against itself alone
# (on a VM whose cores share caches, memory or clock, two processes do not get two cores' work).
# Prints the Markdown table of docs/scale-out.md.
#
# Usage: benchmarks/scale_out.sh [BUILD_DIR] [DATASET] [WORK_DIR]
#   BUILD_DIR  a build of voxmatch_cli (default: build)
#   DATASET    default: the paper preset, simulated into WORK_DIR/paper when missing
#   WORK_DIR   default: a new temporary folder
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=${3:-$(mktemp -d)}
data=${2:-$work/paper}
voxmatch="$build/bin/voxmatch"
mkdir -p "$work"
if [ ! -e "$data" ]; then
  "$voxmatch" simulate --preset paper --out "$data" > /dev/null
fi
mpirun="mpirun --allow-run-as-root --oversubscribe --bind-to core"
: > "$work/volume.txt"

# median of three wall times (s) of the command in "$@"
timed() {
  local times=()
  for _ in $(seq "${REPEATS:-3}"); do
    rm -rf "$work/out"
    local start end
    start=$(date +%s.%N)
    "$@" --out "$work/out" > /dev/null 2> "$work/err.log" || { cat "$work/err.log"; exit 1; }
    end=$(date +%s.%N)
    times+=("$(echo "$end - $start" | bc -l)")
  done
  printf "%s\n" "${times[@]}" | sort -g | sed -n "$(( (${#times[@]} + 1) / 2 ))p"
}

echo "| miner | run | wall s | speed-up | same bytes |"
echo "|---|---|---:|---:|---|"
for method in polygon voxel; do
  common=(mine "$data" --method "$method" --no-maps)
  base=$(timed "$voxmatch" "${common[@]}" --threads 1)
  rm -rf "$work/ref" && mv "$work/out" "$work/ref"
  detections=$(awk -F, 'NR > 1' "$work/ref/groups.csv" | wc -l)
  bytes=$(cat "$work/ref/pairs.csv" "$work/ref/positives.jsonl" "$work/ref/groups.csv" | wc -c)
  printf '| %s | `--threads 1`, no launcher | %.1f | 1.00 | — |\n' "$method" "$base"
  for run in "threads2" "np1" "np2"; do
    case $run in
      threads2) label='`--threads 2`, no launcher'; t=$(timed "$voxmatch" "${common[@]}" --threads 2) ;;
      np1) label='`mpirun -np 1 --threads 1`'; t=$(timed $mpirun -np 1 "$voxmatch" "${common[@]}" --threads 1) ;;
      np2) label='`mpirun -np 2 --threads 1`'; t=$(timed $mpirun -np 2 "$voxmatch" "${common[@]}" --threads 1) ;;
    esac
    same=yes
    for f in pairs.csv positives.jsonl groups.csv run.yaml; do
      cmp -s "$work/ref/$f" "$work/out/$f" || same=NO
    done
    printf '| %s | %s | %.1f | %.2f | %s |\n' "$method" "$label" "$t" "$(echo "$base / $t" | bc -l)" "$same"
  done
  echo "$method: $detections detections, $bytes bytes gathered, $(echo "$bytes / $detections" | bc) bytes per detection" >> "$work/volume.txt"
done
echo
cat "$work/volume.txt"
echo
# Two independent one-thread runs at once: the speed-up this machine allows any two workers.
for method in polygon voxel; do
  common=(mine "$data" --method "$method" --no-maps --threads 1)
  alone=$(timed "$voxmatch" "${common[@]}")
  pairs=()
  for _ in $(seq "${REPEATS:-3}"); do
    rm -rf "$work/a" "$work/b"
    start=$(date +%s.%N)
    "$voxmatch" "${common[@]}" --out "$work/a" > /dev/null 2>&1 &
    first=$!
    "$voxmatch" "${common[@]}" --out "$work/b" > /dev/null 2>&1
    wait "$first"
    end=$(date +%s.%N)
    pairs+=("$(echo "$end - $start" | bc -l)")
  done
  pair=$(printf "%s\n" "${pairs[@]}" | sort -g | sed -n "$(( (${#pairs[@]} + 1) / 2 ))p")
  printf '%s: one run alone %.1f s, two at once %.1f s: this machine allows at most %.2fx from two workers\n' \
    "$method" "$alone" "$pair" "$(echo "2 * $alone / $pair" | bc -l)"
done
