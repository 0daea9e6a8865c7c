#!/usr/bin/env bash
# Peak memory (max RSS) and wall time of `affmetrics merge` over many shard
# states, to show that merge folds them one at a time (memory: one state and
# the running sum, whatever their number).
#
#   scripts/bench/merge_memory.sh [AFFMETRICS_BIN] [COUNT…]   # default: target/release/affmetrics 100 1000 10000
#   CLASSES=151 scripts/bench/merge_memory.sh target/release/affmetrics 400   # ADE20K-sized states (~0.5 MB each)
#
# For each COUNT: a set of COUNT identical 3×2 pairs of a CLASSES-class run (3), the
# state of shard 1/COUNT from `score --save-state`, copied into the states of
# shards 2..COUNT (only the shard number differs), then
# `/usr/bin/time -v affmetrics merge <COUNT states> --json …`; the merge is
# checked against one `score` run (cmp). Needs GNU time (/usr/bin/time).
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-target/release/affmetrics}
shift || true
counts=("$@")
[ "${#counts[@]}" -gt 0 ] || counts=(100 1000 10000)
bin=$(realpath "$bin")
work=$(mktemp -d /tmp/affmetrics-merge-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
# A 3×2 8-bit gray PNG with labels 0,1,2 / 2,1,1 (made by affmetrics
# rescale from the fixture would do too; a literal keeps this standalone).
printf '%s' 'iVBORw0KGgoAAAANSUhEUgAAAAMAAAACCAAAAAC4HznGAAAAEElEQVR4nGNgYGRiYGJkBAAAIQAIF8dFEAAAAABJRU5ErkJggg==' \
    | base64 -d >"$work/mask.png"
printf '| states | max RSS (MB) | wall (s) |\n|---:|---:|---:|\n'
for n in "${counts[@]}"; do
    d="$work/$n"
    mkdir -p "$d/pred" "$d/gt" "$d/states"
    for i in $(seq -w 1 "$n"); do
        ln "$work/mask.png" "$d/gt/$i.png"
        ln "$work/mask.png" "$d/pred/$i.png"
    done
    "$bin" score "$d/pred" "$d/gt" --classes "${CLASSES:-3}" -q --json "$d/one.json" >/dev/null
    "$bin" score "$d/pred" "$d/gt" --classes "${CLASSES:-3}" -q --shard "1/$n" --save-state "$d/s.json" >/dev/null
    grep -q '"covered":\[1\]' "$d/s.json"
    for k in $(seq 1 "$n"); do
        sed "s/\"covered\":\[1\]/\"covered\":[$k]/" "$d/s.json" >"$d/states/$k.json"
    done
    (cd "$d/states" && /usr/bin/time -v "$bin" merge $(seq -f '%g.json' 1 "$n") --json ../merged.json -q \
        >/dev/null 2>"$d/time.txt")
    cmp "$d/one.json" "$d/merged.json"
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$d/time.txt")
    wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$d/time.txt")
    awk -v n="$n" -v r="$rss" -v w="$wall" 'BEGIN {
        k = split(w, p, ":"); s = 0; for (i = 1; i <= k; i++) s = s * 60 + p[i];
        printf "| %d | %.1f | %.2f |\n", n, r / 1024, s }'
done
