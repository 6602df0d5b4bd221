"""From stored runs to post-evaluations, traces and protocol measures (used by the CLI, the
figures and the report)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .post import Intervention, post_evaluate, summarise, trace_sequence
from .runs import code_version
from .store import RunInfo, RunStore, StoreError


@dataclass(frozen=True)
class Champion:
    run: RunInfo
    label: str
    generation: int
    fitness: float
    genotype: np.ndarray


def select_genotype(store: RunStore, run: int, which: str = "best") -> Champion:
    """``best``: the highest fitness over the whole run (the paper's choice), from the first
    generation to reach it; ``latest-best``: from the last generation to reach it; ``last``: the
    best of the last stored generation; a number: the best of that generation."""
    info = store.run(run)
    if which in ("best", "latest-best"):
        g, _, f, genes = store.best_genotype(run, ties="first" if which == "best" else "last")
    elif which == "last":
        if info.done == 0:
            raise StoreError(f"run {run} has no stored generation")
        g, _, f, genes = store.best_genotype(run, info.done - 1)
    else:
        try:
            generation = int(which)
        except ValueError:
            raise StoreError(f"--genotype {which!r}: expected best, latest-best, last or a generation number") from None
        g, _, f, genes = store.best_genotype(run, generation)
    return Champion(info, which, g, f, genes)


def run_post_evaluation(directory: str | Path, run: int = 0, which: str = "best", repetitions: int = 100,
                        seed: int = 0, threads: int = 0, intervention: Optional[Intervention] = None):
    """Post-evaluates and stores; returns (post number, trials, summary)."""
    iv = intervention or Intervention()
    with RunStore.open(directory, write=True) as store:
        champ = select_genotype(store, run, which)
        trials = post_evaluate(champ.genotype, champ.run.config, seed, repetitions, threads, iv)
        post = store.add_post_evaluation(run, which, champ.generation, champ.genotype, seed, repetitions, iv.label,
                                         code_version(), trials)
    return post, trials, summarise(trials)


def latest_post(store: RunStore, run: int, intervention: str = "none"):
    """(post row, trials) of the newest stored post-evaluation of ``run`` under ``intervention``."""
    posts = store.post_evaluations(run)
    posts = posts[posts.intervention == intervention]
    if posts.empty:
        return None, None
    row = posts.iloc[-1]
    return row, store.post_trials(int(row.post))


def trace_champion(directory: str | Path, run: int = 0, which: str = "best", sequence=("E10", "E01", "E00", "E11"),
                   seed: int = 0, index: int = 0, intervention: Optional[Intervention] = None):
    with RunStore.open(directory) as store:
        champ = select_genotype(store, run, which)
    frame, trials, starts = trace_sequence(champ.genotype, champ.run.config, seed, sequence, index, intervention)
    return champ, frame, trials, starts
