#!/bin/sh
# The whole pipeline against git revision REV, in one run: simulate, analyse and report
# seconds, peak resident memory and bytes written, for the demo, `paper --quick` and N = 10^6.
#
#   bench/pipeline.sh REV [NEW_EXE [CASE...]]      CASE: demo, paper-quick, n1e6 (default: all)
#
# Builds REV's roughgas (git archive, Release) in $AB_DIR/<sha>/pipeline (default
# AB_DIR=build-ab under the repository root; ignored by git) unless it is there already, and
# runs each case with REV's executable and NEW_EXE (default: build/roughgas), alternately, on
# the same machine. Peak memory and wall time come from /usr/bin/time -v (the process and the
# programs it waits for, gnuplot and pandoc included); the phase split from summary.json's
# cost (a revision without cost.simulate_s counts cost.wall_s as the simulation and the rest
# of the process as analysis plus report). Bytes written: the output folder (du -sb).
# The machine is shared: only ratios from one run count.
set -eu
. "$(dirname "$0")/ab_revision.sh"
new=${1:-$root/build/roughgas}
[ $# -gt 0 ] && shift
cases=${*:-demo paper-quick n1e6}
dir=$base/pipeline
old=$dir/build/roughgas
if [ ! -x "$old" ]; then
  echo "building roughgas of $sha in $dir (once)" >&2
  rm -rf "$dir/src"
  mkdir -p "$dir/src"
  git -C "$root" archive "$sha" | tar -x -C "$dir/src"
  cmake -S "$dir/src" -B "$dir/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DROUGHGAS_TESTS=OFF -DROUGHGAS_BENCH=OFF -DROUGHGAS_PYTHON=OFF >/dev/null
  cmake --build "$dir/build" -j2 --target roughgas >/dev/null
fi
[ -x "$new" ] || { echo "pipeline.sh: no executable $new" >&2; exit 2; }
out=$(mktemp -d "${TMPDIR:-/tmp}/roughgas-pipeline.XXXXXX")
trap 'rm -rf "$out"' EXIT

# One measurement: LABEL EXE ARGS... -> one line of numbers.
measure() {
  label=$1 exe=$2
  shift 2
  rm -rf "$out/run"
  /usr/bin/time -v -o "$out/time" "$exe" "$@" --out "$out/run" --quiet >/dev/null 2>"$out/err" ||
    { echo "pipeline.sh: $label failed:" >&2; cat "$out/err" >&2; exit 1; }
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0;
         for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s}' "$out/time")
  rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.0f", $2 / 1024}' "$out/time")
  bytes=$(du -sb "$out/run" | cut -f1)
  # summary.json of a run; for the paper the sum over its points' summaries.
  sim=$(find "$out/run" -name summary.json | xargs python3 -c '
import json, sys
s = 0.0
for f in sys.argv[1:]:
    c = json.load(open(f))["cost"]
    s += c.get("simulate_s") or c["wall_s"]
print(s)')
  rest=$(python3 -c "print(max($wall - $sim, 0))")
  printf '%-12s %-4s %9.2f %9.2f %9.2f %8s %12s\n' "$case" "$label" "$wall" "$sim" "$rest" \
    "$rss" "$bytes"
  echo "$case $label $wall $sim $rest $rss $bytes" >>"$out/table"
}

run_case() {
  case $1 in
    demo) set -- run "$root/scenes/demo.toml" ;;
    paper-quick) set -- paper --quick ;;
    # A few collisions per particle, one replica: where output, not the engine, dominates.
    n1e6) set -- run "$root/scenes/demo.toml" --set system.N=1000000 --set run.replicas=1 \
      --set run.equilibrate=1 --set run.sample=3 --set run.samples=4 ;;
    *) echo "pipeline.sh: unknown case $1" >&2; exit 2 ;;
  esac
  measure old "$old" "$@"
  measure new "$new" "$@"
}

echo "old = $sha ($old), new = $new ($(git -C "$root" describe --always --dirty))"
printf '%-12s %-4s %9s %9s %9s %8s %12s\n' case exe wall_s simul_s analyse+ peak_MB bytes
printf '%-12s %-4s %9s %9s %9s %8s %12s\n' "" "" "" "" report_s "" written
for case in $cases; do run_case "$case"; done
echo
echo "new / old:"
awk '{k = $1; if ($2 == "old") {w[k] = $3; r[k] = $5; m[k] = $6; b[k] = $7}
      else printf "%-12s wall %.2f, analysis+report %.2f, peak memory %.2f, bytes %.3f\n",
        k, $3 / w[k], (r[k] > 0 ? $5 / r[k] : 0), $6 / m[k], $7 / b[k]}' "$out/table"
