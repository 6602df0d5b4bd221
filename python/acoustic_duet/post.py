"""Post-evaluation (paper §5, MODEL 5.7): a genotype through each of the 24 orders of the four
environments, ``repetitions`` evaluations of four trials each, optionally under a causal
intervention on the sound channel or the categorisation."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations
from typing import Any, Optional

import numpy as np

from . import _core
from .config import Config
from .evaluation import as_genotypes
from .simulation import ENVIRONMENTS, OUTCOMES

#: The 24 orders, indexed as the core indexes them.
ORDERS = [list(p) for p in permutations(ENVIRONMENTS)]
ROLES = ("lower", "upper", "both")


@dataclass(frozen=True)
class Intervention:
    """``deafen`` / ``mute``: None, "lower", "upper" or "both" (the robot that started each
    trial in that side); ``clamp_sc``: None, 0 or 1."""

    deafen: Optional[str] = None
    mute: Optional[str] = None
    clamp_sc: Optional[int] = None

    def __post_init__(self):
        for name in ("deafen", "mute"):
            value = getattr(self, name)
            if value is not None and value not in ROLES:
                raise ValueError(f"{name} = {value!r}: expected one of {', '.join(ROLES)}")
        if self.clamp_sc is not None and self.clamp_sc not in (0, 1):
            raise ValueError(f"clamp_sc = {self.clamp_sc!r}: expected 0 or 1")

    @staticmethod
    def _sides(role: Optional[str]) -> list[bool]:
        return [role in ("lower", "both"), role in ("upper", "both")]

    def core_args(self) -> dict[str, Any]:
        return {"deaf": self._sides(self.deafen), "mute": self._sides(self.mute),
                "clamp_sc": None if self.clamp_sc is None else bool(self.clamp_sc)}

    @property
    def label(self) -> str:
        parts = [f"{k}={v}" for k, v in (("deafen", self.deafen), ("mute", self.mute), ("clamp_sc", self.clamp_sc))
                 if v is not None]
        return ",".join(parts) or "none"

    @classmethod
    def from_label(cls, label: str) -> "Intervention":
        if label == "none":
            return cls()
        fields = dict(part.split("=") for part in label.split(","))
        if "clamp_sc" in fields:
            fields["clamp_sc"] = int(fields["clamp_sc"])
        return cls(**fields)


def post_evaluate(genotype: Any, config: Any = None, seed: int = 0, repetitions: int = 100,
                  threads: int = 0, intervention: Optional[Intervention] = None):
    """One row per trial: evaluation, order, repetition, trial, environment, outcome, cycles,
    lower_robot (which robot started that trial in the lower side), phase2_cycles,
    sc_correct_lower / sc_correct_upper (phase-2 cycles with that robot's Sc correct), F."""
    import pandas as pd

    g = as_genotypes(genotype, "genotype")
    if g.shape[0] != 1:
        raise ValueError(f"genotype has shape {g.shape}: expected one genotype")
    if isinstance(repetitions, bool) or not isinstance(repetitions, int) or repetitions < 1:
        raise ValueError(f"repetitions = {repetitions!r}: expected an integer >= 1")
    iv = intervention or Intervention()
    cols = _core.post_evaluate(g[0].tolist(), Config.coerce(config).to_json(), int(seed), repetitions,
                               threads, **iv.core_args())
    return pd.DataFrame(cols)


def summarise(trials) -> "Any":
    """Per environment: trials, success %, crash %, trial-and-error %, timeout %, and Sc
    correct % in phase 2 for the robot that started in the lower and in the upper side."""
    import pandas as pd

    rows = []
    for env in ENVIRONMENTS:
        t = trials[trials.environment == env]
        n = len(t)
        row = {"environment": env, "trials": n}
        for o in OUTCOMES:
            row[f"{o} %"] = 100.0 * (t.outcome == o).sum() / n if n else float("nan")
        p2 = t.phase2_cycles.sum()
        row["Sc correct lower %"] = 100.0 * t.sc_correct_lower.sum() / p2 if p2 else float("nan")
        row["Sc correct upper %"] = 100.0 * t.sc_correct_upper.sum() / p2 if p2 else float("nan")
        rows.append(row)
    return pd.DataFrame(rows).set_index("environment")


def is_successful(summary, threshold: float = 98.0) -> bool:
    """The paper's criterion: more than 98% success in every environment."""
    return bool((summary["success %"] > threshold).all())


def trace_sequence(genotype: Any, config: Any = None, seed: int = 0, order=("E10", "E01", "E00", "E11"),
                   index: int = 0, intervention: Optional[Intervention] = None):
    """Every cycle of one four-trial evaluation as a DataFrame (poses, readings, speakers,
    Sc, MC neurons y1..y6, door angle, lights, phase, outcome) with ``time`` in seconds from the
    start of the sequence; also the trial list and each trial's start poses."""
    import pandas as pd

    g = as_genotypes(genotype, "genotype")
    order = list(order)
    bad = [e for e in order if e not in ENVIRONMENTS]
    if bad or not order:
        raise ValueError(f"sequence {order!r}: expected environments among {', '.join(ENVIRONMENTS)}")
    iv = intervention or Intervention()
    config = Config.coerce(config)
    trials, columns, starts = _core.trace_sequence(g[0].tolist(), config.to_json(), int(seed), int(index), order,
                                                   **iv.core_args())
    frame = pd.DataFrame(columns)
    frame.insert(0, "time", (np.arange(len(frame)) + 1) * config["trial.dt"])
    trial_frame = pd.DataFrame(trials, columns=["environment", "outcome", "cycles"])
    return frame, trial_frame, pd.DataFrame(starts)
