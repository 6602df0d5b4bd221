"""Evolutionary runs on a run store: start, continue, verify, load."""

from __future__ import annotations

import signal
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Optional

import numpy as np

from . import _core
from .config import Config
from .evaluation import evaluate, trial_order
from .store import RunInfo, RunStore, StoreError


def code_version() -> str:
    return f"acoustic-duet {_core.__version__}"


class StopFlag:
    """Set by Ctrl-C (SIGINT) or SIGTERM: the current generation finishes and is stored, then
    the run stops cleanly."""

    def __init__(self) -> None:
        self.requested = False

    @contextmanager
    def installed(self) -> Iterator["StopFlag"]:
        def handler(signum, frame):
            self.requested = True

        previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for s, h in previous.items():
                signal.signal(s, h)


#: Called after each stored generation with (run info, statistics dict, seconds it took).
ProgressFn = Callable[[RunInfo, dict, float], None]


def create_runs(out: str | Path, config: Config, runs: int, seed: int, generations: int,
                condition: str = "default") -> list[int]:
    """A new store in ``out`` with ``runs`` runs seeded seed, seed + 1, ..."""
    with RunStore.open(out, write=True, create=True) as store:
        if store.runs():
            raise StoreError(f"{str(out)!r} already holds a run store; continue it with 'duet resume {out}'"
                             " or choose another --out")
        return [store.add_run(seed + r, config, generations, code_version(), condition) for r in range(runs)]


def continue_runs(out: str | Path, threads: int = 0, stop: Optional[StopFlag] = None,
                  progress: Optional[ProgressFn] = None, backend: str = "local", address: Optional[str] = None) -> bool:
    """Continues every unfinished run in the store from its checkpoint, on ``threads`` cores
    (0 = all; several runs share them without oversubscribing) or on Ray. Returns True when
    all runs are finished, False when stopped early."""
    from .experiment import run_unfinished

    hook = (lambda info, stats, seconds, pid: progress(info, stats, seconds)) if progress else None
    return run_unfinished(out, backend=backend, cores=threads, address=address, stop=stop or StopFlag(),
                          on_generation=hook)


@dataclass(frozen=True)
class VerifyResult:
    run: int
    checked: int
    mismatches: list[tuple[int, float, float]]
    code_version: str = ""

    @property
    def ok(self) -> bool:
        return not self.mismatches


def verify_runs(out: str | Path, threads: int = 0, every: int = 1) -> list[VerifyResult]:
    """Re-evaluates each stored generation's best genotype with its original keys (seed,
    generation, index and the generation's trial order) and compares the fitness bit for bit."""
    results = []
    with RunStore.open(out) as store:
        for info in store.runs():
            mismatches, checked = [], 0
            bests = [b for b in store.generation_bests(info.run) if b[0] % every == 0]
            for generation, index, stored, genotype in bests:
                result = evaluate(genotype[None, :], info.config, seed=info.seed, generation=generation,
                                  order=trial_order(info.seed, generation, info.config),
                                  threads=threads, indices=[index])
                again = float(result.fitness[0])
                checked += 1
                if np.float64(again).tobytes() != np.float64(stored).tobytes():
                    mismatches.append((generation, stored, again))
            results.append(VerifyResult(info.run, checked, mismatches, info.code_version))
    return results


class Run:
    """One stored evolutionary run (see :func:`load_run`)."""

    def __init__(self, store_path: Path, info: RunInfo, history):
        self.path = store_path
        self.info = info
        self.run = info.run
        self.config: Config = info.config
        self.seed: int = info.seed
        self.status: str = info.status
        self.history = history

    def best_genotype(self, generation: Optional[int] = None) -> np.ndarray:
        """The best genotype of ``generation``, or with none, the one with the highest
        fitness over the whole run (the paper's post-evaluated champion)."""
        with RunStore.open(self.path) as store:
            return store.best_genotype(self.run, generation)[3]

    def best_record(self, generation: Optional[int] = None) -> tuple[int, int, float, np.ndarray]:
        """(generation, index in that generation, fitness, genotype) of that best."""
        with RunStore.open(self.path) as store:
            return store.best_genotype(self.run, generation)

    def __repr__(self) -> str:
        return (f"Run(run={self.run}, seed={self.seed}, status={self.status!r}, "
                f"generations={len(self.history)}/{self.info.generations})")


def load_run(path: str | Path, run: int = 0) -> Run:
    """Opens run ``run`` of the store in directory ``path`` (or the ``runs.sqlite`` file)."""
    with RunStore.open(path) as store:
        info = store.run(run)
        history = store.history(run)[["generation", "best", "mean", "min", "std", "elapsed"]]
    return Run(Path(path), info, history)
