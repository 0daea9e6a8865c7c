#!/usr/bin/env bash
#SBATCH --job-name=affmetrics-merge
# Merges the states scripts/slurm/score-array.sh wrote:
#
#   sbatch --dependency=afterok:JOBID scripts/slurm/merge.sh STATES_DIR OUT.json [merge options…]
#
# Reads STATES_DIR/<k>.json (k = 1, 2, …; other files are ignored) and writes
# the merged summary to OUT.json atomically. `merge` refuses a missing shard,
# a shard counted twice and states of other data or settings, naming the
# file; the job then fails with exit 1 and OUT.json is not written.
# Uses the `affmetrics` on PATH (AFFMETRICS overrides it).
set -euo pipefail
if [ "$#" -lt 2 ]; then
    echo "merge.sh: usage: merge.sh STATES_DIR OUT.json [merge options…]" >&2
    exit 2
fi
states=$1
out=$2
shift 2
shopt -s nullglob
files=()
for f in "$states"/*.json; do
    [[ "$(basename "$f")" =~ ^[0-9]+\.json$ ]] && files+=("$f")
done
if [ "${#files[@]}" -eq 0 ]; then
    echo "merge.sh: ${states} holds no state <k>.json (did the array run?)" >&2
    exit 1
fi
# In shard order (the result does not depend on it; messages read better).
mapfile -t files < <(printf '%s\n' "${files[@]}" | sort -V)
exec "${AFFMETRICS:-affmetrics}" merge "${files[@]}" --json "$out" "$@"
