#!/usr/bin/env bash
# The performance benchmark in one command: the Google Benchmark kernels (inverse perspective
# mapping, polygon overlap, frustum enumeration, carving, pair scoring, OctoMap fusion and the
# one-updateNode-per-incidence reference), then end-to-end runs of both miners through
# `voxmatch compare` on the `paper` preset and on 1, 4, 16 and 100 demo homes (the scaling table),
# and the start-up of a voxmatch process.
# Prints Markdown: the tables of docs/benchmarks.md, with ratios measured in this same run.
#
# Usage: benchmarks/run.sh [BUILD_DIR] [WORK_DIR]
#   BUILD_DIR  a build with -DVOXMATCH_BUILD_BENCHMARKS=ON (default: build; configured and
#              built when missing)
#   WORK_DIR   where the simulated data and runs go (default: a new temporary folder)
# Environment: SKIP_PAPER=1 leaves out the paper preset (about 3 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=${2:-$(mktemp -d)}
mkdir -p "$work"
if [ ! -x "$build/benchmarks/voxmatch_benchmarks" ] || [ ! -x "$build/bin/voxmatch" ]; then
  cmake -S . -B "$build" -DVOXMATCH_BUILD_BENCHMARKS=ON > /dev/null
  cmake --build "$build" -j"$(nproc)" --target voxmatch_benchmarks voxmatch_cli > /dev/null
fi
voxmatch="$build/bin/voxmatch"

echo "## Machine"
echo
echo "- $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GiB"
echo "- $(. /etc/os-release && echo "$PRETTY_NAME"), $(g++ --version | head -1), $(git rev-parse --short HEAD 2>/dev/null || echo 'no git')"
echo

# --- Kernels ------------------------------------------------------------------------------
kernels='BM_FloorPolygon|BM_PolygonOverlap|BM_FrustumEnumeration|BM_VoxelIncidences|BM_Carving|BM_FuseIntoOctree|BM_OctreeUpdateNodePerIncidence|BM_ScoreVoxelPairs|BM_StreamSumIncidenceRecords|BM_StreamCopyIncidenceRecords'
"$build/benchmarks/voxmatch_benchmarks" --benchmark_filter="^($kernels)\$" \
  --benchmark_out="$work/kernels.json" --benchmark_out_format=json > /dev/null 2> "$work/kernels.log"
echo "## Kernels (Google Benchmark)"
echo
echo "| kernel | time per iteration | throughput |"
echo "|---|---:|---:|"
# Google Benchmark's JSON writes one "key": value per line; each run ends with its "}".
awk '
  function value(line) { sub(/^[^:]*: */, "", line); sub(/,$/, "", line); gsub(/"/, "", line); return line }
  /"benchmarks": \[/ {inside = 1; next}
  !inside {next}
  /"name":/ {name = value($0); items = -1}
  /"real_time":/ {t = value($0)}
  /"time_unit":/ {unit = value($0)}
  /"items_per_second":/ {items = value($0) + 0}
  /^    }/ {
    rate = items < 0 ? "" : (items >= 1e6 ? sprintf("%.1f M items/s", items / 1e6) : sprintf("%.0f k items/s", items / 1e3))
    printf "| `%s` | %.3g %s | %s |\n", name, t, unit, rate
    if (name == "BM_FuseIntoOctree") fuse = items
    if (name == "BM_OctreeUpdateNodePerIncidence") ref = items
    if (name == "BM_VoxelIncidences") enumerate = items
    if (name == "BM_Carving") carve = items
    if (name == "BM_StreamSumIncidenceRecords") stream = items
  }
  END {
    if (stream > 0 && enumerate > 0 && carve > 0) {
      printf "\nAgainst the memory reference (the same number of 16-byte records summed, `BM_StreamSumIncidenceRecords`, %.0f M records/s): enumeration runs at **%.1f %%** of it, carving at **%.1f %%** (incidences/s over records/s).\n", stream / 1e6, 100 * enumerate / stream, 100 * carve / stream
    }
    if (fuse > 0 && ref > 0) {
      printf "\nOctoMap fusion, once per unique voxel with hits and misses summed (`BM_FuseIntoOctree`), against one `OcTree::updateNode` per incidence (`BM_OctreeUpdateNodePerIncidence`), same voxels: **%.1f×** the updates per second.\n", fuse / ref
    }
  }' "$work/kernels.json"
echo

# --- End to end ---------------------------------------------------------------------------
# `compare` times each miner run and reports the process's peak resident memory during it.
incidence_rate() {  # the voxel run's "N incidences (X/s while mining)" from its log
  grep -o 'voxels: [^(]*([^)]*)' "$1" | sed 's/voxels: //; s/ while mining//' || true
}
end_to_end() {  # name, then compare's dataset arguments
  local name=$1
  shift
  "$voxmatch" compare "$@" --out "$work/$name" --force > /dev/null 2> "$work/$name.log"
  awk -F, -v name="$name" -v inc="$(incidence_rate "$work/$name/runs/"*voxel*.log)" '
    NR == 1 {for (i = 1; i <= NF; ++i) col[$i] = i; next}
    {
      m = $col["method"]
      printf "| %s | %s | %d | %.1f | %.0f | %.0f | %.3f | %.3f | %s |\n", name, m,
             $col["detections"], $col["seconds"], $col["detections_per_s"], $col["peak_rss_mib"],
             $col["precision"], $col["recall"], m == "voxel" ? inc : "-"
    }' "$work/$name/comparison.csv"
}
echo "## End to end (voxmatch compare: both miners, default options, max depth 0.7 m)"
echo
echo "| data | miner | detections | wall s | detections/s | peak MiB | precision | recall | voxel incidences (rate) |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---|"
if [ "${SKIP_PAPER:-0}" != 1 ]; then
  end_to_end paper paper
fi
for homes in 1 4 16 100; do
  end_to_end "demo-x$homes" demo --homes "$homes" --seed 1
done
echo
echo "The demo rows are the scaling table: 1, 4, 16 and 100 homes of the demo preset (seed 1; one home is the README's demo home),"
echo "so time should grow linearly with detections. \`compare\` runs both miners in its own process, so"
echo "the times exclude the fixed cost of starting one:"
echo
# Start-up of a voxmatch process (loading its libraries), the best of five.
startup=$(for _ in 1 2 3 4 5; do /usr/bin/time -f '%e %M' "$voxmatch" --version 2>&1 > /dev/null | tail -1; done |
  sort -n | head -1)
echo "- process start-up (\`voxmatch --version\`, best of five): ${startup% *} s, ${startup#* } KB resident"
echo
echo "Work folder: $work"
