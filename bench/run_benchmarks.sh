#!/usr/bin/env bash
# Times `roughness` on the real meshes of ../shared/data/meshes and on AmO subdivided to 360K
# and 1.44M vertices, and prints a Markdown table (copied into docs/benchmarks.md).
set -euo pipefail
cd "$(dirname "$0")/.."
meshes=../shared/data/meshes
bin=${ASPERITY_BENCH_BIN:-build/bin}
if [[ ! -d $meshes ]]; then
  echo "bench: $meshes not found; the benchmarks need the shared meshes" >&2
  exit 1
fi
data=build/bench-data
mkdir -p "$data"
[[ -f $data/amo_360k.ply ]] || $bin/asperity_bench_subdivide $meshes/amo_90k.ply 1 $data/amo_360k.ply
[[ -f $data/amo_1440k.ply ]] || $bin/asperity_bench_subdivide $meshes/amo_90k.ply 2 $data/amo_1440k.ply

echo "date: $(date -u +%Y-%m-%dT%H:%MZ)"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(free -g | awk '/Mem:/{print $2}') GiB"
echo "build: $(git rev-parse --short HEAD 2>/dev/null || echo unknown), Release preset"
echo
echo "| mesh | vertices | eps | threads | read s | curvature s | smoothing s | windows s | roughness s | total s | peak B/vertex | members/vertex | edge points/vertex | scans/vertex | M elements/s | M scans/s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
run() { $bin/asperity_bench_roughness "$@"; }
run "Bimba" $meshes/bimba_8k.off 0.01
run "Lion (vase)" $meshes/lion_vase_39k.off 0.01
run "Lion (vase)" $meshes/lion_vase_39k.off 0.03
run "Armadillo" $meshes/armadillo_40k.obj 0.01
run "AmO" $meshes/amo_90k.ply 0.01
run "AmO x4 (subdivided)" $data/amo_360k.ply 0.01
run "AmO x16 (subdivided)" $data/amo_1440k.ply 0.01

# The proxy path (--path proxy) against the exact one in the same process: time and deviation
# (Pearson r, p99 and max |dR| / max R, 2-means agreement). Forced (MIN_REDUCTION 1) on the
# meshes that the library's default would run exact, so that its price is visible there too.
echo
echo "| mesh | vertices | eps | proxy edge (eps) | proxy vertices | exact s | proxy s | speed-up | r | p99 | max | classes agree % |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
proxy_row() {
  label=$1
  shift
  $bin/asperity_bench_proxy "$@" | sed -n "s/^ROW /| $label /p"
}
proxy_row "Lion (vase)" $meshes/lion_vase_39k.off 0.03 1 0.4 1
proxy_row "Armadillo" $meshes/armadillo_40k.obj 0.01 1 0.4 1
proxy_row "AmO x4 (subdivided)" $data/amo_360k.ply 0.01 1 0.4 1
proxy_row "AmO x16 (subdivided)" $data/amo_1440k.ply 0.01 1 0.4 1

# Decoder speed: a procedural sphere of 40,962 vertices and the Lion, every mode.
echo
$bin/asperity_bench_decode
$bin/asperity_bench_decode $meshes/lion_vase_39k.off

# Compression: asperity's codec against Draco and meshoptimizer (docs/compression.md).
echo
bench/compression.sh build/bench-compression
