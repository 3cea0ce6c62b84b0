#!/usr/bin/env bash
# The study layer's benchmark (docs/performance.md, "Studies"): the study-cylinder-grid
# template (a 3 × 3 grid of level ice thickness and cylinder radius) cut to short runs, run
# once point by point as plain `icedem run`s (one at a time, one thread each) and once as
# `icedem study run --jobs 2 --threads-per-job 1`. Prints the sum of the single runs' wall
# times, the study's wall time, the efficiency Σ t_single / (jobs · T_study) and the time
# per point a run spends outside its stepping (process start, build, plots: the process's
# wall time less the wall_time_s of its summary).
#
# Usage: tools/study-bench.sh [ICEDEM_BINARY] [DURATION_S]   (default: target/release/icedem, 0.05)
set -euo pipefail
bin="${1:-target/release/icedem}"
duration="${2:-0.05}"
jobs=2
bin="$(realpath "$bin")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin" new study-cylinder-grid -o s/study.toml >/dev/null
sed -i "s/^\"run.duration\" = .*/\"run.duration\" = $duration/" s/study.toml
grep -q "^\"run.duration\" = $duration" s/study.toml || { echo "study-bench: run.duration not set" >&2; exit 1; }
# The points' scenarios, written as the study writes them.
"$bin" study run s/study.toml -o prep --executor slurm --dry-run >/dev/null

now() { date +%s.%N; }
single_sum=0
outside_sum=0
for p in prep/points/*.toml; do
    id="$(basename "$p" .toml)"
    t0="$(now)"
    "$bin" run "$p" -o "single/$id" --threads 1 --quiet >/dev/null
    t1="$(now)"
    wall="$(echo "$t1 - $t0" | bc -l)"
    stepping="$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_time_s'])" "single/$id/summary.json")"
    single_sum="$(echo "$single_sum + $wall" | bc -l)"
    echo "$wall" >>single-times
    outside_sum="$(echo "$outside_sum + $wall - $stepping" | bc -l)"
done
n="$(ls prep/points/*.toml | wc -l)"
t0="$(now)"
"$bin" study run s/study.toml -o study --jobs "$jobs" --threads-per-job 1 --quiet >/dev/null
t1="$(now)"
study_wall="$(echo "$t1 - $t0" | bc -l)"
printf 'points: %d of %s s simulated each (%s)\n' "$n" "$duration" "$("$bin" --version 2>/dev/null || echo icedem)"
printf 'single runs, one at a time, 1 thread: sum %.1f s (outside the stepping: %.2f s per point)\n' "$single_sum" "$(echo "$outside_sum / $n" | bc -l)"
printf 'study, --jobs %d --threads-per-job 1: %.1f s\n' "$jobs" "$study_wall"
printf 'efficiency sum / (jobs x study): %.2f\n' "$(echo "$single_sum / ($jobs * $study_wall)" | bc -l)"
printf 'study overhead per point, (jobs x study - sum) / points: %.2f s\n' "$(echo "($jobs * $study_wall - $single_sum) / $n" | bc -l)"
# How much of that is the schedule's tail: the single runs' times packed as the pool packs
# them (longest first, each on the first free lane), with no cost of running side by side.
python3 - "$jobs" "$study_wall" single-times <<'PY'
import sys
jobs, study = int(sys.argv[1]), float(sys.argv[2])
times = sorted((float(x) for x in open(sys.argv[3])), reverse=True)
lanes = [0.0] * jobs
for t in times:
    lanes[lanes.index(min(lanes))] += t
span = max(lanes)
print(f"single runs: {min(times):.1f} to {max(times):.1f} s; packed longest first on {jobs} lanes: {span:.1f} s "
      f"(efficiency {sum(times) / (jobs * span):.2f}); the study took {study - span:+.1f} s more")
PY
