"""A damaged run store: every command says so in one line, nothing writes to it, and salvage
copies what is still readable into a new store that resumes as if nothing had happened."""

import hashlib
import random
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

TINY = ["--set", "ga.population=8", "--set", "ga.parents=6", "--set", "ga.elite=2",
        "--set", "evaluation.trials_per_environment=1"]
SEED = 3
STOPPED_AT, TARGET = 60, 90


def duet_run(*args, check=True):
    proc = subprocess.run([sys.executable, "-m", "acoustic_duet", *map(str, args)], capture_output=True, text=True,
                          timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"duet {' '.join(map(str, args))} failed:\n{proc.stderr}")
    return proc


def evolve(out, generations):
    duet_run("evolve", "--generations", generations, "--runs", 2, "--seed", SEED, "--threads", 1, "--out", out, *TINY)


def query(path, sql):
    db = sqlite3.connect(Path(path) / "runs.sqlite")
    try:
        return db.execute(sql).fetchall()
    finally:
        db.close()  # the last connection merges the write-ahead log into the file


def generations(path):
    """Every column but the time a generation took."""
    return query(path, "SELECT run, generation, best, mean, min, std, best_index, best_genotype, fitness, cycles"
                       " FROM generations ORDER BY run, generation")


def checkpoints(path):
    return query(path, "SELECT * FROM checkpoints ORDER BY run")


def pages(path, table, pagetype):
    return [p for (p,) in query(path, f"SELECT pageno FROM dbstat WHERE name = '{table}' AND pagetype = '{pagetype}'"
                                      " ORDER BY pageno")]


def damaged_copy(source, out, page_numbers, seed=0):
    """A copy of the store at ``source`` with random bytes over whole pages."""
    shutil.copytree(source, out)
    db = Path(out) / "runs.sqlite"
    assert not Path(f"{db}-wal").exists()
    size = query(out, "PRAGMA page_size")[0][0]
    data = bytearray(db.read_bytes())
    rng = random.Random(seed)
    for p in page_numbers:
        data[(p - 1) * size:p * size] = rng.randbytes(size)
    db.write_bytes(bytes(data))
    return out


def digest(path):
    return hashlib.sha256((Path(path) / "runs.sqlite").read_bytes()).hexdigest()


def one_line_error(proc):
    lines = proc.stderr.strip().splitlines()
    return proc.returncode != 0 and len(lines) == 1 and lines[0].startswith("Error: ")


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    """``straight``: two runs evolved to TARGET generations in one go; ``stopped``: the same two
    runs stopped after STOPPED_AT generations (with one post-evaluation stored), to be
    continued to TARGET."""
    root = tmp_path_factory.mktemp("damage")
    straight, stopped = root / "straight", root / "stopped"
    evolve(straight, TARGET)
    evolve(stopped, STOPPED_AT)
    duet_run("post-evaluate", stopped, "--run", 1, "--repetitions", 1, "--threads", 1)
    db = sqlite3.connect(stopped / "runs.sqlite")
    with db:
        db.execute("UPDATE runs SET generations = ?, status = 'stopped'", (TARGET,))
    db.close()
    return straight, stopped


@pytest.fixture(scope="module")
def damaged(stores, tmp_path_factory):
    """The stopped store with a generation page in the middle of the file and the last one
    overwritten."""
    leaves = pages(stores[1], "generations", "leaf")
    middle = min(leaves, key=lambda p: abs(p - max(leaves) / 2))
    return damaged_copy(stores[1], tmp_path_factory.mktemp("damaged") / "store", [middle, leaves[-1]])


def experiment_file(tmp_path):
    path = tmp_path / "exp.toml"
    overrides = ", ".join(f'"{kv.split("=")[0]}" = {kv.split("=")[1]}' for kv in TINY[1::2])
    path.write_text(f"name = 'exp'\ngenerations = {TARGET}\nseeds = [{SEED}, {SEED + 1}]\n"
                    f"[conditions.default]\nset = {{ {overrides} }}\n")
    return path


WRITERS = {
    "resume": lambda d, t: ["resume", d, "--threads", 1],
    "evolve": lambda d, t: ["evolve", "--generations", 2, "--out", d, *TINY],
    "experiment": lambda d, t: ["experiment", experiment_file(t), "--out", d, "--threads", 1],
    "post-evaluate": lambda d, t: ["post-evaluate", d, "--repetitions", 1, "--threads", 1],
}
READERS = {
    "verify": lambda d, t: ["verify", d, "--threads", 1],
    "export": lambda d, t: ["export", d, "--out", t / "export"],
    "trace": lambda d, t: ["trace", d, "--out", t / "trace.csv"],
    "figures": lambda d, t: ["figures", d, "--out", t / "figures"],
    "report": lambda d, t: ["report", d, "--out", t / "report.md"],
    "replay": lambda d, t: ["replay", d, "--out", t / "replay.html"],
    "movie": lambda d, t: ["movie", d, "--out", t / "movie.gif", "--fps", 1],
    "champions": lambda d, t: ["champions", d, "--out", t / "champions"],
    "screen": lambda d, t: ["screen", d, "--repetitions", 1, "--threads", 1],
    "salvage": lambda d, t: ["salvage", d, "--out", t / "salvaged"],
}


@pytest.mark.parametrize("command", [*WRITERS, *READERS])
def test_every_command_on_a_damaged_store_says_so_in_one_line_or_works_and_never_writes(
        damaged, tmp_path, command):
    before = digest(damaged)
    proc = duet_run(*{**WRITERS, **READERS}[command](damaged, tmp_path), check=False)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert digest(damaged) == before, "the damaged file was changed"
    if command in WRITERS:
        assert one_line_error(proc), proc.stderr
        assert str(damaged / "runs.sqlite") in proc.stderr and "quick_check found" in proc.stderr
        assert f"duet salvage '{damaged}'" in proc.stderr and "nothing was written" in proc.stderr
    else:
        assert proc.returncode == 0 or one_line_error(proc), proc.stderr
        if proc.returncode != 0:
            assert "damaged" in proc.stderr and "duet salvage" in proc.stderr, proc.stderr
    assert query(damaged, "SELECT count(*) FROM runs")[0][0] == 2


def test_salvage_keeps_every_intact_row_and_the_salvaged_runs_resume_identically(stores, damaged, tmp_path):
    straight, stopped = stores
    before = digest(damaged)
    out = tmp_path / "salvaged"
    proc = duet_run("salvage", damaged, "--out", out)
    assert digest(damaged) == before
    kept, original = generations(out), generations(stopped)
    assert set(kept) < set(original), "only rows of the original, and not all of them"
    for run in (0, 1):
        lost = sorted(r[1] for r in set(original) - set(kept) if r[0] == run)
        line = next(line for line in proc.stdout.splitlines() if line.strip().startswith(f"run {run} "))
        assert f"{STOPPED_AT - len(lost)} of {STOPPED_AT} generations kept" in line, line
        assert (f"lost {lost[0]}" in line) if lost else ("none lost" in line), line
        assert f"resumes from its checkpoint at generation {STOPPED_AT} of {TARGET}" in line, line
    assert checkpoints(out) == checkpoints(stopped)
    assert query(out, "SELECT count(*) FROM post_trials") == query(stopped, "SELECT count(*) FROM post_trials")
    ok = duet_run("verify", out, "--threads", 1)
    assert ok.stdout.count("all identical to the bit") == 2
    duet_run("resume", out, "--threads", 1)
    resumed = generations(out)
    assert [r for r in resumed if r[1] >= STOPPED_AT] == [r for r in generations(straight) if r[1] >= STOPPED_AT]
    assert [r for r in resumed if r[1] < STOPPED_AT] == kept
    assert checkpoints(out) == checkpoints(straight)
    assert query(out, "SELECT status FROM runs") == [("finished",), ("finished",)]


def test_a_run_whose_checkpoint_is_lost_is_salvaged_read_only_and_the_other_resumes(stores, tmp_path):
    straight, stopped = stores
    first_checkpoint = query(stopped, "SELECT pageno FROM dbstat WHERE name = 'checkpoints'"
                                      " AND pagetype = 'overflow' AND path LIKE '/000+%'")[0][0]
    damaged = damaged_copy(stopped, tmp_path / "damaged", [first_checkpoint])
    out = tmp_path / "salvaged"
    report = duet_run("salvage", damaged, "--out", out).stdout
    assert "run 0 (seed 3): 60 generations kept (up to 59), none lost; its checkpoint is lost, so it is read-only" \
        in report, report
    assert f"run 1 (seed 4): 60 of 60 generations kept, none lost; resumes from its checkpoint at generation 60" \
        in report, report
    assert generations(out) == generations(stopped)
    proc = duet_run("resume", out, "--threads", 1)
    assert "run 0 is read-only" in proc.stdout and "All other runs finished" in proc.stdout
    resumed = generations(out)
    assert [r for r in resumed if r[0] == 0] == [r for r in generations(stopped) if r[0] == 0]
    assert [r for r in resumed if r[0] == 1] == [r for r in generations(straight) if r[0] == 1]
    assert query(out, "SELECT status FROM runs") == [("read-only",), ("finished",)]
    assert duet_run("verify", out, "--threads", 1).stdout.count("all identical to the bit") == 2


@pytest.mark.parametrize("where", ["the first page", "the root of the generations table"])
def test_rows_that_a_damaged_page_hides_from_sqlite_are_read_from_the_file(stores, tmp_path, where):
    stopped = stores[1]
    page = 1 if where == "the first page" else pages(stopped, "generations", "internal")[0]
    damaged = damaged_copy(stopped, tmp_path / "damaged", [page])
    assert one_line_error(duet_run("export", damaged, "--out", tmp_path / "x", check=False))
    out = tmp_path / "salvaged"
    proc = duet_run("salvage", damaged, "--out", out)
    assert proc.stdout.count(f"{STOPPED_AT} of {STOPPED_AT} generations kept, none lost") == 2, proc.stdout
    every_column = "SELECT * FROM generations ORDER BY run, generation"
    assert query(out, every_column) == query(stopped, every_column) and checkpoints(out) == checkpoints(stopped)
    assert query(out, "SELECT * FROM post_trials ORDER BY rowid") == \
        query(stopped, "SELECT * FROM post_trials ORDER BY rowid")


def test_salvage_refuses_what_it_cannot_do_in_one_line(stores, tmp_path):
    stopped = stores[1]
    for args, fragment in [
        ((tmp_path / "nowhere", "--out", tmp_path / "x"), "no run store"),
        ((stopped, "--out", stopped), "not into the damaged store itself"),
        ((stopped, "--out", stores[0]), "already holds a run store"),
    ]:
        proc = duet_run("salvage", *args, check=False)
        assert one_line_error(proc) and fragment in proc.stderr, proc.stderr
    text = tmp_path / "text"
    text.mkdir()
    (text / "runs.sqlite").write_bytes(b"not a database at all" * 200)
    proc = duet_run("salvage", text, "--out", tmp_path / "y", check=False)
    assert one_line_error(proc) and "nothing in" in proc.stderr, proc.stderr
    assert not (tmp_path / "y").exists()


# every RunStore connection of the process limited to a few pages more than the new store needs
PAGE_LIMITED_DUET = """
import sys
from acoustic_duet import cli, store
opened = store.RunStore.open.__func__
def open_limited(cls, *args, **kwargs):
    s = opened(cls, *args, **kwargs)
    s._db.execute("PRAGMA max_page_count = 24")
    return s
store.RunStore.open = classmethod(open_limited)
sys.argv[0] = "duet"
cli.main()
"""


def test_a_full_disk_stops_the_runs_after_the_last_stored_generation_and_resume_is_identical(stores, tmp_path):
    straight = stores[0]
    out = tmp_path / "full"
    args = ["evolve", "--generations", TARGET, "--runs", 2, "--seed", SEED, "--threads", 1, "--out", out, *TINY]
    proc = subprocess.run([sys.executable, "-c", PAGE_LIMITED_DUET, *map(str, args)], capture_output=True, text=True,
                          timeout=600)
    assert one_line_error(proc), proc.stderr
    assert "is full" in proc.stderr and f"duet resume '{out}'" in proc.stderr
    stored = generations(out)
    assert 0 < len(stored) < 2 * TARGET
    assert set(stored) <= set(generations(straight)), "what was stored is exactly what an uninterrupted run stores"
    for run, generation in query(out, "SELECT run, generation FROM checkpoints"):
        assert generation == sum(1 for r in stored if r[0] == run), "the checkpoint follows the last stored generation"
    assert query(out, "PRAGMA quick_check") == [("ok",)]
    duet_run("resume", out, "--threads", 1)
    assert generations(out) == generations(straight)
    assert checkpoints(out) == checkpoints(straight)
