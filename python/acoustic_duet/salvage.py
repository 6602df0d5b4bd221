"""``duet salvage``: what can still be read from a damaged run store, copied into a new one.

Rows are read in two ways. Through SQLite, rowid range by rowid range, halving a range that
fails until what fails is single rows (this reads the write-ahead log too); and straight from
the leaf pages of the file, which finds the intact rows that a damaged interior page, or a
damaged first page, hides from SQLite. A row is kept only if it holds together: a configuration
the core accepts, statistics that agree with the generation's fitness array, genes in [0, 1],
a checkpoint whose first genotype is the previous generation's best (the elite, copied first).

A run resumes from its checkpoint, and since every random draw is keyed by (seed, generation,
...), from there it is identical to an uninterrupted run. The store keeps one checkpoint per
run, the latest population, and a population cannot be rebuilt from the generation rows (they
hold the best genotype only), so a run whose checkpoint is lost is salvaged read-only: its
intact generations can be analysed and verified, and evolving its seed and configuration again
recomputes the whole run to the bit. The damaged store is only read, never written.
"""

from __future__ import annotations

import json
import math
import sqlite3
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Optional

from .config import Config, ConfigError
from .post import ORDERS
from .store import READ_ONLY, SCHEMA_VERSION, RunStore, StoreError, connect_read_only, damage_found

GENES = 67
TRIALS_PER_EVALUATION = 4

#: Each content table's columns as SQLite returns them, as kinds: i integer, r real (stored as
#: an integer when it has no fraction), t text, b blob, k the rowid itself (stored as NULL).
SHAPES = {
    "runs": "ktittitrrr",
    "generations": "iirrrribbir",
    "checkpoints": "kibt",
    "post_evaluations": "kitibiittr",
    "post_trials": "iiiiittiiiiir",
}
_KINDS = {int: "i", float: "r", str: "t", bytes: "b", type(None): "k"}

#: Rowids read per query; a range that fails is halved until single rows are left.
CHUNK = 256


# --- reading through SQLite -------------------------------------------------------------------

def _query_rows(db: sqlite3.Connection, table: str, upper_hint: int) -> dict[int, tuple]:
    """Every row of ``table`` SQLite can still read, by rowid."""
    select = f"SELECT rowid, * FROM {table}"
    try:
        db.execute(select + " LIMIT 0").fetchall()
    except sqlite3.DatabaseError:  # the schema itself is unreadable
        return {}
    upper = upper_hint
    try:
        upper = max(upper, db.execute(f"SELECT max(rowid) FROM {table}").fetchone()[0] or 0)
    except sqlite3.DatabaseError:
        pass
    rows: dict[int, tuple] = {}

    def read(lo: int, hi: int) -> None:
        try:
            found = db.execute(select + " WHERE rowid BETWEEN ? AND ?", (lo, hi)).fetchall()
        except sqlite3.DatabaseError:
            if lo < hi:
                middle = (lo + hi) // 2
                read(lo, middle)
                read(middle + 1, hi)
            return
        rows.update((r[0], r[1:]) for r in found)

    for lo in range(0, upper + 1, CHUNK):
        read(lo, min(lo + CHUNK - 1, upper))
    lo = upper + 1
    while True:  # rows beyond what the hints expected
        try:
            found = db.execute(select + " WHERE rowid >= ? ORDER BY rowid LIMIT ?", (lo, CHUNK)).fetchall()
        except sqlite3.DatabaseError:
            break
        if not found:
            break
        rows.update((r[0], r[1:]) for r in found)
        lo = found[-1][0] + 1
    return rows


# --- reading the file's pages -----------------------------------------------------------------

HEADER = b"SQLite format 3\x00"


class _Unreadable(Exception):
    pass


def _u16(buf, at: int) -> int:
    return int.from_bytes(buf[at:at + 2], "big")


def _u32(buf, at: int) -> int:
    return int.from_bytes(buf[at:at + 4], "big")


def _varint(buf, at: int) -> tuple[int, int]:
    value = 0
    for i in range(8):
        byte = buf[at + i]
        value = (value << 7) | (byte & 0x7F)
        if byte < 0x80:
            return value, at + i + 1
    return (value << 8) | buf[at + 8], at + 9


def _record(payload) -> list:
    """The values of one record (SQLite's record format)."""
    header_end, at = _varint(payload, 0)
    if not at <= header_end <= len(payload):
        raise _Unreadable
    types = []
    while at < header_end:
        t, at = _varint(payload, at)
        types.append(t)
    if at != header_end:
        raise _Unreadable
    values, at = [], header_end
    for t in types:
        if t == 0:
            values.append(None)
            continue
        if t in (8, 9):
            values.append(t - 8)
            continue
        if 1 <= t <= 6:
            n = (1, 2, 3, 4, 6, 8)[t - 1]
        elif t == 7:
            n = 8
        elif t >= 12:
            n = (t - 12) // 2
        else:
            raise _Unreadable
        if at + n > len(payload):
            raise _Unreadable
        raw = payload[at:at + n]
        at += n
        if t <= 6:
            values.append(int.from_bytes(raw, "big", signed=True))
        elif t == 7:
            values.append(struct.unpack(">d", raw)[0])
        elif t % 2 == 0:
            values.append(bytes(raw))
        else:
            try:
                values.append(bytes(raw).decode("utf-8"))
            except UnicodeDecodeError:
                raise _Unreadable from None
    if at != len(payload):
        raise _Unreadable
    return values


def _pages_of(data: bytes) -> "_Pages":
    if data[:16] == HEADER:
        size = _u16(data, 16)
        size = 65536 if size == 1 else size
        if 512 <= size <= 65536 and size & (size - 1) == 0 and data[20] < size // 2:
            return _Pages(data, size, size - data[20])
    # the first page is damaged: take the page size that decodes the most rows of a store
    candidates = [s for s in (512 << k for k in range(8)) if len(data) % s == 0] or [4096]
    sample = data[:1 << 20]
    size = max(candidates, key=lambda s: sum(1 for _ in _Pages(sample, s, s).rows()))
    return _Pages(data, size, size)


class _Pages:
    """The main file of a store, page by page (page 1 first)."""

    def __init__(self, data: bytes, size: int, usable: int):
        self.data = memoryview(data)
        self.size, self.usable = size, usable
        self.count = len(data) // size

    def page(self, number: int):
        start = (number - 1) * self.size
        return self.data[start:start + self.usable]

    def freelist(self) -> set[int]:
        """Pages the header's free list names (their content is no row's)."""
        if bytes(self.data[:16]) != HEADER:
            return set()
        free: set[int] = set()
        trunk, total = _u32(self.data, 32), _u32(self.data, 36)
        while 1 <= trunk <= self.count and trunk not in free and len(free) <= total:
            free.add(trunk)
            page = self.page(trunk)
            leaves = _u32(page, 4)
            if leaves > self.usable // 4 - 2:
                break
            free.update(_u32(page, 8 + 4 * i) for i in range(leaves))
            trunk = _u32(page, 0)
        return free

    def rows(self, skip: frozenset[int] = frozenset()) -> Iterator[tuple[str, int, tuple]]:
        """(table, rowid, row) of every intact cell of every table leaf page whose record has
        the shape of a content table's row."""
        for number in range(1, self.count + 1):
            if number in skip:
                continue
            page = self.page(number)
            head = 100 if number == 1 else 0
            if page[head] != 0x0D:
                continue
            cells = _u16(page, head + 3)
            pointers = head + 8
            if pointers + 2 * cells > self.usable:
                continue
            for i in range(cells):
                try:
                    rowid, payload = self._cell(page, _u16(page, pointers + 2 * i), pointers + 2 * cells)
                    row = _as_row(rowid, _record(payload))
                except (_Unreadable, IndexError, struct.error):
                    continue
                if row:
                    yield row

    def _cell(self, page, at: int, content_start: int) -> tuple[int, bytes]:
        if not content_start <= at < self.usable:
            raise _Unreadable
        size, at = _varint(page, at)
        rowid, at = _varint(page, at)
        if rowid >= 1 << 63:
            rowid -= 1 << 64
        if size > self.count * self.usable:
            raise _Unreadable
        most, least = self.usable - 35, (self.usable - 12) * 32 // 255 - 23
        local = size
        if size > most:
            local = least + (size - least) % (self.usable - 4)
            local = least if local > most else local
        if at + local + (4 if local < size else 0) > self.usable:
            raise _Unreadable
        payload = bytearray(page[at:at + local])
        following = _u32(page, at + local) if local < size else 0
        seen = set()
        while len(payload) < size:
            if not 1 <= following <= self.count or following in seen:
                raise _Unreadable
            seen.add(following)
            overflow = self.page(following)
            payload += overflow[4:4 + size - len(payload)]
            following = _u32(overflow, 0)
        return rowid, bytes(payload)


def _as_row(rowid: int, values: list) -> Optional[tuple[str, int, tuple]]:
    kinds = "".join(_KINDS.get(type(v), "?") for v in values)
    for table, shape in SHAPES.items():
        if len(shape) == len(kinds) and all(k == s or (s == "r" and k == "i") for k, s in zip(kinds, shape)):
            row = tuple(rowid if s == "k" else float(v) if s == "r" else v for v, s in zip(values, shape))
            return table, rowid, row
    return None


# --- what holds together ----------------------------------------------------------------------

def _floats(blob, count: int) -> Optional[tuple[float, ...]]:
    if not isinstance(blob, bytes) or len(blob) != 8 * count:
        return None
    return struct.unpack(f"<{count}d", blob)


def _are_genes(blob, genotypes: int) -> bool:
    genes = _floats(blob, GENES * genotypes)
    return genes is not None and all(0.0 <= g <= 1.0 for g in genes)


@dataclass
class _Run:
    row: tuple
    config: Config

    @property
    def population(self) -> int:
        return int(self.config["ga.population"])


def _valid_run(row: tuple) -> Optional[_Run]:
    run, condition, seed, config, code_version, generations, status = row[:7]
    if not (isinstance(condition, str) and isinstance(seed, int) and seed >= 0 and isinstance(generations, int)
            and 1 <= generations < 1 << 32 and isinstance(status, str) and isinstance(code_version, str)):
        return None
    try:
        return _Run(row, Config(json.loads(config)))
    except (ValueError, TypeError, ConfigError):
        return None


def _holds(check: Callable[..., bool], *args) -> bool:
    try:
        return check(*args)
    except (TypeError, ValueError):  # a value of the wrong kind
        return False


def _valid_generation(row: tuple, run: _Run) -> bool:
    _, generation, best, mean, least, std, best_index, genotype, fitness, cycles, _ = row
    if not 0 <= generation < run.row[5] or not 0 <= best_index < run.population or cycles < 0:
        return False
    f = _floats(fitness, run.population)
    if f is None or not all(math.isfinite(x) for x in f) or not _are_genes(genotype, 1):
        return False
    average = sum(f) / len(f)
    spread = math.sqrt(sum((x - average) ** 2 for x in f) / len(f))
    return (f[best_index] == best and min(f) == least and math.isclose(average, mean, rel_tol=1e-9, abs_tol=1e-12)
            and math.isclose(spread, std, rel_tol=1e-6, abs_tol=1e-9))


def _valid_checkpoint(row: tuple, run: _Run, generations: dict[int, tuple]) -> bool:
    _, generation, population, rng = row
    if not _are_genes(population, run.population) or not 1 <= generation <= run.row[5]:
        return False
    if any(g >= generation for g in generations):
        return False
    try:
        key = json.loads(rng)
    except (ValueError, TypeError):
        return False
    if not isinstance(key, dict) or key.get("seed") != run.row[2] or key.get("generation") != generation:
        return False
    previous = generations.get(generation - 1)
    if previous is not None and int(run.config["ga.elite"]) >= 1:
        return population[:8 * GENES] == previous[7]
    return True


# --- the report -------------------------------------------------------------------------------

def _spans(numbers: list[int]) -> str:
    spans, numbers = [], sorted(numbers)
    start = prev = None
    for n in numbers + [None]:
        if prev is not None and n == prev + 1:
            prev = n
            continue
        if start is not None:
            spans.append(str(start) if start == prev else f"{start}-{prev}")
        start = prev = n
    return ", ".join(spans)


@dataclass(frozen=True)
class SalvagedRun:
    run: int
    seed: int
    target: int
    kept: list[int]
    lost: list[int]
    #: The generation the run continues from, or None when its checkpoint was lost.
    resumes_from: Optional[int]
    status: str

    def line(self) -> str:
        head = f"run {self.run} (seed {self.seed}): "
        lost = f", lost {_spans(self.lost)}" if self.lost else ", none lost"
        if self.resumes_from is not None:
            then = ("finished" if self.status == "finished"
                    else f"resumes from its checkpoint at generation {self.resumes_from} of {self.target}")
            return head + f"{len(self.kept)} of {self.resumes_from} generations kept{lost}; {then}"
        if self.status == READ_ONLY:
            return head + (f"{len(self.kept)} generations kept (up to {max(self.kept)}){lost}; its checkpoint is "
                           "lost, so it is read-only: evolving its seed and configuration again recomputes it")
        if self.status == "finished":
            return head + f"{len(self.kept)} of {self.target} generations kept{lost}; finished"
        return head + "no stored generation; it starts from generation 0 when resumed"


@dataclass(frozen=True)
class SalvageReport:
    source: Path
    target: Path
    #: What quick_check found wrong with the source, None when nothing.
    damage: Optional[str]
    runs: list[SalvagedRun]
    #: Run numbers whose record (seed, configuration) is lost -> their generation rows left out.
    records_lost: dict[int, int]
    posts_kept: int
    #: (post-evaluation, run) of those left out because some of their trials are lost.
    posts_left_out: list[tuple[int, int]]

    def lines(self) -> list[str]:
        state = f"is damaged ({self.damage})" if self.damage else "passes SQLite's quick_check"
        out = [f"{str(self.source)!r} {state}; it was only read, not changed",
               f"{len(self.runs)} run(s) salvaged into {str(self.target)!r}:"]
        out += ["  " + r.line() for r in self.runs]
        for run, rows in sorted(self.records_lost.items()):
            out.append(f"  run {run}: its record (seed, configuration) is lost; its {rows} readable "
                       "generation row(s) cannot be used and were left out")
        if self.posts_kept or self.posts_left_out:
            left = "".join(f"; post-evaluation {p} of run {r} left out (trials lost): run duet post-evaluate again"
                           for p, r in self.posts_left_out)
            out.append(f"  {self.posts_kept} post-evaluation(s) kept{left}")
        return out


# --- salvage ----------------------------------------------------------------------------------

def salvage_store(source: str | Path, target: str | Path) -> SalvageReport:
    """Copies everything still readable in the store at ``source`` into a new store at
    ``target`` and says, run by run, what was lost. ``source`` is only read."""
    db_path = RunStore.path_of(source)
    target_path = RunStore.path_of(target)
    if not db_path.is_file():
        raise StoreError(f"no run store at {str(source)!r} (expected {str(db_path)!r})")
    if target_path.resolve() == db_path.resolve():
        raise StoreError("salvage into a new directory (--out), not into the damaged store itself")
    if target_path.exists():
        raise StoreError(f"{str(target)!r} already holds a run store; choose a new --out")
    wal = Path(f"{db_path}-wal")
    wal_is_empty = not wal.exists() or wal.stat().st_size == 0
    data = db_path.read_bytes()
    damage = damage_found(db_path) if data[:16] == HEADER else "SQLite cannot read its first page, the header"
    found, content = _kept(_readable_rows(db_path, data, wal_is_empty))
    if not found["runs"]:
        raise StoreError(f"nothing in {str(db_path)!r} can be salvaged: no run's record (seed, configuration) "
                         "could be read")
    with RunStore.open(target, write=True, create=True) as dest:
        dest.write_rows(content)
    return SalvageReport(db_path, target_path, damage, **found)


def _readable_rows(db_path: Path, data: bytes, wal_is_empty: bool) -> dict[str, dict[int, tuple]]:
    """table -> rowid -> row: what SQLite reads, and what the file's pages ``data`` hold besides."""
    pages = _pages_of(data)
    scanned: dict[str, dict[int, tuple]] = {t: {} for t in SHAPES}
    for table, rowid, row in pages.rows(frozenset(pages.freelist())):
        scanned[table].setdefault(rowid, row)
    if not wal_is_empty:
        # the pages of the main file may be older than the log; a checkpoint from them could
        # be an older one whose overflow pages were reused since
        scanned["checkpoints"] = {}
    db = connect_read_only(db_path)
    try:
        try:
            version = db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        except sqlite3.DatabaseError:
            version = None
        if version is not None and version[0] != str(SCHEMA_VERSION):
            raise StoreError(f"{str(db_path)!r} has store schema {version[0]}, expected {SCHEMA_VERSION}")
        queried: dict[str, dict[int, tuple]] = {}
        # how far to read each table by rowid: what the pages showed, and how many rows the
        # records read so far make one expect
        seen_runs = [*scanned["runs"], *scanned["checkpoints"], *(r[0] for r in scanned["generations"].values())]
        queried["runs"] = _query_rows(db, "runs", max(seen_runs, default=0))
        runs = {**scanned["runs"], **queried["runs"]}
        expected = sum(r[5] for r in runs.values() if isinstance(r[5], int) and 0 < r[5] < 1 << 32)
        queried["generations"] = _query_rows(db, "generations", max(expected, *scanned["generations"], 0))
        queried["checkpoints"] = _query_rows(db, "checkpoints", max(runs, default=0))
        queried["post_evaluations"] = _query_rows(db, "post_evaluations", max(scanned["post_evaluations"], default=0))
        posts = {**scanned["post_evaluations"], **queried["post_evaluations"]}
        expected = sum(_trials_of(p) for p in posts.values())
        queried["post_trials"] = _query_rows(db, "post_trials", max(expected, *scanned["post_trials"], 0))
    finally:
        db.close()
    return {t: {**scanned[t], **queried[t]} for t in SHAPES}


def _trials_of(post: tuple) -> int:
    repetitions = post[6]
    return len(ORDERS) * repetitions * TRIALS_PER_EVALUATION if isinstance(repetitions, int) and repetitions > 0 else 0


def _kept(rows: dict[str, dict[int, tuple]]) -> tuple[dict, dict[str, list[tuple]]]:
    """What the report says of the rows that hold together, and those rows, table by table."""
    runs = {}
    for row in rows["runs"].values():
        run = _valid_run(row)
        if run is not None:
            runs[row[0]] = run
    by_run: dict[int, dict[int, tuple]] = {}
    records_lost: dict[int, int] = {}
    for row in rows["generations"].values():
        run = runs.get(row[0])
        if run is None:
            records_lost[row[0]] = records_lost.get(row[0], 0) + 1
        elif _holds(_valid_generation, row, run):
            by_run.setdefault(row[0], {}).setdefault(row[1], row)
    checkpoints = {row[0]: row for row in rows["checkpoints"].values()
                   if row[0] in runs and _holds(_valid_checkpoint, row, runs[row[0]], by_run.get(row[0], {}))}

    salvaged, run_rows, generation_rows = [], [], []
    for number, run in sorted(runs.items()):
        kept = by_run.get(number, {})
        target, status = run.row[5], run.row[6]
        checkpoint = checkpoints.get(number)
        if checkpoint is not None:
            resumes_from = checkpoint[1]
            end, status = resumes_from, "finished" if resumes_from >= target else "stopped"
        elif not kept:
            resumes_from, end, status = None, 0, "new"
        else:
            resumes_from = None
            finished = status == "finished" or max(kept) == target - 1
            end, status = (target, "finished") if finished else (max(kept) + 1, READ_ONLY)
        salvaged.append(SalvagedRun(number, run.row[2], target, sorted(kept),
                                    sorted(set(range(end)) - set(kept)), resumes_from, status))
        run_rows.append((*run.row[:6], status, *run.row[7:]))
        generation_rows += [kept[g] for g in sorted(kept)]

    posts, trials_by_post = {}, {}
    for row in rows["post_evaluations"].values():
        if row[1] in runs and _are_genes(row[4], 1) and isinstance(row[6], int) and row[6] >= 1:
            posts[row[0]] = row
    for row in rows["post_trials"].values():
        if row[0] in posts:
            trials_by_post.setdefault(row[0], {}).setdefault((row[1], row[4]), row)
    complete = {p for p in posts if len(trials_by_post.get(p, {})) == _trials_of(posts[p])}
    content = {
        "runs": run_rows,
        "generations": generation_rows,
        "checkpoints": [checkpoints[r] for r in sorted(checkpoints)],
        "post_evaluations": [posts[p] for p in sorted(complete)],
        "post_trials": [t for p in sorted(complete) for _, t in sorted(trials_by_post[p].items())],
    }
    found = {"runs": salvaged, "records_lost": records_lost, "posts_kept": len(complete),
             "posts_left_out": [(p, posts[p][1]) for p in sorted(set(posts) - complete)]}
    return found, content
