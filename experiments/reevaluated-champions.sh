#!/usr/bin/env bash
# Each run's champion by re-evaluation (docs/replication.md, "Choosing the champion by
# re-evaluation") beside the paper's, for a study experiments/replication.sh has shipped.
#   bash experiments/reevaluated-champions.sh experiments/NAME.toml [STORE]
exec bash "$(dirname "$0")/rule-champions.sh" reevaluated "$@"
