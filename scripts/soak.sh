#!/usr/bin/env bash
# Run the DDS tests N times in a row (default 5) and print the flake rate of every test.
#   scripts/soak.sh [N] [--load] [-- <extra pytest arguments>]
#     --load   keep both cores busy during the runs (two bounded busy loops, killed at the end
#              and in any case after VS_ROS_SOAK_LOAD_MAX seconds, default 3600)
#   PYTHON=python3.12 VS_ROS_VENV=.venv312 scripts/soak.sh 3    # on another interpreter
# Each run is the README's test command (scripts/test.sh: setup, private network namespace)
# restricted to the DDS tests (-m dds); extra arguments go to pytest (e.g. a test file, -n 2).
# Prints one line per test that failed at least once, then the totals; exit status 1 when any
# test failed in any run.  Run logs and JUnit files: $VS_ROS_SOAK_DIR (default a temp dir).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=5
load=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --load) load=1 ;;
    --) shift; extra=("$@"); break ;;
    ''|*[!0-9]*) echo "usage: scripts/soak.sh [N] [--load] [-- pytest args]" >&2; exit 2 ;;
    *) runs="$1" ;;
  esac
  shift
done
[ "$runs" -ge 1 ] || { echo "soak: N must be >= 1" >&2; exit 2; }
out="${VS_ROS_SOAK_DIR:-$(mktemp -d /tmp/vs_ros_soak.XXXXXX)}"
mkdir -p "$out"
venv="${VS_ROS_VENV:-$here/.venv}"
bash "$here/scripts/setup.sh" --test     # once, outside the timed runs

loaders=()
stop_load() {
  for p in "${loaders[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${loaders[@]}"; do wait "$p" 2>/dev/null || true; done
  loaders=()
}
trap stop_load EXIT
if [ $load = 1 ]; then
  max="${VS_ROS_SOAK_LOAD_MAX:-3600}"
  for _ in 1 2; do      # one busy loop per core, bounded in time
    timeout "$max" "$venv/bin/python" -c 'while True: pass' &
    loaders+=($!)
  done
  echo "[soak] load: ${#loaders[@]} busy loops (pids ${loaders[*]}), at most ${max} s"
fi

echo "[soak] $runs run(s) of the DDS tests with $("$venv/bin/python" -V 2>&1)," \
     "logs in $out"
for i in $(seq 1 "$runs"); do
  t0=$(date +%s)
  rc=0
  bash "$here/scripts/test.sh" -m dds -q --junitxml="$out/run$i.xml" \
    "${extra[@]}" > "$out/run$i.log" 2>&1 || rc=$?
  echo "[soak] run $i/$runs: exit $rc, $(( $(date +%s) - t0 )) s: $(tail -n 1 "$out/run$i.log")"
done
stop_load

"$venv/bin/python" - "$out" "$runs" <<'EOF'
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

out, runs = Path(sys.argv[1]), int(sys.argv[2])
results = {}          # test id -> list of outcomes, one per run that ran it
for i in range(1, runs + 1):
    path = out / f'run{i}.xml'
    if not path.exists():
        print(f'[soak] run {i}: no JUnit file (pytest did not finish?)')
        continue
    for case in ET.parse(path).getroot().iter('testcase'):
        tid = f"{case.get('classname')}::{case.get('name')}"
        if case.find('skipped') is not None:
            outcome = 'skipped'
        elif case.find('failure') is not None or case.find('error') is not None:
            outcome = 'failed'
        else:
            outcome = 'passed'
        results.setdefault(tid, []).append(outcome)
ran = {t: o for t, o in results.items() if any(x != 'skipped' for x in o)}
flaky = {t: o for t, o in ran.items() if 'failed' in o}
for t, o in sorted(flaky.items(), key=lambda kv: -kv[1].count('failed')):
    n = sum(x != 'skipped' for x in o)
    print(f'[soak] FLAKE {o.count("failed")}/{n} ({100.0 * o.count("failed") / n:.0f}%)  {t}')
total_runs = sum(sum(x != 'skipped' for x in o) for o in ran.values())
total_fail = sum(o.count('failed') for o in ran.values())
print(f'[soak] {len(ran)} DDS tests x {runs} runs: {total_fail} failure(s) in {total_runs} '
      f'test runs; {len(flaky)} test(s) failed at least once')
skipped = sorted(t for t, o in results.items() if t not in ran)
if skipped:
    print(f'[soak] {len(skipped)} test(s) skipped in every run, e.g. {skipped[0]}')
sys.exit(1 if flaky else 0)
EOF
