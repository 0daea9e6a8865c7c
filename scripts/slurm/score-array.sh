#!/usr/bin/env bash
#SBATCH --job-name=affmetrics-score
#SBATCH --requeue
# One shard of a sharded `affmetrics score`, as a Slurm job array task:
#
#   sbatch --array=1-N [--cpus-per-task=C] scripts/slurm/score-array.sh \
#       PRED GT STATES_DIR [score options…]
#
# Task k of the array scores shard k of N (`score --shard k/N`) and writes
# its state to STATES_DIR/<k>.json; scripts/slurm/merge.sh merges them.
#
# - N is the array's task count (SLURM_ARRAY_TASK_COUNT), k is the task's
#   place in the array (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN + 1), so
#   --array=1-N, --array=0-(N-1) and a throttled --array=1-N%K all work.
# - To rerun some tasks later (--array=3 or --array=2,5), set
#   AFFMETRICS_SHARDS=N: the task ids are then the shard numbers 1..N.
# - Threads: SLURM_CPUS_PER_TASK (1 when unset, Slurm's default allocation),
#   unless the score options hold --jobs/-j.
# - The state is written atomically (a temporary file renamed into place):
#   STATES_DIR/<k>.json is absent or whole. A requeued or rerun task rewrites
#   the same file, so a shard is never counted twice.
# - SIGTERM (the time limit, preemption, scancel) stops affmetrics cleanly:
#   no temporary file is left and no state is written; the task exits 143.
#
# Uses the `affmetrics` on PATH (AFFMETRICS overrides it).
set -euo pipefail

die() {
    echo "score-array.sh: $*" >&2
    exit 2
}
[ "$#" -ge 3 ] || die "usage: sbatch --array=1-N score-array.sh PRED GT STATES_DIR [score options…]"
pred=$1
gt=$2
states=$3
shift 3

[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || die "not a job array task (SLURM_ARRAY_TASK_ID is unset): submit with sbatch --array=1-N"
is_count() { [[ "$1" =~ ^[0-9]+$ ]]; }
id=$SLURM_ARRAY_TASK_ID
is_count "$id" || die "SLURM_ARRAY_TASK_ID=$id is not a task number"
if [ -n "${AFFMETRICS_SHARDS:-}" ]; then
    is_count "$AFFMETRICS_SHARDS" || die "AFFMETRICS_SHARDS=$AFFMETRICS_SHARDS is not a shard count"
    count=$((10#$AFFMETRICS_SHARDS))
    shard=$((10#$id))
else
    count=${SLURM_ARRAY_TASK_COUNT:-}
    first=${SLURM_ARRAY_TASK_MIN:-}
    last=${SLURM_ARRAY_TASK_MAX:-}
    is_count "$count" && is_count "$first" && is_count "$last" \
        || die "SLURM_ARRAY_TASK_COUNT/MIN/MAX are not set: is this a job array?"
    count=$((10#$count))
    first=$((10#$first))
    last=$((10#$last))
    [ $((last - first + 1)) -eq "$count" ] \
        || die "the array's task ids (${first}-${last}, ${count} tasks) have gaps: set AFFMETRICS_SHARDS=N and use the shard numbers 1..N as task ids"
    shard=$((10#$id - first + 1))
fi
[ "$count" -ge 1 ] && [ "$shard" -ge 1 ] && [ "$shard" -le "$count" ] \
    || die "task $id gives shard $shard of $count, which does not exist (shards run from 1 to $count)"

jobs=(--jobs "${SLURM_CPUS_PER_TASK:-1}")
is_count "${SLURM_CPUS_PER_TASK:-1}" || jobs=(--jobs 1)
for a in "$@"; do
    case "$a" in
        --jobs | --jobs=* | -j | -j[0-9]*) jobs=() ;;
        --shard | --shard=* | --save-state | --save-state=*)
            die "$a: the script sets --shard and --save-state itself (from the array task and STATES_DIR)" ;;
    esac
done

mkdir -p "$states"
echo "score-array.sh: shard ${shard}/${count} of ${pred} against ${gt} into ${states}/${shard}.json" >&2
# exec: affmetrics itself receives the scheduler's signals, and its exit
# code (0, 1, 2, 143 after SIGTERM) is the task's.
exec "${AFFMETRICS:-affmetrics}" score "$pred" "$gt" ${jobs[@]+"${jobs[@]}"} "$@" \
    --shard "${shard}/${count}" --save-state "${states}/${shard}.json"
