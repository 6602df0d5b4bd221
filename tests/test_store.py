import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

import acoustic_duet as ad
from acoustic_duet.store import RunStore

TINY = ["--set", "ga.population=8", "--set", "ga.parents=6", "--set", "ga.elite=2",
        "--set", "evaluation.trials_per_environment=1"]
# slow enough to be interrupted mid-run, fast enough for a test
MEDIUM = ["--set", "ga.population=24", "--set", "ga.parents=18"]


def table(path, sql):
    with sqlite3.connect(os.path.join(path, "runs.sqlite")) as db:
        return db.execute(sql).fetchall()


def generations_of(path):
    return table(path, "SELECT run, generation, best, mean, min, std, best_index, best_genotype, fitness, cycles"
                       " FROM generations ORDER BY run, generation")


def test_evolve_stores_history_and_load_run_reads_it(duet, tmp_path):
    out = tmp_path / "e"
    duet("evolve", "--generations", 4, "--runs", 2, "--seed", 5, "--out", out, *TINY, check=True)
    run = ad.load_run(out, run=1)
    assert run.seed == 6 and run.status == "finished"
    assert list(run.history.columns) == ["generation", "best", "mean", "min", "std", "elapsed"]
    assert list(run.history.generation) == [0, 1, 2, 3]
    assert (run.history.best >= run.history["mean"]).all() and (run.history["mean"] >= run.history["min"]).all()
    assert run.config["ga.population"] == 8 and run.config["ga.generations"] == 4
    best = run.best_genotype()
    assert best.shape == (67,)
    g, index, fitness, genes = run.best_record()
    assert fitness == run.history.best.max() and np.array_equal(genes, best)
    assert np.array_equal(run.best_genotype(2), run.best_record(2)[3])
    info = table(out, "SELECT code_version, status, elapsed FROM runs WHERE run = 0")[0]
    assert info[0].startswith("acoustic-duet") and info[1] == "finished" and info[2] > 0
    with pytest.raises(ad.StoreError, match="run 7"):
        ad.load_run(out, run=7)


def test_evolve_with_1_and_2_threads_is_identical(duet, tmp_path):
    for threads in (1, 2):
        duet("evolve", "--generations", 5, "--seed", 2, "--threads", threads, "--out", tmp_path / f"t{threads}",
             *TINY, check=True)
    assert generations_of(tmp_path / "t1") == generations_of(tmp_path / "t2")


def wait_for_generations(path, n, proc, timeout=120):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if proc.poll() is not None:
            raise AssertionError("evolve ended before it could be interrupted")
        try:
            if table(path, "SELECT count(*) FROM generations")[0][0] >= n:
                return
        except sqlite3.Error:
            pass
        time.sleep(0.05)
    raise AssertionError("no progress")


def start_evolve(out, generations):
    return subprocess.Popen([sys.executable, "-m", "acoustic_duet", "evolve", "--generations", str(generations),
                             "--seed", "4", "--out", str(out), *MEDIUM],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def test_sigkill_mid_run_then_resume_equals_an_uninterrupted_run(duet, tmp_path):
    straight, killed = tmp_path / "straight", tmp_path / "killed"
    duet("evolve", "--generations", 40, "--seed", 4, "--out", straight, *MEDIUM, check=True)
    proc = start_evolve(killed, 40)
    wait_for_generations(killed, 5, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = table(killed, "SELECT count(*) FROM generations")[0][0]
    assert 5 <= done < 40
    checkpoint = table(killed, "SELECT generation FROM checkpoints")[0][0]
    assert checkpoint == done, "the checkpoint always follows the last stored generation"
    duet("resume", killed, check=True)
    assert generations_of(killed) == generations_of(straight)
    assert table(killed, "SELECT population FROM checkpoints") == table(straight, "SELECT population FROM checkpoints")


def test_ctrl_c_stops_after_the_current_generation(duet, tmp_path):
    out = tmp_path / "int"
    proc = start_evolve(out, 400)
    wait_for_generations(out, 3, proc)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err
    assert table(out, "SELECT status FROM runs")[0][0] == "stopped"
    done = table(out, "SELECT count(*) FROM generations")[0][0]
    assert table(out, "SELECT generation FROM checkpoints")[0][0] == done < 400


def test_verify_passes_on_a_fresh_run_and_fails_on_a_tampered_one(duet, tmp_path):
    out = tmp_path / "v"
    duet("evolve", "--generations", 3, "--seed", 8, "--out", out, *TINY, check=True)
    ok = duet("verify", out)
    assert ok.returncode == 0 and "3 generation bests re-evaluated, all identical" in ok.stdout
    with sqlite3.connect(out / "runs.sqlite") as db:
        db.execute("UPDATE generations SET best = best + 1e-12 WHERE generation = 1")
    bad = duet("verify", out)
    assert bad.returncode == 1 and "generation 1" in bad.stderr and "Traceback" not in bad.stderr


def test_a_second_writer_is_refused_and_nothing_is_damaged(duet, tmp_path):
    out = tmp_path / "busy"
    duet("evolve", "--generations", 2, "--seed", 1, "--out", out, *TINY, check=True)
    before = generations_of(out)
    with sqlite3.connect(out / "runs.sqlite") as db:
        db.execute("UPDATE runs SET status = 'stopped', generations = 5")
    with RunStore.open(out, write=True):
        proc = duet("resume", out)
        assert proc.returncode != 0 and "being written by" in proc.stderr and "Traceback" not in proc.stderr
    assert generations_of(out) == before
    duet("resume", out, check=True)
    assert len(generations_of(out)) == 5


def test_missing_corrupt_and_existing_stores_are_clear_errors(duet, tmp_path):
    proc = duet("resume", tmp_path / "nowhere")
    assert proc.returncode != 0 and "no run store" in proc.stderr and "Traceback" not in proc.stderr
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / "runs.sqlite").write_bytes(b"this is not a database" * 100)
    for cmd in ("resume", "verify", "export"):
        proc = duet(cmd, corrupt)
        assert proc.returncode != 0 and "not a readable run store" in proc.stderr, (cmd, proc.stderr)
        assert "Traceback" not in proc.stderr
    assert (corrupt / "runs.sqlite").read_bytes() == b"this is not a database" * 100
    out = tmp_path / "twice"
    duet("evolve", "--generations", 1, "--out", out, *TINY, check=True)
    proc = duet("evolve", "--generations", 1, "--out", out, *TINY)
    assert proc.returncode != 0 and "already holds a run store" in proc.stderr


def test_export_csv_and_parquet(duet, tmp_path):
    import pandas as pd

    out = tmp_path / "x"
    duet("evolve", "--generations", 3, "--out", out, *TINY, check=True)
    duet("export", out, "--format", "csv", check=True)
    duet("export", out, "--format", "parquet", "--out", tmp_path / "pq", check=True)
    csv = pd.read_csv(out / "export" / "generations.csv")
    pq = pd.read_parquet(tmp_path / "pq" / "generations.parquet")
    assert len(csv) == len(pq) == 3
    assert [f"g{k}" for k in range(67)] == [c for c in pq.columns if c.startswith("g") and c[1:].isdigit()]
    assert np.allclose(pq[[f"g{k}" for k in range(67)]].iloc[2].to_numpy(), ad.load_run(out).best_genotype(2))
    assert len(pd.read_csv(out / "export" / "runs.csv")) == 1


def test_config_command_prints_every_field_and_round_trips(duet, tmp_path):
    text = duet("config", "--preset", "paper", check=True).stdout
    for f in ad.Config.schema():
        assert f"\n{f.name} = " in text, f.key
    path = tmp_path / "c.toml"
    path.write_text(text.replace("population = 80", "population = 100"))
    again = duet("config", "--config", path, check=True).stdout
    assert "population = 100" in again
    bad = duet("config", "--set", "ga.elite=90")
    assert bad.returncode != 0 and "ga.elite" in bad.stderr


def test_champions_store_keeps_each_runs_best_and_re_evaluates_it(duet, tmp_path):
    out = tmp_path / "full"
    duet("evolve", "--generations", 4, "--runs", 2, "--seed", 3, "--out", out, *TINY, check=True)
    duet("champions", out, "--out", tmp_path / "champ", check=True)
    for run in (0, 1):
        full, small = ad.load_run(out, run), ad.load_run(tmp_path / "champ", run)
        assert small.seed == full.seed and small.config == full.config
        assert len(small.history) == 1
        assert small.best_record()[:3] == full.best_record()[:3]
        assert np.array_equal(small.best_genotype(), full.best_genotype())
    ok = duet("verify", tmp_path / "champ")
    assert ok.returncode == 0 and ok.stdout.count("identical to the bit") == 2
    again = duet("champions", out, "--out", tmp_path / "champ")
    assert again.returncode != 0 and "already holds" in again.stderr


def test_champions_can_keep_a_named_generation_beside_the_best(duet, tmp_path):
    out = tmp_path / "full"
    duet("evolve", "--generations", 5, "--seed", 3, "--out", out, *TINY, check=True)
    full = ad.load_run(out)
    best = full.best_record()[0]
    other = next(g for g in range(5) if g != best)
    duet("champions", out, "--out", tmp_path / "champ", "--also", f"0:{other}", check=True)
    small = ad.load_run(tmp_path / "champ")
    assert sorted(small.history.generation) == sorted({best, other})
    assert small.best_record()[0] == best
    with ad.RunStore.open(tmp_path / "champ") as store, ad.RunStore.open(out) as source:
        assert np.array_equal(store.best_genotype(0, other)[3], source.best_genotype(0, other)[3])
    ok = duet("verify", tmp_path / "champ")
    assert ok.returncode == 0 and "identical to the bit" in ok.stdout
    for bad, named in ((f"0:{99}", "generation 99"), ("0-1", "RUN:GENERATION")):
        proc = duet("champions", out, "--out", tmp_path / f"bad{len(bad)}", "--also", bad)
        assert proc.returncode != 0 and named in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "bad4").exists()


def test_the_champion_rule_for_ties_picks_the_first_or_the_last_generation_at_the_highest_fitness(duet, tmp_path):
    out = tmp_path / "full"
    duet("evolve", "--generations", 5, "--seed", 3, "--out", out, *TINY, check=True)
    with sqlite3.connect(out / "runs.sqlite") as db:  # two generations tie above every other
        db.execute("UPDATE generations SET best = 9.0 WHERE generation IN (1, 3)")
    from acoustic_duet.analysis import select_genotype
    with RunStore.open(out) as store:
        assert store.best_genotype(0)[0] == 1 and store.best_genotype(0, ties="last")[0] == 3
        assert select_genotype(store, 0, "best").generation == 1
        assert select_genotype(store, 0, "latest-best").generation == 3
        with pytest.raises(ad.StoreError, match="ties 'middle'"):
            store.best_genotype(0, ties="middle")
    duet("champions", out, "--out", tmp_path / "last", "--ties", "last", check=True)
    assert ad.load_run(tmp_path / "last").best_record()[0] == 3
    duet("champions", out, "--out", tmp_path / "first", "--also", "0:3", check=True)
    assert ad.load_run(tmp_path / "first").best_record()[0] == 1
    refused = duet("champions", out, "--out", tmp_path / "bad", "--ties", "last", "--also", "0:1")
    assert refused.returncode != 0 and "generation 1 (fitness 9.0000) would take the place" in refused.stderr and "Traceback" not in refused.stderr
    assert not (tmp_path / "bad").exists()


def test_the_champion_of_a_run_stopped_early_records_the_generations_it_had(duet, tmp_path):
    out = tmp_path / "full"
    duet("evolve", "--generations", 3, "--out", out, *TINY, check=True)
    with ad.RunStore.open(out, write=True) as store:
        store._db.execute("UPDATE runs SET generations = 10, status = 'running'")
    duet("champions", out, "--out", tmp_path / "champ", check=True)
    with ad.RunStore.open(tmp_path / "champ") as store:
        assert store.run(0).generations == 3


def test_an_incremental_runs_champion_comes_after_its_oracle_stage_and_verify_replays_both(duet, tmp_path):
    out = tmp_path / "staged"
    duet("evolve", "--generations", 6, "--seed", 4, "--out", out, *TINY,
         "--set", "controller.oracle_generations=2", "--set", "controller.oracle_handover=1", check=True)
    run = ad.load_run(out)
    g, index, fitness, genes = run.best_record()
    assert g >= 3 and fitness == run.history.best[run.history.generation >= 3].max()
    # the stage is part of what each generation was scored under: verify re-evaluates it
    duet("verify", out, check=True)
    from acoustic_duet.report import _oracle_until, run_refs
    assert _oracle_until(run_refs([str(out)])) == 3
    from acoustic_duet.report import make_report
    make_report([str(out)], tmp_path / "report.md", with_measures=False)
    runs_row = next(line for line in (tmp_path / "report.md").read_text().splitlines() if line.startswith("| run 0"))
    assert runs_row.split(" | ")[3:5] == [f"{fitness:.3f}", str(g)]
    oracle = run.config.with_updates({"controller": {"sc_source": "oracle"}})
    staged = ad.evaluate(genes, config=run.config, seed=run.seed, generation=1).fitness.tolist()
    assert staged == ad.evaluate(genes, config=oracle, seed=run.seed, generation=1).fitness.tolist()
    assert ad.evaluate(genes, config=run.config, seed=run.seed, generation=g, indices=[index]).fitness[0] == fitness
    with sqlite3.connect(out / "runs.sqlite") as db:
        db.execute("DELETE FROM generations WHERE generation >= 3")
    with RunStore.open(out) as store, pytest.raises(ad.StoreError, match="after its oracle stage"):
        store.best_genotype(0)
