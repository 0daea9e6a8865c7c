#!/usr/bin/env bash
# Runs every fuzz target of fuzz/ (cargo-fuzz, libFuzzer) for SECONDS each
# (default 60) and prints the executions and crashes of each.
#
#   scripts/fuzz.sh 600          # ten minutes per target
#   scripts/fuzz.sh 60 state     # one target
#
# Needs `cargo install cargo-fuzz`. cargo-fuzz wants a nightly toolchain; on
# a stable one RUSTC_BOOTSTRAP=1 (set here) unlocks the flags it uses.
# Seeds come from fixtures/ and fuzz/seeds/; the growing corpora live in
# fuzz/corpus/ and crashes in fuzz/artifacts/ (both ignored by git).
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(png_mask npy_mask per_image_csv state summary_json)
fi
export RUSTC_BOOTSTRAP=1

# Seed corpora from the fixtures (and a state file made by the tool itself).
mkdir -p fuzz/corpus/{png_mask,npy_mask,per_image_csv,state,summary_json} fuzz/logs
copy_seeds() { # DIR PATTERN [MAX]
    local dir="$1" pattern="$2" max="${3:-1000}" files f
    mapfile -t files < <(find fixtures -name "$pattern" | sort)
    for f in "${files[@]:0:$max}"; do
        cp -n "$f" "fuzz/corpus/$dir/$(echo "$f" | tr / _)"
    done
}
copy_seeds png_mask '*.png' 60
copy_seeds npy_mask '*.npy'
copy_seeds per_image_csv '*.csv'
copy_seeds summary_json '*.json'
for t in "${targets[@]}"; do
    if [ -d "fuzz/seeds/$t" ]; then cp -n fuzz/seeds/"$t"/* "fuzz/corpus/$t/" 2>/dev/null || true; fi
done
if [ ! -e fuzz/corpus/state/shard1.json ]; then
    cargo build --release --quiet
    tmp="$(mktemp -d)"
    for k in 1 2; do
        ./target/release/affmetrics score fixtures/umd-mini/pred fixtures/umd-mini/gt --preset umd \
            --shard "$k/2" --save-state "$tmp/s$k.json" -q > /dev/null
        cp "$tmp/s$k.json" "fuzz/corpus/state/shard$k.json"
    done
    ./target/release/affmetrics merge "$tmp/s1.json" --allow-partial --save-state "$tmp/p.json" -q > /dev/null
    cp "$tmp/p.json" fuzz/corpus/state/partial.json
    ./target/release/affmetrics score fixtures/umd-mini/pred fixtures/umd-mini/gt --preset umd \
        --json fuzz/corpus/summary_json/score.json -q > /dev/null
    rm -rf "$tmp"
fi

printf '%-15s %12s %8s\n' target execs crashes
for t in "${targets[@]}"; do
    log="fuzz/logs/$t.log"
    # -rss_limit_mb: a reader that allocates what a lying header asks for
    # fails here; -max_len keeps inputs mask-sized.
    set +e
    (cd fuzz && cargo fuzz run -O "$t" "corpus/$t" -- \
        -max_total_time="$secs" -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1) > "$log" 2>&1
    status=$?
    set -e
    execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -n1)"
    crashes="$(ls fuzz/artifacts/"$t" 2>/dev/null | wc -l)"
    printf '%-15s %12s %8s%s\n' "$t" "${execs:-?}" "$crashes" "$([ $status -ne 0 ] && echo "  (exit $status, see $log)")"
done
