#!/usr/bin/env bash
# The cost of asperity's roughness map against CloudCompare's `-ROUGH` (the distance of each
# point to the least-squares plane of its neighbours in a ball) on the same vertices, at the
# radius of asperity's largest window, 2 eps (docs/benchmarks.md). The two measures differ;
# this compares what a user waits for, at equal neighbourhood size.
#
#   bench/cloudcompare.sh MESH SCALE [REPEAT]   (default REPEAT 3; medians are printed)
#
# CloudCompare is not a dependency of asperity: `apt-get install cloudcompare` (Debian 12:
# 2.11.3). Its time is that of `-O MESH -EXTRACT_VERTICES -ROUGH R -SAVE_CLOUDS` minus that of
# the same command without -ROUGH (loading and saving are not the roughness); asperity's is
# the curvature + smoothing + windows time of `asperity roughness --json` (no read or write).
# The whole runs (read, compute, write) are printed too: that is what a user waits for.
set -euo pipefail
cd "$(dirname "$0")/.."
mesh=$(realpath "$1")
scale=$2
repeat=${3:-3}
bin=${ASPERITY_BENCH_BIN:-build/bin}
command -v CloudCompare >/dev/null || { echo "bench: CloudCompare not found (apt-get install cloudcompare)" >&2; exit 1; }
work=$(mktemp -d /tmp/asperity-cc.XXXXXX)
trap 'rm -rf "$work"' EXIT
L=$("$bin/asperity" info "$mesh" --json "$work/info.json" >/dev/null &&
  /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['bbox_side'])" "$work/info.json")
radius=$(/usr/bin/python3 -c "print(2 * $scale * $L)")

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
cc_seconds() {  # wall seconds of one CloudCompare run with the given extra arguments
  local t0 t1
  t0=$(date +%s.%N)
  (cd "$work" && QT_QPA_PLATFORM=offscreen CloudCompare -SILENT -AUTO_SAVE OFF -O "$mesh" \
    -EXTRACT_VERTICES "$@" -C_EXPORT_FMT BIN -SAVE_CLOUDS FILE cloud.bin >/dev/null 2>&1)
  t1=$(date +%s.%N)
  /usr/bin/python3 -c "print($t1 - $t0)"
}
base=() rough=() ours=() whole=()
for ((i = 0; i < repeat; ++i)); do
  base+=("$(cc_seconds)")
  rough+=("$(cc_seconds -ROUGH "$radius")")
  t0=$(date +%s.%N)
  "$bin/asperity" roughness "$mesh" -o "$work/map.ply" --json "$work/map.json" --scale "$scale" --quiet
  t1=$(date +%s.%N)
  whole+=("$(/usr/bin/python3 -c "print($t1 - $t0)")")
  # The stage times are those of the map (maps.roughness.timings_s); the top-level
  # timings_s holds the run's read and total only.
  ours+=("$(/usr/bin/python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['maps']['roughness']['timings_s']; print(t['curvature'] + t['smoothing'] + t['windows'])" "$work/map.json")")
done
b=$(printf '%s\n' "${base[@]}" | median)
r=$(printf '%s\n' "${rough[@]}" | median)
a=$(printf '%s\n' "${ours[@]}" | median)
w=$(printf '%s\n' "${whole[@]}" | median)
/usr/bin/python3 - "$mesh" "$scale" "$radius" "$b" "$r" "$a" "$w" "$(nproc)" <<'PY'
import sys
mesh, scale, radius, b, r, a, w, cores = sys.argv[1:]
b, r, a, w = float(b), float(r), float(a), float(w)
cc = r - b
print("| mesh | scale | radius | CloudCompare -ROUGH s | asperity compute s | ratio "
      "| CloudCompare whole run s | asperity whole run s | ratio | cores |")
print(f"| {mesh.rsplit('/', 1)[-1]} | {scale} | {float(radius):.5g} | {cc:.3f} | {a:.3f} "
      f"| {a / cc:.2f} | {r:.3f} | {w:.3f} | {w / r:.2f} | {cores} |")
PY
