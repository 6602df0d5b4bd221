#!/usr/bin/env bash
# The replication study, end to end: evolve (10 runs x 4800 generations), post-evaluate each
# run's champion as the paper did (24 orders x 100 evaluations) and under the interventions,
# then the report, the figures and the shipped champions.
#   bash experiments/replication.sh [STORE]
set -euo pipefail
cd "$(dirname "$0")/.."
store=${1:-runs/replication}
duet experiment experiments/replication.toml --out "$store"
runs=$(python -c "import acoustic_duet as ad; print(len(ad.RunStore.open('$store').runs()))")
mkdir -p data/replication
for run in $(seq 0 $((runs - 1))); do
  duet post-evaluate "$store" --run "$run" --repetitions 100 --export "data/replication/post_run$run.csv"
  for iv in "--deafen both" "--mute both" "--clamp-sc 0" "--clamp-sc 1"; do
    duet post-evaluate "$store" --run "$run" --repetitions 100 $iv > /dev/null
  done
done
duet report "$store" --out docs/replication/report.md
rm -rf data/replication/champions && duet champions "$store" --out data/replication/champions
