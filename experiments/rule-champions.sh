#!/usr/bin/env bash
# Each run's champion by a rule other than the paper's, beside the paper's, for a study
# experiments/replication.sh has shipped: the champions, every candidate's scores, and each
# champion post-evaluated as the paper did (24 orders x 100, seed 0) and under the
# interventions, in a scratch copy so that the shipped store keeps only its champions.
#   bash experiments/rule-champions.sh reevaluated|success experiments/NAME.toml [STORE]
set -euo pipefail
cd "$(dirname "$0")/.."
rule=$1
experiment=$2
name=$(basename "$experiment" .toml)
store=${3:-runs/$name}
data=data/replication/$name
case $rule in
  reevaluated) champions=champions-reevaluated candidates=candidates.csv suffix=_reevaluated ;;
  success) champions=champions-by-success candidates=candidates-by-success.csv suffix=_by_success ;;
  *) echo "rule $rule: expected reevaluated or success" >&2; exit 2 ;;
esac
rm -rf "${data:?}/$champions"
duet champions "$store" --out "$data/$champions" --rule "$rule" --export "$data/$candidates"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp -r "$data/$champions" "$scratch/champions"
bash experiments/post-evaluate-runs.sh "$scratch/champions" "$data/post_runRUN$suffix.csv"
python experiments/summary.py "$scratch/champions"
