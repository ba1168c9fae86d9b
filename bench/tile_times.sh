#!/usr/bin/env bash
# Exact tiles of one mesh on local workers, every process under `/usr/bin/time -v`, and the
# table of docs/benchmarks.md ("Exact tiles"): CPU (user + sys), wall, peak RSS and the load
# average while each process ran.
#
#   bench/tile_times.sh split  OUT MESH SCALE TILES [WIDTH]  # tile split into OUT/tiles
#   bench/tile_times.sh tiles  OUT                           # the tiles without a result, P at a time
#   bench/tile_times.sh resume OUT                           # `asperity tile run OUT/tiles --jobs P`
#   bench/tile_times.sh stitch OUT [REFERENCE.csv]           # tile stitch to OUT/tiled.csv, cmp
#   bench/tile_times.sh table  OUT                           # the Markdown table of every process
#
# Environment: B (the asperity binary, default build-ci/bin/asperity), P (workers, default 2),
# NICE (default 5). The load average is sampled every 20 s into OUT/load.log while a step runs.
# The seconds are CPU seconds of a shared machine: compare CPU, not wall, under load.
set -euo pipefail
B=${B:-build-ci/bin/asperity}
P=${P:-2}
NICE=${NICE:-5}
step=${1:?usage: tile_times.sh split|tiles|resume|stitch|table OUT ...}
out=${2:?missing OUT}
mkdir -p "$out"
dir=$out/tiles

sample_load() {
  while :; do
    echo "$(date +%s) $(cut -d' ' -f1 /proc/loadavg)" >>"$out/load.log"
    sleep 20
  done
}
# timed NAME CMD...: CMD under time -v into OUT/NAME.time, with its start and end in epoch s.
timed() {
  local name=$1
  shift
  date +%s >"$out/$name.start"
  local rc=0
  nice -n "$NICE" /usr/bin/time -v "$@" >"$out/$name.log" 2>"$out/$name.time" || rc=$?
  date +%s >"$out/$name.end"
  echo "rc $rc" >>"$out/$name.time"
  return 0
}

case $step in
split | tiles | resume | stitch)
  sample_load &
  sampler=$!
  trap 'kill $sampler' EXIT
  ;;
esac

case $step in
split)
  mesh=${3:?missing MESH} scale=${4:?missing SCALE} tiles=${5:?missing TILES}
  width=()
  [[ -n ${6:-} ]] && width=(--width "$6")
  timed split "$B" tile split "$mesh" --dir "$dir" --scale "$scale" --tiles "$tiles" "${width[@]}"
  cat "$out/split.log" "$dir/manifest.txt" 2>/dev/null | tail -n 20
  ;;
tiles)
  n=$(awk '$1 == "tiles" {print $2}' "$dir/manifest.txt")
  export -f timed
  export B NICE out dir
  # Each tile its own process, P at a time; a tile with a result is skipped by `tile run`.
  seq 0 $((n - 1)) | xargs -P "$P" -I{} bash -c \
    '[[ -f $dir/result_{}.bin ]] || timed tile{} "$B" tile run "$dir" --tile {}'
  ;;
resume)
  timed resume "$B" tile run "$dir" --jobs "$P"
  ;;
stitch)
  timed stitch "$B" tile stitch "$dir" -o "$out/tiled.csv"
  if [[ -n ${3:-} ]]; then
    if cmp "$out/tiled.csv" "$3"; then echo "cmp: identical" | tee "$out/cmp.txt"; else
      echo "cmp: DIFFERENT" | tee "$out/cmp.txt"
    fi
  fi
  ;;
table)
  echo "| process | user s | sys s | CPU s | wall | peak RSS | load (1 min, during) | rc |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
  for t in "$out"/*.time; do
    name=$(basename "$t" .time)
    if [[ ! -f $out/$name.end ]]; then
      echo "| $name | running | | | | | | |"
      continue
    fi
    s=$(cat "$out/$name.start") e=$(cat "$out/$name.end")
    awk -v name="$name" -v s="$s" -v e="$e" -v loadlog="$out/load.log" '
      /User time/ {u = $NF} /System time/ {y = $NF} /Elapsed/ {w = $NF}
      /Maximum resident/ {m = $NF} /^rc / {rc = $2}
      /terminated by signal/ {rc = "signal " $NF}
      END {
        lo = ""; hi = ""
        while ((getline line < loadlog) > 0) {
          split(line, f, " ")
          if (f[1] + 0 >= s && f[1] + 0 <= e) {
            if (lo == "" || f[2] + 0 < lo) lo = f[2] + 0
            if (hi == "" || f[2] + 0 > hi) hi = f[2] + 0
          }
        }
        printf "| %s | %.1f | %.1f | %.1f | %s | %.2f GiB (%d kB) | %s–%s | %s |\n",
          name, u, y, u + y, w, m / 1048576, m, lo, hi, rc
      }' "$t"
  done
  ;;
*)
  echo "tile_times.sh: unknown step $step" >&2
  exit 2
  ;;
esac
