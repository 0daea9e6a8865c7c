#!/usr/bin/env bash
# The Slurm stage of CI (.ci/run): the shipped job scripts on a real one-node
# Slurm (scripts/slurm/local-cluster.sh brings it up, installing it when
# missing). Over a set of 1,000 pairs (the UMD fixture copied 50 times):
#   1. a 4-task array of score-array.sh, merged by merge.sh submitted with
#      --dependency=afterok, equals one `score` run byte for byte (cmp);
#   2. a 2-task array, one task stopped mid-run with
#      `scancel --batch --signal=TERM`: the task exits 143, no temporary file
#      or state is left; that task resubmitted alone, reading a copy of the
#      set at another path (another mount point), merges into the same bytes.
# Prints the wall time of the 4-task array against one 2-thread run.
#
#   scripts/slurm/ci-test.sh   # AFFMETRICS_BIN: the binary (target/debug/affmetrics)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
bin=${AFFMETRICS_BIN:-$root/target/debug/affmetrics}
[ -x "$bin" ] || { echo "ci-test.sh: no affmetrics binary at $bin (cargo build first)" >&2; exit 2; }
fail() { echo "ci-test.sh: FAILED: $*" >&2; exit 1; }
log() { echo "ci-test.sh: $* (at ${SECONDS}s)"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

# 0. Which shard each task id gives (no Slurm needed): a stub prints the
#    score arguments score-array.sh would run.
stub=$(mktemp /tmp/affmetrics-stub.XXXXXX)
printf '#!/bin/sh\necho "$@"\n' >"$stub"
chmod +x "$stub"
shard_of() { # ID COUNT MIN MAX [SHARDS] → the --shard argument, or "refused"
    env AFFMETRICS="$stub" SLURM_ARRAY_TASK_ID="$1" SLURM_ARRAY_TASK_COUNT="$2" \
        SLURM_ARRAY_TASK_MIN="$3" SLURM_ARRAY_TASK_MAX="$4" AFFMETRICS_SHARDS="${5:-}" \
        SLURM_CPUS_PER_TASK=3 scripts/slurm/score-array.sh P G "$stub.d" 2>/dev/null \
        | sed -n 's/.*--jobs 3 --shard \([0-9]*\/[0-9]*\) --save-state .*/\1/p' \
        || echo refused
}
check_shard() { # EXPECTED ID COUNT MIN MAX [SHARDS]
    local got
    got=$(shard_of "${@:2}")
    [ "$got" = "$1" ] || fail "score-array.sh with task ${*:2}: got '${got}', expected '$1'"
}
check_shard 3/4 3 4 1 4          # --array=1-4
check_shard 1/4 0 4 0 3          # --array=0-3
check_shard 4/4 3 4 0 3
check_shard 2/8 2 8 1 8          # --array=1-8%2: the throttle changes nothing
check_shard 3/4 3 1 3 3 4        # AFFMETRICS_SHARDS=4 sbatch --array=3
check_shard refused 5 3 1 5      # --array=1,3,5 without AFFMETRICS_SHARDS
check_shard refused 5 1 5 5 4    # shard 5 of 4
check_shard refused x 4 1 4
rm -rf "$stub" "$stub.d"
log "score-array.sh maps task ids to shards"

scripts/slurm/local-cluster.sh

work=$(mktemp -d /tmp/affmetrics-slurm.XXXXXX)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/bin" "$work/logs"
ln -s "$bin" "$work/bin/affmetrics"
export PATH="$work/bin:$PATH" # sbatch passes the environment to the tasks

set_dir=$work/set
for side in pred gt; do
    for k in $(seq -w 1 50); do
        mkdir -p "$set_dir/$side/c$k"
        cp -r "fixtures/umd-mini/$side/." "$set_dir/$side/c$k/"
    done
done
log "a set of $(find "$set_dir/gt" -name '*.png' | wc -l) pairs"

start=$(now)
affmetrics score "$set_dir/pred" "$set_dir/gt" --preset umd -q --jobs 2 \
    --json "$work/one.json" >/dev/null
one_run=$(since "$start")

# Waits until job $1 has left the queue.
wait_done() {
    for _ in $(seq 1200); do
        [ -z "$(squeue -h -j "$1" 2>/dev/null)" ] && return 0
        sleep 0.1
    done
    fail "job $1 still queued after 120 s"
}
leftovers() { find "$work" -name '.affmetrics-*' | head -n 5; }

# 1. A 4-task array, then the merge as a dependent job.
start=$(now)
array=$(sbatch --parsable --array=1-4 --cpus-per-task=1 -o "$work/logs/score-%A_%a.out" \
    scripts/slurm/score-array.sh "$set_dir/pred" "$set_dir/gt" "$work/states" --preset umd -q)
merge=$(sbatch --parsable --dependency="afterok:$array" -o "$work/logs/merge-%j.out" \
    scripts/slurm/merge.sh "$work/states" "$work/merged.json")
wait_done "$array"
array_run=$(since "$start")
wait_done "$merge"
[ -s "$work/merged.json" ] || { cat "$work"/logs/*; fail "the merge job wrote no $work/merged.json"; }
cmp "$work/one.json" "$work/merged.json" || fail "the merged 4-task array differs from one run"
log "4-task array + merge job: identical to one run"

# 2. Stop task 2 of a 2-task array with SIGTERM mid-run (one thread each,
#    so that a task lasts long enough to be caught running).
array=$(sbatch --parsable --array=1-2 --cpus-per-task=1 -o "$work/logs/term-%A_%a.out" \
    scripts/slurm/score-array.sh "$set_dir/pred" "$set_dir/gt" "$work/term" --preset umd -q --jobs 1)
task="${array}_2"
# Caught once affmetrics itself runs (the job script execs it): its command
# line is the only one naming that state file.
pid=""
for _ in $(seq 1200); do
    pid=$(pgrep -f -- "--save-state $work/term/2.json" | head -n 1 || true)
    [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = affmetrics ] && break
    pid=""
    [ -e "$work/term/2.json" ] && fail "task $task ended before it was caught running (a faster machine: make the set larger)"
    sleep 0.02
done
[ -n "$pid" ] || fail "task $task never ran"
scancel --batch --signal=TERM "$task"
wait_done "$array"
exit_code=$(scontrol show job "$task" | sed -n 's/.*ExitCode=\([0-9:]*\).*/\1/p' | head -n 1)
[ "$exit_code" = "143:0" ] \
    || fail "task $task: ExitCode=$exit_code, not 143:0 (affmetrics exits 143 on SIGTERM; 0:0 means it ended before the signal)"
[ -s "$work/term/1.json" ] || fail "task 1 wrote no state"
[ ! -e "$work/term/2.json" ] || fail "the stopped task wrote a state"
[ -z "$(leftovers)" ] || fail "temporary files left after SIGTERM: $(leftovers)"
log "SIGTERM: task 2 exited 143 and left nothing"

# Resubmit that task alone (AFFMETRICS_SHARDS: task ids are shard numbers),
# reading a copy of the set at another path.
cp -r "$set_dir" "$work/elsewhere"
AFFMETRICS_SHARDS=2 sbatch --wait --quiet --array=2 -o "$work/logs/rerun-%A_%a.out" \
    scripts/slurm/score-array.sh "$work/elsewhere/pred" "$work/elsewhere/gt" "$work/term" \
    --preset umd -q --jobs 2 || { cat "$work"/logs/rerun-*; fail "the resubmitted task failed"; }
scripts/slurm/merge.sh "$work/term" "$work/term.json" >/dev/null
cmp "$work/one.json" "$work/term.json" || fail "after the resubmission the merge differs from one run"
[ -z "$(leftovers)" ] || fail "temporary files left: $(leftovers)"
log "resubmitted task (a copy at another path): the merge is still identical to one run"
log "wall time, 1,000 pairs: 4-task array (1 CPU each, submit to last task) ${array_run} s; one 2-thread run ${one_run} s"
