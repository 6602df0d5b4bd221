"""The run store: one SQLite database (WAL mode) per output directory.

Tables: ``runs`` (seed, resolved config, code version, target generations, status, timings),
``generations`` (per-generation statistics, the best genotype, every fitness), and
``checkpoints`` (the population of the next generation). Every generation is written in one
transaction, so a kill at any moment loses at most the generation in progress.

Random draws are keyed by (seed, generation, genotype, trial), so the generator state a resume
needs is fully given by the run's seed and the checkpoint's generation number; it is recorded
as such in ``checkpoints.rng``.

One process at a time may write: a writer holds an exclusive lock on ``DIR/store.lock``.

A store is never written to once it is found damaged: opening one to write runs SQLite's
``quick_check`` first, and every SQLite error is raised as a :class:`StoreError` naming the
file (``duet salvage`` copies what is still readable into a new store).
"""

from __future__ import annotations

import fcntl
import functools
import json
import os
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np

from . import _core
from .config import Config

DB_NAME = "runs.sqlite"
LOCK_NAME = "store.lock"
SCHEMA_VERSION = 1
#: How a run's champion is chosen among the generations that tie at its highest fitness: the
#: SQL order of their generation numbers (docs/replication.md, choosing the champion).
CHAMPION_TIES = {"first": "ASC", "last": "DESC"}
#: The status of a salvaged run whose checkpoint was lost: kept to be read, never continued.
READ_ONLY = "read-only"

# primary SQLite result codes (the low byte of an extended code)
SQLITE_IOERR, SQLITE_CORRUPT, SQLITE_FULL, SQLITE_NOTADB = 10, 11, 13, 26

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


class StoreDamaged(StoreError):
    """A run store whose file SQLite finds damaged; it is not written to."""


def salvage_hint(db_path: Path) -> str:
    return f"copy what is still readable into a new store with: duet salvage {str(db_path.parent)!r} --out NEWDIR"


def sqlite_cause(exc: Optional[BaseException]) -> Optional[sqlite3.Error]:
    """The SQLite error behind ``exc``, which pandas wraps in its own DatabaseError."""
    while exc is not None and not isinstance(exc, sqlite3.Error):
        exc = exc.__cause__ or exc.__context__
    return exc


def _primary_code(error: sqlite3.Error) -> Optional[int]:
    code = getattr(error, "sqlite_errorcode", None)
    return None if code is None else code & 0xFF


def connect_read_only(db_path: Path) -> sqlite3.Connection:
    """A connection that cannot change the file, not even by checkpointing its write-ahead log
    on close; without a log it creates none either."""
    immutable = "" if Path(f"{db_path}-wal").exists() else "&immutable=1"
    return sqlite3.connect(f"{db_path.resolve().as_uri()}?mode=ro{immutable}", uri=True, timeout=30)


def damage_found(db_path: Path) -> Optional[str]:
    """What SQLite's ``quick_check`` finds wrong with an existing store file, or None when it
    finds nothing (a file that is no database at all, or cannot be opened, opening it reports)."""
    try:
        db = connect_read_only(db_path)
    except sqlite3.Error:
        return None
    try:
        rows = db.execute("PRAGMA quick_check").fetchall()
        problems = [line for row in rows for line in str(row[0]).splitlines() if not line.startswith("***")]
    except sqlite3.DatabaseError as exc:
        if _primary_code(exc) not in (SQLITE_CORRUPT, SQLITE_IOERR):
            return None
        # the check stops at the first page it cannot read: say which tables hold such a page
        problems = [f"{exc}{_unreadable_tables(db)}"]
    finally:
        db.close()
    if problems == ["ok"]:
        return None
    more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
    return problems[0] + more


def _unreadable_tables(db: sqlite3.Connection) -> str:
    try:
        tables = [row[0] for row in db.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")]
    except sqlite3.DatabaseError:
        return " in the schema itself"
    unreadable = []
    for table in tables:
        try:
            db.execute(f'SELECT count(*) FROM "{table}" NOT INDEXED').fetchone()
        except sqlite3.DatabaseError:
            unreadable.append(table)
    return f" in table {', '.join(unreadable)}" if unreadable else ""


def _guarded(method):
    """Raises the SQLite errors of a store method as StoreErrors that name the file."""

    @functools.wraps(method)
    def guarded(self: "RunStore", *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except StoreError:
            raise
        except (sqlite3.Error, OSError) as exc:
            error = sqlite_cause(exc)
            if error is None:
                raise
            raise self.failure(error) from None

    return guarded


def _blob(array: np.ndarray) -> bytes:
    return np.ascontiguousarray(array, dtype="<f8").tobytes()


def _array(blob: bytes, shape: tuple[int, ...]) -> np.ndarray:
    return np.frombuffer(blob, dtype="<f8").reshape(shape).copy()


def first_champion_generation(config: Config) -> int:
    """The first generation of a run that can give its champion: the first after the oracle's
    stage and handover (0 for a run with neither); the core's rule, so stored configs take its
    defaults."""
    return _core.first_champion_generation(config.to_json())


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

    @property
    def unfinished(self) -> bool:
        """Still to be computed: neither finished nor salvaged read-only."""
        return self.status not in ("finished", READ_ONLY)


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
    def open(cls, location: str | os.PathLike, write: bool = False, create: bool = False,
             check: Optional[bool] = None) -> "RunStore":
        """``check`` (by default, when writing) runs ``quick_check`` on an existing store
        first and refuses a damaged one."""
        db_path = cls.path_of(location)
        directory = db_path.parent
        if not db_path.exists() and not create:
            raise StoreError(f"no run store at {str(location)!r} (expected {str(db_path)!r})")
        lock = cls._lock_for_writing(directory) if write else None
        db = None
        try:
            if (write if check is None else check) and db_path.exists():
                problem = damage_found(db_path)
                if problem:
                    raise StoreDamaged(f"{str(db_path)!r} is damaged: SQLite's quick_check found: {problem}; "
                                       f"nothing was written to it; {salvage_hint(db_path)}")
            db = sqlite3.connect(db_path, isolation_level=None, timeout=30)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=NORMAL")
            if write:
                db.executescript(SCHEMA)
                db.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
            elif db.execute("SELECT count(*) FROM sqlite_master WHERE name = 'post_evaluations'").fetchone()[0] == 0:
                db.executescript(SCHEMA)  # a store written before post-evaluations were stored
            version = db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
            if version is None or int(version[0]) != SCHEMA_VERSION:
                raise StoreError(f"{str(db_path)!r} has store schema {version and version[0]}, "
                                 f"expected {SCHEMA_VERSION}")
        except (StoreError, sqlite3.DatabaseError) as exc:
            if db is not None:
                db.close()
            if lock:
                lock.close()
            if isinstance(exc, StoreError):
                raise
            if _primary_code(exc) == SQLITE_CORRUPT:
                raise StoreDamaged(f"{str(db_path)!r} is damaged ({exc}); {salvage_hint(db_path)}") from None
            raise StoreError(f"{str(db_path)!r} is not a readable run store ({exc}); if it is a damaged one, "
                             f"{salvage_hint(db_path)}") from None
        return cls(directory, db, lock)

    @staticmethod
    def _lock_for_writing(directory: Path):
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
        try:
            lock.seek(0)
            lock.truncate()
            lock.write(f"process {os.getpid()}")
            lock.flush()
        except OSError:  # the holder's name is only informative: a full disk must not stop a resume here
            pass
        return lock

    def close(self) -> None:
        self._db.close()
        if self._lock:
            fcntl.flock(self._lock, fcntl.LOCK_UN)
            self._lock.close()
            self._lock = None

    @property
    def db_path(self) -> Path:
        return self.directory / DB_NAME

    def failure(self, error: sqlite3.Error) -> StoreError:
        """The StoreError that says what an SQLite error means for this store."""
        where = repr(str(self.db_path))
        code = _primary_code(error)
        if code in (SQLITE_CORRUPT, SQLITE_NOTADB):
            return StoreDamaged(f"{where} is damaged ({error}); {salvage_hint(self.db_path)}")
        if code == SQLITE_FULL:
            return StoreError(f"cannot write to {where}: the disk (or SQLite's page limit) is full; "
                              "nothing already stored is lost")
        return StoreError(f"{where}: {error}")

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
                if kind is None:
                    try:
                        db.execute("COMMIT")
                    except sqlite3.Error:
                        if db.in_transaction:  # a failed COMMIT (a full disk) leaves it open
                            db.execute("ROLLBACK")
                        raise
                elif db.in_transaction:  # SQLite may have rolled it back already (a full disk)
                    db.execute("ROLLBACK")

        return _Tx()

    # runs ---------------------------------------------------------------------------------
    @_guarded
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

    @_guarded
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

    @_guarded
    def set_status(self, run: int, status: str) -> None:
        self._db.execute("UPDATE runs SET status = ?, updated = ? WHERE run = ?", (status, time.time(), run))

    # generations --------------------------------------------------------------------------
    def commit_generation(self, run: int, stats: dict, next_population: np.ndarray, next_generation: int,
                          seed: int, elapsed: float) -> None:
        """Writes one generation's statistics and the checkpoint that follows it, atomically."""
        try:
            self._commit_generation(run, stats, next_population, next_generation, seed, elapsed)
        except sqlite3.Error as exc:
            if _primary_code(exc) in (SQLITE_CORRUPT, SQLITE_NOTADB):
                raise self.failure(exc) from None
            full = _primary_code(exc) == SQLITE_FULL
            reason = "the disk (or SQLite's page limit) is full" if full else str(exc)
            then = "free some space, then continue" if full else "continue, once that is fixed,"
            raise StoreError(f"{reason}: generation {int(stats['generation'])} of run {run} could not be stored in "
                             f"{str(self.db_path)!r}, so the runs stopped; every generation stored before it is kept; "
                             f"{then} with: duet resume {str(self.directory)!r}") from None

    def _commit_generation(self, run: int, stats: dict, next_population: np.ndarray, next_generation: int,
                           seed: int, elapsed: float) -> None:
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

    @_guarded
    def checkpoint(self, run: int) -> Optional[tuple[int, np.ndarray]]:
        row = self._db.execute("SELECT generation, population FROM checkpoints WHERE run = ?", (run,)).fetchone()
        if row is None:
            return None
        population = np.frombuffer(row[1], dtype="<f8")
        return int(row[0]), population.reshape(-1, 67).copy()

    @_guarded
    def history(self, run: int):
        import pandas as pd

        return pd.read_sql_query(
            "SELECT generation, best, mean, min, std, elapsed, best_index, cycles FROM generations"
            " WHERE run = ? ORDER BY generation", self._db, params=(run,))

    @_guarded
    def best_genotype(self, run: int, generation: Optional[int] = None,
                      ties: str = "first") -> tuple[int, int, float, np.ndarray]:
        """(generation, index, fitness, genotype) of a generation's best, or, with no
        generation, of the best over the whole run: of the generations whose best reached the
        run's highest fitness, the first (``ties="first"``) or the last (``"last"``)."""
        if generation is None:
            return self.leading_generations(run, 1, ties)[0]
        row = self._db.execute(
            "SELECT generation, best_index, best, best_genotype FROM generations WHERE run = ? AND generation = ?",
            (run, generation)).fetchone()
        if row is None:
            raise StoreError(f"run {run} has no stored generation {generation}")
        return int(row[0]), int(row[1]), float(row[2]), _array(row[3], (67,))

    @_guarded
    def leading_generations(self, run: int, count: int,
                            ties: str = "first") -> list[tuple[int, int, float, np.ndarray]]:
        """(generation, index, fitness, genotype) of the ``count`` generations whose best has
        the highest fitness, highest first and, among equals, the earliest first (``ties="first"``)
        or the latest (``"last"``); a run evolved incrementally is judged only on the generations
        after its oracle stage."""
        if ties not in CHAMPION_TIES:
            raise StoreError(f"ties {ties!r}: expected one of {', '.join(CHAMPION_TIES)}")
        first = first_champion_generation(self.run(run).config)
        rows = self._db.execute(
            "SELECT generation, best_index, best, best_genotype FROM generations WHERE run = ? AND generation >= ?"
            f" ORDER BY best DESC, generation {CHAMPION_TIES[ties]} LIMIT ?", (run, first, count)).fetchall()
        if not rows and first:
            raise StoreError(f"run {run} has no stored generation after its oracle stage "
                             f"(generation {first}: controller.oracle_generations + oracle_handover)")
        if not rows:
            raise StoreError(f"run {run} has no stored generation")
        return [(int(g), int(i), float(f), _array(blob, (67,))) for g, i, f, blob in rows]

    @_guarded
    def generation_bests(self, run: int) -> list[tuple[int, int, float, np.ndarray]]:
        rows = self._db.execute(
            "SELECT generation, best_index, best, best_genotype FROM generations WHERE run = ? ORDER BY generation",
            (run,)).fetchall()
        return [(int(g), int(i), float(f), _array(blob, (67,))) for g, i, f, blob in rows]

    @_guarded
    def copy_champions(self, target: str | os.PathLike, also: Optional[dict[int, list[int]]] = None,
                       ties: str = "first", chosen: Optional[dict[int, int]] = None) -> list[int]:
        """A new store at ``target`` holding every run (seed, config, condition, code version)
        with only the generation row of its champion, the genotype with the highest fitness
        over the run (the first or the last generation to reach it, by ``ties``) or the
        generation ``chosen`` names for the run ({run: generation}), together with the keys
        that re-evaluate it (seed, generation, index); ``also`` names more generations to keep,
        by run ({run: [generation, ...]}). In the copy the champion is the run's best with
        either tie rule, so a kept generation that would take its place is refused."""
        also, chosen = also or {}, chosen or {}
        infos = self.runs()
        for run in (set(also) | set(chosen)) - {info.run for info in infos if info.done}:
            raise StoreError(f"run {run} has no stored generation to copy")
        champions = []  # read before the new store is made, so that a damaged store leaves none behind
        for info in infos:
            if info.done:
                g, _, champion_fitness, _ = self.best_genotype(info.run, chosen.get(info.run), ties=ties)
                rows = []
                for k in sorted({g, *also.get(info.run, [])}):
                    row = self._db.execute("SELECT * FROM generations WHERE run = ? AND generation = ?",
                                           (info.run, k)).fetchone()
                    if row is None:
                        raise StoreError(f"run {info.run} has no stored generation {k} to copy")
                    if row[2] > champion_fitness or (k < g and row[2] == champion_fitness):  # row: run, generation, best, ...
                        raise StoreError(f"run {info.run}: generation {k} (fitness {row[2]:.4f}) would take the place "
                                         f"of the champion (generation {g}, fitness {champion_fitness:.4f}) in the copy")
                    rows.append(row)
                champions.append((info, rows))
        dest = RunStore.open(target, write=True, create=True)
        try:
            if dest.runs():
                raise StoreError(f"{str(target)!r} already holds a run store")
            copied = []
            for info, rows in champions:
                # a run stopped early is recorded with the generations it had, not those planned
                run = dest.add_run(info.seed, info.config, min(info.done, info.generations), info.code_version,
                                   info.condition)
                with dest._transaction():
                    for row in rows:
                        dest._db.execute(f"INSERT INTO generations VALUES ({', '.join('?' * 11)})", (run, *row[1:]))
                    dest._db.execute("UPDATE runs SET status = 'finished', elapsed = ? WHERE run = ?",
                                     (info.elapsed, run))
                copied.append(run)
            dest._db.execute("VACUUM")
            return copied
        finally:
            dest.close()

    #: The tables whose rows are a store's content, in the order rows can be inserted.
    CONTENT_TABLES = ("runs", "generations", "checkpoints", "post_evaluations", "post_trials")

    @_guarded
    def write_rows(self, rows: dict[str, list[tuple]]) -> None:
        """Inserts whole rows (every column, in schema order) into an empty store, all in one
        transaction: the copy ``duet salvage`` makes."""
        if self.runs():
            raise StoreError(f"{str(self.directory)!r} already holds a run store")
        with self._transaction():
            for table in self.CONTENT_TABLES:
                if rows.get(table):
                    marks = ", ".join("?" * len(rows[table][0]))
                    self._db.executemany(f"INSERT INTO {table} VALUES ({marks})", rows[table])

    # post-evaluations --------------------------------------------------------------------
    @_guarded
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

    @_guarded
    def post_evaluations(self, run: Optional[int] = None):
        import pandas as pd

        sql = ("SELECT post, run, genotype_label, generation, seed, repetitions, intervention, created"
               " FROM post_evaluations")
        params: tuple = ()
        if run is not None:
            sql += " WHERE run = ?"
            params = (run,)
        return pd.read_sql_query(sql + " ORDER BY post", self._db, params=params)

    @_guarded
    def post_trials(self, post: int):
        import pandas as pd

        return pd.read_sql_query('SELECT * FROM post_trials WHERE post = ? ORDER BY evaluation, trial', self._db,
                                 params=(post,))

    @_guarded
    def post_genotype(self, post: int) -> np.ndarray:
        row = self._db.execute("SELECT genotype FROM post_evaluations WHERE post = ?", (post,)).fetchone()
        if row is None:
            raise StoreError(f"no post-evaluation {post}")
        return _array(row[0], (67,))

    @_guarded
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
