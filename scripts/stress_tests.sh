#!/usr/bin/env bash
# The test suite's verdict on a busy machine (issue 25): two CPU-bound processes run beside the two test
# workers the whole time, then
#   1. the whole suite once, as `make test` runs it, with CI=true (a missing part fails);
#   2. every test that interrupts, kills or watches a process, looped: 20 times each (5 for those that take
#      over a minute), in two lanes at once (two test processes, like the suite's two workers).
# Prints a table of runs, passes and seconds per test, and exits 1 if any run failed.
#
#   bash scripts/stress_tests.sh              # both parts (about an hour on 2 cores)
#   bash scripts/stress_tests.sh loops        # only the loops
#   bash scripts/stress_tests.sh suite        # only the whole suite under load
# Logs: outputs/stress/<time>/ (suite.log, one log per failed looped run, loops.tsv).
set -uo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
[ -x "$PY" ] || { echo "no .venv: run 'make setup' first"; exit 2; }
what="${1:-all}"
out="outputs/stress/$(date +%Y%m%d_%H%M%S)"
mkdir -p "$out"

# test node id <TAB> loops
LOOPED=$(cat <<'EOF'
tests/sim_eval/test_libero_ray.py::test_watch_on_ray_survives_a_killed_actor_picks_up_new_checkpoints_and_names_a_bad_one	5
tests/ars/scoring/test_faults.py::test_a_sigkilled_run_restarts_at_once_and_finishes_the_in_flight_episodes_concurrently	20
tests/ars/scoring/test_ray_executor.py::test_ray_scoring_survives_a_killed_actor_and_shares_the_cache_with_local_runs	20
tests/ars/scoring/test_ray_executor.py::test_the_breakers_are_shared_by_all_actors	20
tests/real_robot/test_durability.py::test_sigkill_mid_session_loses_nothing_committed_and_resumes	20
tests/real_robot/test_durability.py::test_two_processes_writing_hundreds_of_trials	20
tests/real_robot/test_interactive.py	20
tests/ars/review/test_review_app.py::test_the_command_serves_the_run	20
tests/ars/review/test_review_store.py::test_two_reviewers_at_once_are_both_recorded_in_order	20
tests/ars/scoring/test_batch.py::test_a_dead_owner_on_this_host_loses_its_lease_at_once_and_sweep_leaves_nothing	20
EOF
)

burners=()
stop_burners() { for p in "${burners[@]}"; do kill "$p" 2>/dev/null; done; }
trap stop_burners EXIT
for _ in 1 2; do
    sh -c 'while :; do :; done' &
    burners+=($!)
done
echo "[stress] two CPU burners running (pids ${burners[*]}); logs in $out"

status=0
if [ "$what" = all ] || [ "$what" = suite ]; then
    echo "[stress] the whole suite under load (CI=true, as make test runs it)"
    t0=$(date +%s)
    CI=true "$PY" -m pytest -n 2 --dist loadfile -p no:cacheprovider > "$out/suite.log" 2>&1
    rc=$?
    t1=$(date +%s)
    echo "[stress] suite: exit $rc in $(( (t1 - t0) / 60 )) min $(( (t1 - t0) % 60 )) s: $(tail -n 1 "$out/suite.log")"
    [ $rc -eq 0 ] || { status=1; grep -E "^(FAILED|ERROR)" "$out/suite.log" | head -20; }
fi

lane() {  # run the looped tests of one lane, one line per run into $out/lane_$1.tsv
    local lane_id=$1; shift
    local line nodeid loops i t0 t1 rc
    for line in "$@"; do
        nodeid="${line%%$'\t'*}"; loops="${line##*$'\t'}"
        for i in $(seq 1 "$loops"); do
            t0=$(date +%s.%N)
            CI=true "$PY" -m pytest -q -p no:cacheprovider -x "$nodeid" > "$out/run_${lane_id}.log" 2>&1
            rc=$?
            t1=$(date +%s.%N)
            printf '%s\t%s\t%s\t%.1f\n' "$nodeid" "$i" "$rc" "$(awk "BEGIN { print $t1 - $t0 }")" >> "$out/lane_${lane_id}.tsv"
            if [ $rc -ne 0 ]; then
                cp "$out/run_${lane_id}.log" "$out/failed_$(basename "${nodeid%%::*}" .py)_${i}.log"
                echo "[stress] FAILED: $nodeid (run $i), log: $out/failed_$(basename "${nodeid%%::*}" .py)_${i}.log"
            fi
        done
    done
}

if [ "$what" = all ] || [ "$what" = loops ]; then
    mapfile -t tests <<< "$LOOPED"
    a=() b=()  # the LIBERO watcher (the longest) alone in lane a with the Ray scoring test; the rest in lane b
    for i in "${!tests[@]}"; do
        case "${tests[$i]}" in
            *test_libero_ray.py*|*test_ray_executor.py::test_ray_scoring*) a+=("${tests[$i]}") ;;
            *) b+=("${tests[$i]}") ;;
        esac
    done
    echo "[stress] looping ${#tests[@]} process tests in two lanes under load"
    lane a "${a[@]}" &
    pa=$!
    lane b "${b[@]}" &
    pb=$!
    wait $pa $pb
    cat "$out"/lane_*.tsv > "$out/loops.tsv"
    "$PY" - "$out/loops.tsv" <<'EOF' || status=1
import statistics
import sys
from collections import defaultdict

runs = defaultdict(list)
for line in open(sys.argv[1]):
    nodeid, _, rc, seconds = line.rstrip("\n").split("\t")
    runs[nodeid].append((int(rc), float(seconds)))
print(f"{'test':<88} {'runs':>4} {'passed':>6} {'median s':>8} {'max s':>6}")
bad = 0
for nodeid, rs in runs.items():
    passed = sum(rc == 0 for rc, _ in rs)
    bad += len(rs) - passed
    secs = [s for _, s in rs]
    name = nodeid if len(nodeid) <= 88 else nodeid[:85] + "..."
    print(f"{name:<88} {len(rs):>4} {passed:>6} {statistics.median(secs):>8.1f} {max(secs):>6.1f}")
print(f"{sum(len(r) for r in runs.values())} runs, {bad} failed")
sys.exit(1 if bad else 0)
EOF
fi
echo "[stress] $([ $status -eq 0 ] && echo "all passed" || echo "FAILURES (see above)")"
exit $status
