#!/usr/bin/env bash
# Each run's champion by the success rule (docs/replication.md, "Choosing the champion by
# success"): of the paper's champion and the bests of every fifth generation, the group whose
# worst environment succeeds most, post-evaluated in three stages on seeds of their own; then
# each champion post-evaluated as the paper did (24 orders x 100, seed 0) and under the
# interventions, in a scratch copy so that the shipped store keeps only its champions.
#   bash experiments/success-champions.sh experiments/NAME.toml [STORE]
set -euo pipefail
cd "$(dirname "$0")/.."
experiment=$1
name=$(basename "$experiment" .toml)
store=${2:-runs/$name}
data=data/replication/$name
rm -rf "$data/champions-by-success"
duet champions "$store" --out "$data/champions-by-success" --rule success --export "$data/candidates-by-success.csv"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp -r "$data/champions-by-success" "$scratch/champions"
bash experiments/post-evaluate-runs.sh "$scratch/champions" "$data/post_runRUN_by_success.csv"
python experiments/summary.py "$scratch/champions"
