#!/usr/bin/env bash
# Each run's champion by re-evaluation (docs/replication.md, "Choosing the champion by
# re-evaluation") beside the paper's, for a study experiments/replication.sh has shipped:
# the champions, every candidate's scores, and each champion post-evaluated as the paper did
# (24 orders x 100) and under the interventions, in a scratch copy so that the shipped store
# keeps only its champions.
#   bash experiments/reevaluated-champions.sh experiments/NAME.toml [STORE]
set -euo pipefail
cd "$(dirname "$0")/.."
experiment=$1
name=$(basename "$experiment" .toml)
store=${2:-runs/$name}
data=data/replication/$name
rm -rf "$data/champions-reevaluated"
duet champions "$store" --out "$data/champions-reevaluated" --rule reevaluated --export "$data/candidates.csv"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp -r "$data/champions-reevaluated" "$scratch/champions"
bash experiments/post-evaluate-runs.sh "$scratch/champions" "$data/post_runRUN_reevaluated.csv"
python experiments/summary.py "$scratch/champions"
