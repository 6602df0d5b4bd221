#!/usr/bin/env bash
# A replication study, end to end: evolve (10 runs x 4800 generations), post-evaluate each
# run's champion as the paper did (24 orders x 100 evaluations) and under the interventions,
# then the report, the figures and the shipped champions.
#   bash experiments/replication.sh [EXPERIMENT] [STORE]
# EXPERIMENT defaults to experiments/replication.toml (the paper preset), whose results go to
# data/replication and docs/replication; any other experiments/NAME.toml (a named deviation)
# goes to data/replication/NAME and docs/replication/NAME. STORE defaults to runs/NAME.
set -euo pipefail
cd "$(dirname "$0")/.."
experiment=${1:-experiments/replication.toml}
name=$(basename "$experiment" .toml)
store=${2:-runs/$name}
if [ "$name" = replication ]; then data=data/replication docs=docs/replication; else data=data/replication/$name docs=docs/replication/$name; fi
duet experiment "$experiment" --out "$store"
mkdir -p "$data" "$docs"
bash experiments/post-evaluate-runs.sh "$store" "$data/post_runRUN.csv"
duet report "$store" --out "$docs/report.md"
rm -rf "$data/champions" && duet champions "$store" --out "$data/champions"
