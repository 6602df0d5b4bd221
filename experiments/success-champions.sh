#!/usr/bin/env bash
# Each run's champion by the success rule (docs/replication.md, "An early Sc paid as well"):
# of the paper's champion and the bests of every fifth generation, the group whose worst
# environment succeeds most, post-evaluated in three stages on seeds of their own.
#   bash experiments/success-champions.sh experiments/NAME.toml [STORE]
exec bash "$(dirname "$0")/rule-champions.sh" success "$@"
