"""``duet bench``: simulation speed on a fixed, seeded population of evolved genotypes.

The population (``data/bench_population.f64``) is a paper-preset population after 1000
generations: its trials run long, like those of most of a real run, so the projection is
not flattered by early generations whose robots crash in a few cycles. A robot-cycle is one
robot's sensing, control and motion for one 0.1 s cycle; only cycles actually simulated are
counted.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import resources

import numpy as np

from .config import Config

FULL_EXPERIMENT_GENERATIONS = 10 * 4800


def bench_population() -> np.ndarray:
    raw = resources.files("acoustic_duet").joinpath("data/bench_population.f64").read_bytes()
    return np.frombuffer(raw, dtype="<f8").reshape(-1, 67).copy()


def _timed(population: np.ndarray, config: Config, generations: int, threads: int) -> tuple[float, int]:
    """Seconds and cycles of ``generations`` generations of evolution from ``population``,
    exactly as ``duet evolve`` steps them (evaluation, statistics, breeding)."""
    from . import _core

    evo = _core.Evolution(config.to_json(), 12345, threads, 1000, population)
    cycles = 0
    start = time.perf_counter()
    for _ in range(generations):
        cycles += int(evo.step()["cycles"])
    return time.perf_counter() - start, cycles


def evolve_peak_rss_mb(generations: int = 3) -> float:
    """Peak resident memory of a real ``duet evolve`` (paper preset), in MB."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "acoustic_duet", "evolve", "--generations", str(generations),
                        "--out", os.path.join(tmp, "bench")], check=True, capture_output=True)
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0


def run_bench(threads: int = 0, generations: int = 3, repeats: int = 3) -> dict:
    """Each speed is the median of ``repeats`` measurements, 1-thread and all-thread runs
    alternating, so that a burst of load from another job on the machine moves neither much."""
    config = Config.preset("paper")
    population = bench_population()
    all_threads = threads or os.cpu_count() or 1
    _timed(population, config, 1, all_threads)  # warm up
    one, many = [], []
    for _ in range(repeats):
        one.append(_timed(population, config, generations, 1))
        many.append(_timed(population, config, generations, all_threads))
    # every measurement simulates the same generations, so the cycles are the same in each
    t1, c1 = statistics.median(t for t, _ in one), one[0][1]
    tn, cn = statistics.median(t for t, _ in many), many[0][1]
    seconds_per_generation = tn / generations
    return {
        "robot_cycles_per_second_1_thread": 2 * c1 / t1,
        "robot_cycles_per_second_all_threads": 2 * cn / tn,
        "threads": all_threads,
        "scaling": (2 * cn / tn) / (2 * c1 / t1),
        "seconds_per_generation": seconds_per_generation,
        "mean_cycles_per_trial": cn / (generations * len(population) * 8),
        "repeats": repeats,
        "peak_rss_mb": evolve_peak_rss_mb(),
        "projected_full_experiment_seconds": seconds_per_generation * FULL_EXPERIMENT_GENERATIONS,
    }
