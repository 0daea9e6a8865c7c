#!/usr/bin/env bash
# Makes the README's figures from the bundled fixture dataset (no Python needed):
#   bash scripts/make_readme_figures.sh
# Writes docs/img/{occupancy,scale_curve,per_class,confusion}.png. The "models" are
# illustrations: model A is the fixture's predictions, model B the same
# predictions shrunk by 5% (a model that under-segments).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
A=target/release/affmetrics
F=fixtures/umd-mini
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT

# Model B: the predictions, shrunk 5% towards the centre.
$A rescale -q --factor 0.95 --masks $F/pred --out "$W/predB"

# Scale study: annotations and both models' predictions at each factor.
FACTORS=0.5,2/3,1,1.5,2
$A rescale -q --factors $FACTORS --masks $F/gt --out "$W/gt_scales"
$A rescale -q --factors $FACTORS --masks $F/pred --out "$W/predA_scales"
$A rescale -q --factors $FACTORS --masks "$W/predB/masks" --out "$W/predB_scales"
$A sweep -q --gt-root "$W/gt_scales" --model "A=$W/predA_scales" --model "B=$W/predB_scales" \
    --preset umd --out "$W/sweep.csv"

# Per-class comparison on the original set.
$A score -q $F/pred $F/gt --preset umd --json "$W/a.json" > /dev/null
$A score -q "$W/predB/masks" $F/gt --preset umd --json "$W/b.json" > /dev/null
$A compare -q --run "A:UMD-mini=$W/a.json" --run "B:UMD-mini=$W/b.json" --json "$W/compare.json" > /dev/null

mkdir -p docs/img
$A plot occupancy "$W/gt_scales/occupancy_summary.csv" -o docs/img/occupancy.png --width 720 --height 400
$A plot sweep "$W/sweep.csv" -o docs/img/scale_curve.png --metric jaccard --width 720 --height 400 --model-order A,B
$A plot classes "$W/compare.json" -o docs/img/per_class.png --metric jaccard --width 720 --height 400 --model-order A,B
$A plot confusion fixtures/confusion/umd_counts.csv -o docs/img/confusion.png --width 720 --height 480
echo "wrote docs/img/occupancy.png docs/img/scale_curve.png docs/img/per_class.png docs/img/confusion.png"
