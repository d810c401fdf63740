#!/usr/bin/env bash
# Calibrates visit.etl's thresholds from labelled frames of the trace
# (labels/*.csv: the frames that show each target, found by looking at the
# video; labels/*.ignore: the frames each target was made from, which are not
# new draws). Writes calibrations/*.json, which visit-calibrated.etl reads.
#
#   bash examples/bikes/calibrate.sh
set -euo pipefail
cd "$(dirname "$0")"
ETLC=${ETLC:-"cargo run -q --release -p etlc --"}
mkdir -p calibrations
# Reach predicates: a frame that shows the target satisfies `cos <= ε` with
# probability >= 0.8 (alpha 0.2: these shots give 6 to 42 positives).
for t in man_in_suit taxi cyclist fence parked_bike; do
    $ETLC calibrate --target "$t.npy" --trace trace.npy --labels "labels/$t.csv" --ignore "labels/$t.ignore" \
        --metric cos --alpha 0.2 --holdout 0.3 -o "calibrations/$t.json"
done
# The avoid predicate: no street frame looks like `elsewhere`, so ε comes from
# the negatives: a street frame is taken for "elsewhere" with probability <= 0.01.
$ETLC calibrate --target elsewhere.npy --trace trace.npy --labels labels/off_route.csv \
    --metric cos --mode false-accept --alpha 0.01 --holdout 0.3 -o calibrations/off_route.json
