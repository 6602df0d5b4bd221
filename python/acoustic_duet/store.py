"""The run store: one SQLite database (WAL mode) per output directory.

Tables: ``runs`` (seed, resolved config, code version, target generations, status, timings),
``generations`` (per-generation statistics, the best genotype, every fitness), and
``checkpoints`` (the population of the next generation). Every generation is written in one
transaction, so a kill at any moment loses at most the generation in progress.

Random draws are keyed by (seed, generation, genotype, trial), so the generator state a resume
needs is fully given by the run's seed and the checkpoint's generation number; it is recorded
as such in ``checkpoints.rng``.

One process at a time may write: a writer holds an exclusive lock on ``DIR/store.lock``.
"""

from __future__ import annotations

import fcntl
import json
import os
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Optional

import numpy as np

from .config import Config

DB_NAME = "runs.sqlite"
LOCK_NAME = "store.lock"
SCHEMA_VERSION = 1

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    run INTEGER PRIMARY KEY,
    condition TEXT NOT NULL DEFAULT 'default',
    seed INTEGER NOT NULL,
    config TEXT NOT NULL,
    code_version TEXT NOT NULL,
    generations INTEGER NOT NULL,
    status TEXT NOT NULL,
    created REAL NOT NULL,
    updated REAL NOT NULL,
    elapsed REAL NOT NULL DEFAULT 0
);
CREATE TABLE IF NOT EXISTS generations (
    run INTEGER NOT NULL REFERENCES runs(run),
    generation INTEGER NOT NULL,
    best REAL NOT NULL,
    mean REAL NOT NULL,
    min REAL NOT NULL,
    std REAL NOT NULL,
    best_index INTEGER NOT NULL,
    best_genotype BLOB NOT NULL,
    fitness BLOB NOT NULL,
    cycles INTEGER NOT NULL,
    elapsed REAL NOT NULL,
    PRIMARY KEY (run, generation)
);
CREATE TABLE IF NOT EXISTS post_evaluations (
    post INTEGER PRIMARY KEY,
    run INTEGER NOT NULL REFERENCES runs(run),
    genotype_label TEXT NOT NULL,
    generation INTEGER NOT NULL,
    genotype BLOB NOT NULL,
    seed INTEGER NOT NULL,
    repetitions INTEGER NOT NULL,
    intervention TEXT NOT NULL,
    code_version TEXT NOT NULL,
    created REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS post_trials (
    post INTEGER NOT NULL REFERENCES post_evaluations(post),
    evaluation INTEGER NOT NULL,
    "order" INTEGER NOT NULL,
    repetition INTEGER NOT NULL,
    trial INTEGER NOT NULL,
    environment TEXT NOT NULL,
    outcome TEXT NOT NULL,
    cycles INTEGER NOT NULL,
    lower_robot INTEGER NOT NULL,
    phase2_cycles INTEGER NOT NULL,
    sc_correct_lower INTEGER NOT NULL,
    sc_correct_upper INTEGER NOT NULL,
    F REAL NOT NULL,
    PRIMARY KEY (post, evaluation, trial)
);
CREATE TABLE IF NOT EXISTS checkpoints (
    run INTEGER PRIMARY KEY REFERENCES runs(run),
    generation INTEGER NOT NULL,
    population BLOB NOT NULL,
    rng TEXT NOT NULL
);
"""


class StoreError(ValueError):
    """A run store that is missing, corrupt, busy or asked for something it does not hold."""


def _blob(array: np.ndarray) -> bytes:
    return np.ascontiguousarray(array, dtype="<f8").tobytes()


def _array(blob: bytes, shape: tuple[int, ...]) -> np.ndarray:
    return np.frombuffer(blob, dtype="<f8").reshape(shape).copy()


@dataclass(frozen=True)
class RunInfo:
    run: int
    condition: str
    seed: int
    config: Config
    code_version: str
    generations: int
    status: str
    done: int
    elapsed: float


class RunStore:
    """Access to ``DIR/runs.sqlite``. Open with ``RunStore.open(dir, write=...)``."""

    def __init__(self, directory: Path, connection: sqlite3.Connection, lock_file: Optional[Any]):
        self.directory = directory
        self._db = connection
        self._lock = lock_file

    # opening ------------------------------------------------------------------------------
    @classmethod
    def path_of(cls, location: str | os.PathLike) -> Path:
        p = Path(location)
        return p / DB_NAME if p.is_dir() or p.suffix != ".sqlite" else p

    @classmethod
    def open(cls, location: str | os.PathLike, write: bool = False, create: bool = False) -> "RunStore":
        db_path = cls.path_of(location)
        directory = db_path.parent
        if not db_path.exists() and not create:
            raise StoreError(f"no run store at {str(location)!r} (expected {str(db_path)!r})")
        lock = None
        if write:
            directory.mkdir(parents=True, exist_ok=True)
            lock = open(directory / LOCK_NAME, "a+")
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                lock.seek(0)
                holder = lock.read().strip() or "another process"
                lock.close()
                raise StoreError(f"run store {str(directory)!r} is being written by {holder}; "
                                 "wait for it to finish or stop it first") from None
            lock.seek(0)
            lock.truncate()
            lock.write(f"process {os.getpid()}")
            lock.flush()
        try:
            db = sqlite3.connect(db_path, isolation_level=None, timeout=30)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=NORMAL")
            if write:
                db.executescript(SCHEMA)
                db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            elif db.execute("SELECT count(*) FROM sqlite_master WHERE name = 'post_evaluations'").fetchone()[0] == 0:
                db.executescript(SCHEMA)  # a store written before post-evaluations were stored
            version = db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        except sqlite3.DatabaseError as exc:
            if lock:
                lock.close()
            raise StoreError(f"{str(db_path)!r} is not a readable run store ({exc})") from None
        if version is None or int(version[0]) != SCHEMA_VERSION:
            raise StoreError(f"{str(db_path)!r} has store schema {version and version[0]}, expected {SCHEMA_VERSION}")
        return cls(directory, db, lock)

    def close(self) -> None:
        self._db.close()
        if self._lock:
            fcntl.flock(self._lock, fcntl.LOCK_UN)
            self._lock.close()
            self._lock = None

    def __enter__(self) -> "RunStore":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _transaction(self):
        db = self._db

        class _Tx:
            def __enter__(self_inner):
                db.execute("BEGIN IMMEDIATE")

            def __exit__(self_inner, kind, *rest):
                db.execute("COMMIT" if kind is None else "ROLLBACK")

        return _Tx()

    # runs ---------------------------------------------------------------------------------
    def add_run(self, seed: int, config: Config, generations: int, code_version: str,
                condition: str = "default") -> int:
        """Registers a run (numbered from 0) and returns its number."""
        now = time.time()
        with self._transaction():
            run = self._db.execute("SELECT coalesce(max(run) + 1, 0) FROM runs").fetchone()[0]
            self._db.execute(
                "INSERT INTO runs (run, condition, seed, config, code_version, generations, status, created, updated)"
                " VALUES (?, ?, ?, ?, ?, ?, 'new', ?, ?)",
                (run, condition, seed, config.to_json(), code_version, generations, now, now))
        return int(run)

    def runs(self) -> list[RunInfo]:
        rows = self._db.execute(
            "SELECT r.run, r.condition, r.seed, r.config, r.code_version, r.generations, r.status, r.elapsed,"
            " (SELECT count(*) FROM generations g WHERE g.run = r.run) FROM runs r ORDER BY r.run").fetchall()
        return [RunInfo(run=r[0], condition=r[1], seed=r[2], config=Config(json.loads(r[3])), code_version=r[4],
                        generations=r[5], status=r[6], elapsed=r[7], done=r[8]) for r in rows]

    def run(self, run: int) -> RunInfo:
        for info in self.runs():
            if info.run == run:
                return info
        known = [i.run for i in self.runs()]
        raise StoreError(f"run {run} is not in {str(self.directory)!r} (runs: {known or 'none'})")

    def set_status(self, run: int, status: str) -> None:
        self._db.execute("UPDATE runs SET status = ?, updated = ? WHERE run = ?", (status, time.time(), run))

    # generations --------------------------------------------------------------------------
    def commit_generation(self, run: int, stats: dict, next_population: np.ndarray, next_generation: int,
                          seed: int, elapsed: float) -> None:
        """Writes one generation's statistics and the checkpoint that follows it, atomically."""
        rng = json.dumps({"seed": seed, "generation": next_generation,
                          "streams": "keyed by (seed, generation, genotype, trial)"})
        with self._transaction():
            self._db.execute(
                "INSERT INTO generations VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (run, int(stats["generation"]), float(stats["best"]), float(stats["mean"]), float(stats["min"]),
                 float(stats["std"]), int(stats["best_index"]), _blob(stats["best_genotype"]),
                 _blob(stats["fitness"]), int(stats["cycles"]), float(elapsed)))
            self._db.execute(
                "INSERT INTO checkpoints VALUES (?, ?, ?, ?) ON CONFLICT(run) DO UPDATE SET"
                " generation = excluded.generation, population = excluded.population, rng = excluded.rng",
                (run, next_generation, _blob(next_population), rng))
            self._db.execute("UPDATE runs SET status = 'running', updated = ?, elapsed = elapsed + ? WHERE run = ?",
                             (time.time(), float(elapsed), run))

    def checkpoint(self, run: int) -> Optional[tuple[int, np.ndarray]]:
        row = self._db.execute("SELECT generation, population FROM checkpoints WHERE run = ?", (run,)).fetchone()
        if row is None:
            return None
        population = np.frombuffer(row[1], dtype="<f8")
        return int(row[0]), population.reshape(-1, 67).copy()

    def history(self, run: int):
        import pandas as pd

        return pd.read_sql_query(
            "SELECT generation, best, mean, min, std, elapsed, best_index, cycles FROM generations"
            " WHERE run = ? ORDER BY generation", self._db, params=(run,))

    def best_genotype(self, run: int, generation: Optional[int] = None) -> tuple[int, int, float, np.ndarray]:
        """(generation, index, fitness, genotype) of a generation's best, or, with no
        generation, of the best over the whole run."""
        if generation is None:
            row = self._db.execute(
                "SELECT generation, best_index, best, best_genotype FROM generations WHERE run = ?"
                " ORDER BY best DESC, generation ASC LIMIT 1", (run,)).fetchone()
        else:
            row = self._db.execute(
                "SELECT generation, best_index, best, best_genotype FROM generations WHERE run = ? AND generation = ?",
                (run, generation)).fetchone()
        if row is None:
            where = "any generation" if generation is None else f"generation {generation}"
            raise StoreError(f"run {run} has no stored {where}")
        return int(row[0]), int(row[1]), float(row[2]), _array(row[3], (67,))

    def generation_bests(self, run: int) -> Iterator[tuple[int, int, float, np.ndarray]]:
        for g, i, f, blob in self._db.execute(
                "SELECT generation, best_index, best, best_genotype FROM generations WHERE run = ? ORDER BY generation",
                (run,)):
            yield int(g), int(i), float(f), _array(blob, (67,))

    def copy_champions(self, target: str | os.PathLike) -> list[int]:
        """A new store at ``target`` holding every run (seed, config, condition, code version)
        with only the generation row of its champion, the genotype with the highest fitness
        over the run, together with the keys that re-evaluate it (seed, generation, index)."""
        dest = RunStore.open(target, write=True, create=True)
        try:
            if dest.runs():
                raise StoreError(f"{str(target)!r} already holds a run store")
            copied = []
            for info in self.runs():
                if info.done == 0:
                    continue
                g, _, _, _ = self.best_genotype(info.run)
                row = self._db.execute("SELECT * FROM generations WHERE run = ? AND generation = ?",
                                       (info.run, g)).fetchone()
                run = dest.add_run(info.seed, info.config, info.generations, info.code_version, info.condition)
                with dest._transaction():
                    dest._db.execute(f"INSERT INTO generations VALUES ({', '.join('?' * 11)})", (run, *row[1:]))
                    dest._db.execute("UPDATE runs SET status = 'finished', elapsed = ? WHERE run = ?",
                                     (info.elapsed, run))
                copied.append(run)
            dest._db.execute("VACUUM")
            return copied
        finally:
            dest.close()

    # post-evaluations --------------------------------------------------------------------
    def add_post_evaluation(self, run: int, label: str, generation: int, genotype: np.ndarray, seed: int,
                            repetitions: int, intervention: str, code_version: str, trials) -> int:
        """Stores a post-evaluation and its trials in one transaction; returns its number."""
        with self._transaction():
            post = self._db.execute("SELECT coalesce(max(post) + 1, 0) FROM post_evaluations").fetchone()[0]
            self._db.execute("INSERT INTO post_evaluations VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                             (post, run, label, generation, _blob(genotype), seed, repetitions, intervention,
                              code_version, time.time()))
            columns = ["evaluation", "order", "repetition", "trial", "environment", "outcome", "cycles",
                       "lower_robot", "phase2_cycles", "sc_correct_lower", "sc_correct_upper", "F"]
            rows = [(post, *r) for r in trials[columns].itertuples(index=False, name=None)]
            self._db.executemany(f"INSERT INTO post_trials VALUES ({', '.join('?' * 13)})",
                                 [tuple(int(v) if isinstance(v, np.integer) else v for v in r) for r in rows])
        return int(post)

    def post_evaluations(self, run: Optional[int] = None):
        import pandas as pd

        sql = ("SELECT post, run, genotype_label, generation, seed, repetitions, intervention, created"
               " FROM post_evaluations")
        params: tuple = ()
        if run is not None:
            sql += " WHERE run = ?"
            params = (run,)
        return pd.read_sql_query(sql + " ORDER BY post", self._db, params=params)

    def post_trials(self, post: int):
        import pandas as pd

        return pd.read_sql_query('SELECT * FROM post_trials WHERE post = ? ORDER BY evaluation, trial', self._db,
                                 params=(post,))

    def post_genotype(self, post: int) -> np.ndarray:
        row = self._db.execute("SELECT genotype FROM post_evaluations WHERE post = ?", (post,)).fetchone()
        if row is None:
            raise StoreError(f"no post-evaluation {post}")
        return _array(row[0], (67,))

    def table(self, name: str):
        import pandas as pd

        if name == "runs":
            return pd.read_sql_query("SELECT * FROM runs ORDER BY run", self._db)
        if name == "generations":
            frame = pd.read_sql_query(
                "SELECT run, generation, best, mean, min, std, best_index, cycles, elapsed, best_genotype"
                " FROM generations ORDER BY run, generation", self._db)
            genes = np.array([_array(b, (67,)) for b in frame.pop("best_genotype")]).reshape(-1, 67)
            return pd.concat([frame, pd.DataFrame(genes, columns=[f"g{k}" for k in range(67)])], axis=1)
        if name in ("post_evaluations", "post_trials"):
            return pd.read_sql_query(f"SELECT * FROM {name}", self._db).drop(columns=["genotype"], errors="ignore")
        raise StoreError(f"unknown table {name!r}")
