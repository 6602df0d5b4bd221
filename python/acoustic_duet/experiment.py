"""Experiments: conditions x seeds, each an evolutionary run in one run store, computed on the
cores of this machine (``local``) or as Ray tasks on a cluster (``ray``).

Whatever the backend, the driver process alone writes the store: workers send each
generation's statistics and the population that follows it, and the driver commits them one
transaction per generation. A run that is lost (a worker killed, a node gone) is started again
from its last committed generation, and since every random draw is keyed by (seed, generation,
...), the result is the same as if nothing had happened.
"""

from __future__ import annotations

import os
import queue
import threading
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import numpy as np

from . import _core
from .config import Config, ConfigError
from .store import RunInfo, RunStore, StoreError

BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class Condition:
    name: str
    overrides: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Experiment:
    name: str
    preset: str
    generations: int
    seeds: list[int]
    conditions: list[Condition]

    def config(self, condition: Condition) -> Config:
        base = Config.preset(self.preset).with_overrides(f"{k}={_toml(v)}" for k, v in condition.overrides.items())
        return base.with_updates({"ga": {"generations": self.generations}})


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace('"', '\\"') + '"'
    return repr(value)


def load_experiment(path: str | Path) -> Experiment:
    """Reads and checks an experiment file; every condition's config is validated."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise ConfigError(f"cannot read experiment file {str(path)!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"malformed TOML in {str(path)!r}: {exc}") from None
    known = {"name", "preset", "generations", "seeds", "conditions"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigError(f"unknown experiment key {unknown[0]!r} in {str(path)!r}; known: {', '.join(sorted(known))}")
    name = data.get("name", path.stem)
    preset = data.get("preset", "paper")
    generations = data.get("generations", Config.preset(preset)["ga.generations"])
    if isinstance(generations, bool) or not isinstance(generations, int) or generations < 1:
        raise ConfigError(f"generations = {generations!r}: expected an integer >= 1")
    seeds = data.get("seeds", [1])
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and s >= 0 for s in seeds):
        raise ConfigError(f"seeds = {seeds!r}: expected a non-empty list of integers >= 0")
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"seeds = {seeds!r}: each seed once")
    raw = data.get("conditions", {"default": {}})
    if not isinstance(raw, dict) or not raw:
        raise ConfigError("conditions: expected at least one [conditions.NAME] table")
    conditions = []
    for cname, body in raw.items():
        if not isinstance(body, dict) or set(body) - {"set"}:
            raise ConfigError(f"conditions.{cname}: expected only a 'set' table of dotted overrides")
        overrides = body.get("set", {})
        if not isinstance(overrides, dict):
            raise ConfigError(f"conditions.{cname}.set: expected a table such as {{ \"noise.motor\" = 0.2 }}")
        conditions.append(Condition(cname, dict(overrides)))
    exp = Experiment(name, preset, generations, seeds, conditions)
    for c in conditions:
        try:
            exp.config(c)
        except ConfigError as exc:
            raise ConfigError(f"conditions.{c.name}: {exc}") from None
    return exp


def register_runs(out: str | Path, experiment: Experiment, code_version: str) -> list[int]:
    """Adds every (condition, seed) the store does not hold yet; refuses a store whose runs of a
    condition were made with another configuration."""
    with RunStore.open(out, write=True, create=True) as store:
        existing = {(r.condition, r.seed): r for r in store.runs()}
        added = []
        for c in experiment.conditions:
            config = experiment.config(c)
            for seed in experiment.seeds:
                run = existing.get((c.name, seed))
                if run is None:
                    added.append(store.add_run(seed, config, experiment.generations, code_version, c.name))
                elif run.config != config:
                    raise StoreError(f"condition {c.name!r} (seed {seed}) in {str(out)!r} was run with another "
                                     "configuration; use another --out or the original experiment file")
        return added


# --- computing runs ---------------------------------------------------------------------------

@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs to continue a run from its last committed generation."""

    run: int
    seed: int
    config_json: str
    generations: int
    start_generation: Optional[int]
    population: Optional[np.ndarray]


def evolve_task(task: RunTask, threads: int) -> Iterator[tuple[dict, np.ndarray, int, float]]:
    """Yields (statistics, next population, next generation, seconds) per generation."""
    if task.start_generation is None:
        evo = _core.Evolution(task.config_json, task.seed, threads)
    else:
        evo = _core.Evolution(task.config_json, task.seed, threads, task.start_generation, task.population)
    while evo.generation < task.generations:
        started = time.perf_counter()
        stats = evo.step()
        yield stats, evo.population(), evo.generation, time.perf_counter() - started


def _task_for(store: RunStore, info: RunInfo) -> RunTask:
    checkpoint = store.checkpoint(info.run)
    if checkpoint is None and info.done:
        raise StoreError(f"run {info.run} in {str(store.directory)!r} has {info.done} stored generations but no "
                         "checkpoint to continue from")
    generation, population = checkpoint if checkpoint else (None, None)
    return RunTask(info.run, info.seed, info.config.to_json(), info.generations, generation, population)


#: Called in the driver after each committed generation: (run info, statistics, seconds, worker pid).
GenerationHook = Callable[[RunInfo, dict, float, int], None]


class _Driver:
    """The store's only writer: takes messages from workers and commits them."""

    def __init__(self, store: RunStore, stop, on_generation: Optional[GenerationHook]):
        self.store = store
        self.stop = stop
        self.on_generation = on_generation
        self.messages: "queue.Queue[tuple]" = queue.Queue()
        self.infos = {r.run: r for r in store.runs()}

    def commit(self, run: int, stats: dict, population: np.ndarray, generation: int, seconds: float, pid: int) -> None:
        info = self.infos[run]
        self.store.commit_generation(run, stats, population, generation, info.seed, seconds)
        if self.on_generation:
            self.on_generation(info, stats, seconds, pid)

    def take_generation(self, message: tuple, halt: threading.Event) -> None:
        """Commits a ("generation", run, stats, population, generation, seconds, pid) message
        and raises ``halt`` once a stop has been requested or a commit has failed."""
        _, run, stats, population, generation, seconds, pid = message
        try:
            self.commit(run, stats, population, generation, seconds, pid)
        except StoreError:
            halt.set()
            raise
        if self.stop and self.stop.requested:
            halt.set()


def _run_local(driver: _Driver, tasks: list[RunTask], cores: int) -> bool:
    # every run steps on one shared pool of all the cores (the core's pools are per thread
    # count), so when fewer runs than cores remain, the idle cores help the ones left
    workers = max(1, min(cores, len(tasks)))
    threads = cores
    halt = threading.Event()
    pending: "queue.Queue[RunTask]" = queue.Queue()
    for t in tasks:
        pending.put(t)

    def worker() -> None:
        while not halt.is_set():
            try:
                task = pending.get_nowait()
            except queue.Empty:
                break
            try:
                for item in evolve_task(task, threads):
                    driver.messages.put(("generation", task.run, *item, os.getpid()))
                    if halt.is_set():
                        break
                else:
                    driver.messages.put(("finished", task.run))
            except Exception as exc:  # reported to the driver, which raises it
                driver.messages.put(("error", task.run, exc))
                return
        driver.messages.put(("worker_done",))

    pool = [threading.Thread(target=worker, daemon=True) for _ in range(workers)]
    for t in pool:
        t.start()
    alive = workers
    while alive:
        message = driver.messages.get()
        kind = message[0]
        if kind == "generation":
            driver.take_generation(message, halt)
        elif kind == "finished":
            driver.store.set_status(message[1], "finished")
        elif kind == "error":
            halt.set()
            raise message[2]
        else:
            alive -= 1
    for t in pool:
        t.join()
    unfinished = [info for info in driver.store.runs() if info.unfinished]
    for info in unfinished:
        driver.store.set_status(info.run, "stopped")
    return not unfinished


def _ray_remote():
    import ray

    @ray.remote(max_retries=0)
    def evolve_remote(task: RunTask, threads: int):
        pid = os.getpid()
        for stats, population, generation, seconds in evolve_task(task, threads):
            yield stats, population, generation, seconds, pid

    return evolve_remote


def _run_ray(driver: _Driver, tasks: list[RunTask], address: Optional[str], threads: int, attempts: int) -> bool:
    try:
        import ray
    except ImportError:
        raise ConfigError("the ray backend needs Ray: pip install 'acoustic-duet[ray]'") from None
    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False, configure_logging=False)
    remote = _ray_remote().options(num_cpus=threads)
    halt = threading.Event()
    left = {t.run: attempts for t in tasks}

    def follow(task: RunTask) -> None:
        try:
            for ref in remote.remote(task, threads):
                stats, population, generation, seconds, pid = ray.get(ref)
                driver.messages.put(("generation", task.run, stats, population, generation, seconds, pid))
                if halt.is_set():
                    driver.messages.put(("halted", task.run))
                    return
            driver.messages.put(("finished", task.run))
        except Exception as exc:  # a lost worker or node: the driver decides whether to retry
            driver.messages.put(("lost", task.run, exc))

    def start(task: RunTask) -> None:
        threading.Thread(target=follow, args=(task,), daemon=True).start()

    for t in tasks:
        start(t)
    running = len(tasks)
    while running:
        message = driver.messages.get()
        kind, run = message[0], message[1]
        if kind == "generation":
            driver.take_generation(message, halt)
        elif kind == "finished":
            driver.store.set_status(run, "finished")
            running -= 1
        elif kind == "halted":
            driver.store.set_status(run, "stopped")
            running -= 1
        elif kind == "lost":
            left[run] -= 1
            if left[run] <= 0 or halt.is_set():
                driver.store.set_status(run, "stopped")
                raise StoreError(f"run {run} was lost {attempts} times; last error: {message[2]}")
            start(_task_for(driver.store, driver.store.run(run)))
    return not halt.is_set()


def run_unfinished(out: str | Path, backend: str = "local", cores: int = 0, address: Optional[str] = None,
                   stop=None, on_generation: Optional[GenerationHook] = None, ray_threads: int = 1,
                   attempts: int = 3) -> bool:
    """Computes every unfinished run of the store; True when all are finished."""
    if backend not in BACKENDS:
        raise ConfigError(f"backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    with RunStore.open(out, write=True) as store:
        todo = [r for r in store.runs() if r.unfinished]
        tasks = []
        for info in todo:
            task = _task_for(store, info)
            if task.start_generation is not None and task.start_generation >= info.generations:
                store.set_status(info.run, "finished")
            else:
                tasks.append(task)
        if not tasks:
            return True
        driver = _Driver(store, stop, on_generation)
        if backend == "local":
            return _run_local(driver, tasks, cores or os.cpu_count() or 1)
        return _run_ray(driver, tasks, address, ray_threads, attempts)
