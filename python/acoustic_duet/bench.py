"""``duet bench``: simulation speed on a fixed, seeded population of evolved genotypes.

The population (``data/bench_population.f64``) is a paper-preset population after 1000
generations: its trials run long (about 730 cycles), as in most of a real run, though the
paper experiment's runs average 630 to 870 cycles (755 over all ten), so the projection is
some 4% optimistic (docs/performance.md). A robot-cycle is one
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
import threading
import time
from collections.abc import Callable, Sequence
from importlib import resources
from typing import Any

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


def _timed_side_by_side(population: np.ndarray, config: Config, generations: int, runs: int) -> tuple[float, int]:
    """Wall seconds and total cycles of ``runs`` evolutions of ``generations`` generations each,
    all at once from one Python thread apiece, sharing one pool of ``runs`` threads: how
    ``duet evolve`` uses the cores when there are at least as many runs as cores (the step
    releases the GIL, so the runs truly overlap)."""
    from . import _core

    evos = [_core.Evolution(config.to_json(), 12345 + k, runs, 1000, population) for k in range(runs)]
    cycles = [0] * runs
    start_line = threading.Barrier(runs + 1)

    def evolve(k: int) -> None:
        start_line.wait()
        for _ in range(generations):
            cycles[k] += int(evos[k].step()["cycles"])

    workers = [threading.Thread(target=evolve, args=(k,)) for k in range(runs)]
    for w in workers:
        w.start()
    start_line.wait()
    start = time.perf_counter()
    for w in workers:
        w.join()
    return time.perf_counter() - start, sum(cycles)


def evolve_peak_rss_mb(generations: int = 3) -> float:
    """Peak resident memory of a real ``duet evolve`` (paper preset), in MB."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "acoustic_duet", "evolve", "--generations", str(generations),
                        "--out", os.path.join(tmp, "bench")], check=True, capture_output=True)
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0


def run_bench(threads: int = 0, generations: int = 3, repeats: int = 3) -> dict:
    """Speeds on 1 thread, on all threads within one run, and with as many runs at once as
    threads, sharing them (as ``duet evolve`` runs the full experiment); each the median of ``repeats``
    measurements taken in turn, so that a burst of load from another job moves none much.
    The projection uses the side-by-side rate, which is how the experiment's ten runs go."""
    from . import _core

    config = Config.preset("paper")
    population = bench_population()
    all_threads = threads or os.cpu_count() or 1
    _timed(population, config, 1, all_threads)  # warm up
    one, many, apart = [], [], []
    for _ in range(repeats):
        one.append(_timed(population, config, generations, 1))
        many.append(_timed(population, config, generations, all_threads))
        apart.append(_timed_side_by_side(population, config, generations, all_threads))

    def rate(measurements: list[tuple[float, int]]) -> tuple[float, float]:
        seconds = statistics.median(t for t, _ in measurements)
        return seconds, 2 * measurements[0][1] / seconds

    t1, rate_1 = rate(one)
    tn, rate_n = rate(many)
    ts, rate_s = rate(apart)
    cycles = many[0][1]
    # `all_threads` runs at once each complete `generations` generations in ts
    experiment_seconds_per_generation = ts / (generations * all_threads)
    return {
        "robot_cycles_per_second_1_thread": rate_1,
        "robot_cycles_per_second_all_threads": rate_n,
        "threads": all_threads,
        "scaling": rate_n / rate_1,
        "robot_cycles_per_second_runs_side_by_side": rate_s,
        "scaling_runs_side_by_side": rate_s / rate_1,
        "seconds_per_generation": tn / generations,
        "seconds_per_generation_runs_side_by_side": experiment_seconds_per_generation,
        "mean_cycles_per_trial": cycles / (generations * len(population) * 8),
        "repeats": repeats,
        "vector_path": _core.vector_path(),
        "peak_rss_mb": evolve_peak_rss_mb(),
        "projected_full_experiment_seconds": experiment_seconds_per_generation * FULL_EXPERIMENT_GENERATIONS,
    }


def _steps_per_second(step: Callable[[Any], object], actions: Sequence[Any], seconds: float) -> float:
    """Calls of ``step(action)`` per second over about ``seconds``, cycling through ``actions``."""
    calls, start = 0, time.perf_counter()
    while True:
        for a in actions:
            step(a)
        calls += len(actions)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls / elapsed


def _random_actions(rng: np.random.Generator, worlds: int, count: int = 16) -> list[np.ndarray]:
    """Joint actions (worlds, 2, 4): wheels uniform over the model's range, speaker and Sc in [0, 1]."""
    out = []
    for _ in range(count):
        a = rng.uniform(size=(worlds, 2, 4))
        a[..., :2] = rng.uniform(-6.5, 6.5, size=(worlds, 2, 2))
        out.append(a)
    return out


def run_env_bench(sizes: tuple[int, ...] = (1, 64, 1024), seconds: float = 2.0, repeats: int = 3,
                  threads: int = 0) -> dict[str, Any]:
    """Robot-steps per second of :class:`VectorEnv` at each size, against a Python loop of
    ``Simulation.step`` in the same run (random actions, a new trial whenever one ends); each
    figure the median of ``repeats`` measurements taken in turn. A robot-step is one robot's
    cycle, so a step of N worlds is 2 N robot-steps."""
    from . import _core
    from .environments import VectorEnv
    from .simulation import Simulation

    rng = np.random.default_rng(12345)
    sim = Simulation("E10", seed=1)
    sim_actions = [(a[0, :, :2].tolist(), (a[0, :, 2] >= 0.5).tolist()) for a in _random_actions(rng, 1, 64)]

    def sim_step(action: tuple[list[list[float]], list[bool]]) -> None:
        try:
            sim.step(*action)
        except ValueError:  # the trial has ended
            sim.new_trial("E10")

    envs = {}
    for n in sizes:
        env = VectorEnv(n, threads=threads)
        env.reset(seed=1)
        envs[n] = (env, _random_actions(rng, n))
    rates: dict[str, list[float]] = {"simulation": []}
    rates.update({str(n): [] for n in sizes})
    for _ in range(repeats):
        rates["simulation"].append(2 * _steps_per_second(sim_step, sim_actions, seconds))
        for n, (env, actions) in envs.items():
            rates[str(n)].append(2 * n * _steps_per_second(env.step, actions, seconds))
    simulation = statistics.median(rates["simulation"])
    # how fast this machine runs the evaluation loop at the moment, for comparing runs
    seconds_1, cycles_1 = _timed(bench_population(), Config.preset("paper"), 1, 1)
    result: dict[str, Any] = {
        "robot_steps_per_second_simulation_loop": simulation,
        "vector_env": {n: {"robot_steps_per_second": statistics.median(rates[str(n)]),
                           "times_simulation_loop": statistics.median(rates[str(n)]) / simulation}
                       for n in sizes},
        "robot_cycles_per_second_evaluation_1_thread": 2 * cycles_1 / seconds_1,
        "threads": next(iter(envs.values()))[0].threads if envs else 0,
        "repeats": repeats,
        "seconds_per_measurement": seconds,
        "vector_path": _core.vector_path(),
    }
    return result
