"""Screens: many short evolutionary runs per condition, each champion classified by what its
post-evaluation shows it can do (opens the door both ways, one way, or not at all), and the
generation at which a run first held a group that succeeds both ways."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .post import post_evaluate, summarise
from .simulation import ENVIRONMENTS
from .store import RunStore

#: Success % in every environment that makes a group two-way.
TWO_WAY = 90.0
#: Success % in both environments of a rotation that counts as opening the door that way.
OPENS = 50.0
CLASSES = ("two-way", "both rotations", "one rotation", "none")
ROTATIONS = {"anticlockwise": ("E10", "E01"), "clockwise": ("E00", "E11")}


def classify(success: dict[str, float]) -> str:
    """``two-way`` (>= 90 % in all four environments), ``both rotations`` (>= 50 % in all four),
    ``one rotation`` (>= 50 % in both environments of one rotation) or ``none``."""
    if all(success[e] >= TWO_WAY for e in ENVIRONMENTS):
        return "two-way"
    opened = [r for r, envs in ROTATIONS.items() if all(success[e] >= OPENS for e in envs)]
    return {2: "both rotations", 1: "one rotation"}.get(len(opened), "none")


def success_per_environment(genotype: np.ndarray, config, repetitions: int, seed: int = 0,
                            threads: int = 0) -> dict[str, float]:
    summary = summarise(post_evaluate(genotype, config, seed=seed, repetitions=repetitions, threads=threads))
    return {e: float(summary.loc[e, "success %"]) for e in ENVIRONMENTS}


@dataclass(frozen=True)
class ScreenedRun:
    run: int
    condition: str
    seed: int
    generations: int
    champion_generation: int
    champion_fitness: float
    success: dict[str, float]
    cls: str
    #: The first generation whose best genotype was two-way, if any was.
    two_way_from: Optional[int]

    def row(self) -> dict:
        row = {"run": self.run, "condition": self.condition, "seed": self.seed, "generations": self.generations,
               "champion generation": self.champion_generation, "champion F": round(self.champion_fitness, 3)}
        row.update({f"{e} %": round(v, 1) for e, v in self.success.items()})
        row.update({"class": self.cls, "two-way from": self.two_way_from})
        return row


def first_two_way(store: RunStore, run: int, config, every: int, repetitions: int, seed: int = 0,
                  threads: int = 0) -> Optional[int]:
    """The first generation, among every ``every``-th one and the last, whose best genotype is
    two-way: a one-repetition post-evaluation screens, and ``repetitions`` confirm."""
    bests = list(store.generation_bests(run))
    picked = [b for b in bests if b[0] % every == 0 or b is bests[-1]]
    for generation, _, _, genotype in picked:
        quick = success_per_environment(genotype, config, 1, seed, threads)
        if classify(quick) != "two-way":
            continue
        if classify(success_per_environment(genotype, config, repetitions, seed, threads)) == "two-way":
            return generation
    return None


def screen_store(directory: str | Path, repetitions: int = 10, every: int = 50, seed: int = 0,
                 threads: int = 0) -> list[ScreenedRun]:
    """Classifies the champion (the best genotype over the run, as the paper picks it) of every
    run in a store that has at least one generation, and finds when two-way first appeared."""
    out = []
    with RunStore.open(directory) as store:
        for info in store.runs():
            if info.done == 0:
                continue
            generation, _, fitness, genotype = store.best_genotype(info.run)
            success = success_per_environment(genotype, info.config, repetitions, seed, threads)
            out.append(ScreenedRun(
                run=info.run, condition=info.condition, seed=info.seed, generations=info.done,
                champion_generation=generation, champion_fitness=fitness, success=success,
                cls=classify(success),
                two_way_from=first_two_way(store, info.run, info.config, every, repetitions, seed, threads)))
    return out


def condition_table(runs: list[ScreenedRun]):
    """Per condition: runs, generations, how many champions fall in each class, how many runs
    held a two-way group at some generation, and the median generation it first appeared."""
    import pandas as pd

    rows = []
    for condition in dict.fromkeys(r.condition for r in runs):
        mine = [r for r in runs if r.condition == condition]
        row = {"condition": condition, "runs": len(mine),
               "generations": "-".join(sorted({str(r.generations) for r in mine}, key=int))}
        row.update({c: sum(r.cls == c for r in mine) for c in CLASSES})
        appeared = [r.two_way_from for r in mine if r.two_way_from is not None]
        row["runs ever two-way"] = len(appeared)
        row["median generation two-way appeared"] = float(np.median(appeared)) if appeared else None
        rows.append(row)
    return pd.DataFrame(rows)
