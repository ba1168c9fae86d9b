#!/usr/bin/env bash
# Runs `asperity experiment compression` (asperity's codec against Draco and meshoptimizer)
# on the rough meshes of ../shared/data/meshes; the figures go into docs/compression.md.
# Usage: bench/compression.sh [OUT_DIR] (default build/bench-compression);
# ASPERITY_BENCH_BIN is the folder of the asperity binary (default build/bin).
set -euo pipefail
cd "$(dirname "$0")/.."
meshes=../shared/data/meshes
bin=${ASPERITY_BENCH_BIN:-build/bin}
out=${1:-build/bench-compression}
if [[ ! -d $meshes ]]; then
  echo "bench: $meshes not found; the benchmarks need the shared meshes" >&2
  exit 1
fi
# Lion (vase-lion, likely the paper's), the other lion head, Armadillo, the Chinese dragon,
# gargoyle, Venus and Bimba: rough scanned or sculpted surfaces of 8K-50K vertices.
rough=(lion_vase_39k.off lion_head_39k.obj armadillo_40k.obj chinese_dragon_10k.off
  gargoyle_48k.obj venus_50k.off bimba_8k.off)
paths=()
for m in "${rough[@]}"; do
  if [[ -f $meshes/$m ]]; then paths+=("$meshes/$m"); else echo "bench: skipping missing $m" >&2; fi
done
draco=()
if command -v draco_encoder >/dev/null 2>&1; then
  draco=(--draco "$(command -v draco_encoder)")
else
  echo "bench: draco_encoder not found (Debian package draco); the report leaves Draco out" >&2
fi
echo "date: $(date -u +%Y-%m-%dT%H:%MZ)"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(free -g | awk '/Mem:/{print $2}') GiB"
echo "build: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
echo "command: $bin/asperity experiment compression ${paths[*]} -o $out ${draco[*]}"
"$bin/asperity" experiment compression "${paths[@]}" -o "$out" "${draco[@]}"
echo "report: $out/report.md (results.json, *_rd.svg)"
