"""The hand-written reference controller, run in the core."""

from __future__ import annotations

from typing import Any

from . import _core
from .config import Config
from .simulation import ENVIRONMENTS, OUTCOMES


def run_scripted(trials: int = 100, seed: int = 0, config: Any = None) -> dict[str, dict[str, Any]]:
    """Runs ``trials`` trials per environment of two reference controllers (each trial a fresh
    placement and fresh controller memory) and returns, per environment, ``success_rate`` and
    the count of each outcome."""
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials = {trials!r}: expected an integer >= 1")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
        raise ValueError(f"seed = {seed!r}: expected an integer in [0, 2**64)")
    columns = _core.run_scripted(trials, seed, Config.coerce(config).to_json())
    summary: dict[str, dict[str, Any]] = {}
    for env in ENVIRONMENTS:
        outcomes = [o for e, o in zip(columns["environment"], columns["outcome"]) if e == env]
        counts = {o: outcomes.count(o) for o in OUTCOMES}
        summary[env] = {"success_rate": counts["success"] / len(outcomes), "trials": len(outcomes), **counts}
    return summary
