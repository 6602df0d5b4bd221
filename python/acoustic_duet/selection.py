"""Choosing a run's champion by re-evaluating its leading generations.

The paper keeps the genotype with the highest fitness a run ever recorded (section 4). With a
noisy fitness that record is partly luck: of the generations near the top, the one kept is
often the one whose eight (here sixteen) trials happened to go well. The rule here re-scores
the bests of the generations with the highest recorded fitness on fresh trials and keeps the
one with the highest mean, so a lucky record no longer decides alone."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .evaluation import evaluate
from .store import RunStore, StoreError, first_champion_generation

# Re-evaluation r of every candidate uses the random stream keyed (run seed, FIRST + r, 0, k):
# no run reaches generation 2**32, so evolution never drew these trials, and every candidate
# meets the same trials (common random numbers), so equal genotypes score equally. From 2**32
# on, too, no trial takes the oracle's Sc (controller.oracle_kept), so a champion is judged
# on the task alone.
FIRST_REEVALUATION_GENERATION = 2**32
# The whole-run pool's screening of every generation's best draws from streams of its own,
# beyond any re-evaluation's.
FIRST_SCREENING_GENERATION = 2**33
POOLS = ("leading", "whole_run")


@dataclass(frozen=True)
class Reevaluation:
    """``table``: one row per candidate, in the order of its recorded fitness (highest first,
    earliest first among equals): run, generation, index, evolved_fitness (as recorded),
    mean_fitness and std_fitness over the re-evaluations, chosen (True for one row).
    ``chosen``: the generation whose best has the highest mean, the earliest on ties;
    ``paper``: the generation the paper's rule keeps (the first candidate)."""

    run: int
    table: Any
    chosen: int
    paper: int


def reevaluate_leaders(store: RunStore, run: int, candidates: int = 50, repetitions: int = 20,
                       threads: int = 0, pool: str = "leading", screening: int = 2) -> Reevaluation:
    """``pool``: which generations compete. ``leading``: the ``candidates`` with the highest
    recorded fitness. ``whole_run``: the paper's champion and the ``candidates`` - 1 others
    whose bests score highest over ``screening`` fresh evaluations of every generation's best
    (earliest first on ties), so that a run whose record sits at the ceiling from early on is
    judged on all of it."""
    import pandas as pd

    for name, value in (("candidates", candidates), ("repetitions", repetitions), ("screening", screening)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise StoreError(f"{name} = {value!r}: expected an integer >= 1")
    if pool not in POOLS:
        raise StoreError(f"pool {pool!r}: expected one of {', '.join(POOLS)}")
    info = store.run(run)
    if pool == "leading":
        leaders = store.leading_generations(run, candidates)
    else:
        leaders = _whole_run_pool(store, info, candidates, screening, threads)
    genotypes = np.stack([genes for _, _, _, genes in leaders])
    scores = np.stack([evaluate(genotypes, info.config, info.seed, FIRST_REEVALUATION_GENERATION + r,
                                threads=threads, indices=[0] * len(leaders)).fitness
                       for r in range(repetitions)])
    means = scores.mean(axis=0)
    generations = np.array([g for g, _, _, _ in leaders])
    best = means == means.max()
    chosen = int(generations[best].min())
    table = pd.DataFrame({
        "run": run,
        "generation": generations,
        "index": [i for _, i, _, _ in leaders],
        "evolved_fitness": [f for _, _, f, _ in leaders],
        "mean_fitness": means,
        "std_fitness": scores.std(axis=0, ddof=1) if repetitions > 1 else np.zeros(len(leaders)),
        "chosen": generations == chosen,
    })
    return Reevaluation(run, table, chosen, int(generations[0]))


def _whole_run_pool(store: RunStore, info: Any, candidates: int, screening: int,
                    threads: int) -> list[tuple[int, int, float, np.ndarray]]:
    """The paper's champion and the generations whose bests screen highest, in the order of
    their recorded fitness (highest first, earliest among equals)."""
    paper = store.leading_generations(info.run, 1)[0]
    first = first_champion_generation(info.config)
    bests = [b for b in store.generation_bests(info.run) if b[0] >= first and b[0] != paper[0]]
    if bests:
        unique, inverse = np.unique(np.stack([genes for _, _, _, genes in bests]), axis=0, return_inverse=True)
        screened = np.mean([evaluate(unique, info.config, info.seed, FIRST_SCREENING_GENERATION + r,
                                     threads=threads, indices=[0] * len(unique)).fitness
                            for r in range(screening)], axis=0)[inverse.ravel()]
        order = sorted(range(len(bests)), key=lambda k: (-screened[k], bests[k][0]))
        bests = [bests[k] for k in order[:candidates - 1]]
    return sorted([paper, *bests], key=lambda b: (-b[2], b[0]))


# The success rule's stages: (repetitions of the 24 orders, candidates kept); the first has
# enough trials (96 per environment) that groups failing 1 % and 2 % of them seldom tie. Stage s
# post-evaluates with seed FIRST_SELECTION_SEED + s, never the seed 0 that reports a champion,
# so the rates it is reported with are not the ones it was chosen on.
SUCCESS_STAGES = ((4, 10), (25, 3), (100, 1))
FIRST_SELECTION_SEED = 11


@dataclass(frozen=True)
class SuccessChoice:
    """``table``: one row per candidate and stage it took part in: run, generation, stage,
    repetitions, the success % in each environment, worst (the lowest of the four), mean, and
    kept (True for those that went on, or for the one chosen at the last stage).
    ``chosen``: the generation kept at the last stage; ``paper``: the paper's champion."""

    run: int
    table: Any
    chosen: int
    paper: int


def choose_by_success(store: RunStore, run: int, every: int = 5, stages: tuple = SUCCESS_STAGES,
                      threads: int = 0) -> SuccessChoice:
    """The champion by the measure the replication reads, success in each environment of the
    paper's post-evaluation, rather than by fitness, which barely separates a group that fails
    2 % of its trials from one that fails 0.5 %. The candidates are the paper's champion and the
    bests of every ``every``-th generation from the run's first champion generation on; each
    stage post-evaluates the survivors of the last (24 orders x its repetitions) and keeps those
    whose worst environment succeeds most (then the highest mean, then the earliest)."""
    import pandas as pd

    from .post import post_evaluate, summarise
    from .simulation import ENVIRONMENTS

    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise StoreError(f"every = {every!r}: expected an integer >= 1")
    info = store.run(run)
    paper = store.leading_generations(run, 1)[0]
    first = first_champion_generation(info.config)
    bests = [b for b in store.generation_bests(run) if b[0] >= first and (b[0] - first) % every == 0]
    candidates = sorted({b[0]: b for b in (paper, *bests)}.values(), key=lambda b: b[0])
    rows = []
    for stage, (repetitions, kept) in enumerate(stages):
        rates: dict[bytes, np.ndarray] = {}
        for _, _, _, genes in candidates:
            if genes.tobytes() not in rates:  # equal genotypes meet the same trials
                trials = post_evaluate(genes, info.config, seed=FIRST_SELECTION_SEED + stage,
                                       repetitions=repetitions, threads=threads)
                rates[genes.tobytes()] = summarise(trials)["success %"].to_numpy()
        scored = [(b, rates[b[3].tobytes()]) for b in candidates]
        ranked = sorted(scored, key=lambda s: (-s[1].min(), -s[1].mean(), s[0][0]))
        survivors = {b[0] for b, _ in ranked[:kept]}
        rows += [{"run": run, "generation": b[0], "stage": stage, "repetitions": repetitions,
                  **dict(zip(ENVIRONMENTS, r)), "worst": r.min(), "mean": r.mean(), "kept": b[0] in survivors}
                 for b, r in scored]
        candidates = [b for b in candidates if b[0] in survivors]
    return SuccessChoice(run, pd.DataFrame(rows), ranked[0][0][0], paper[0])
