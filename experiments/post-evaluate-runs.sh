#!/usr/bin/env bash
# Every run of a store post-evaluated as the paper did (24 orders x 100), its summary exported to
# CSV (RUN in the pattern becomes the run number), then under each intervention, which stays in
# the store. Shared by replication.sh and reevaluated-champions.sh.
#   bash experiments/post-evaluate-runs.sh STORE CSV_PATTERN
set -euo pipefail
store=$1
pattern=$2
runs=$(python -c "import acoustic_duet as ad; print(len(ad.RunStore.open('$store').runs()))")
for run in $(seq 0 $((runs - 1))); do
  duet post-evaluate "$store" --run "$run" --repetitions 100 --export "${pattern//RUN/$run}"
  for iv in "--deafen both" "--mute both" "--clamp-sc 0" "--clamp-sc 1"; do
    duet post-evaluate "$store" --run "$run" --repetitions 100 $iv > /dev/null
  done
done
