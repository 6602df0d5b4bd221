import json
import sqlite3


def test_scripted_json_reports_every_environment(duet):
    proc = duet("scripted", "--trials", 5, "--seed", 2, "--json", check=True)
    data = json.loads(proc.stdout)
    assert set(data) == {"E10", "E01", "E00", "E11"}
    for row in data.values():
        assert 0.0 <= row["success_rate"] <= 1.0
        assert row["success"] + row["crash"] + row["trial_and_error"] + row["timeout"] == 5


def test_scripted_table(duet):
    proc = duet("scripted", "--trials", 2, check=True)
    assert "E11" in proc.stdout and "success" in proc.stdout


def test_bad_override_is_one_line_without_traceback(duet):
    for args, fragment in [
        (("--set", "noise.motr=0.2"), "noise.motr"),
        (("--set", "trial.dt=-1"), "trial.dt"),
        (("--set", "robot.radius=\"big\""), "robot.radius"),
        (("--preset", "nope"), "nope"),
        (("--config", "/nonexistent.toml"), "nonexistent"),
        (("--trials", "0"), "trials"),
    ]:
        proc = duet("scripted", *args)
        assert proc.returncode != 0, args
        assert "Traceback" not in proc.stderr, proc.stderr
        assert fragment in proc.stderr, (args, proc.stderr)
        assert len(proc.stderr.strip().splitlines()) <= 3, proc.stderr


def test_malformed_toml_is_reported(duet, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[noise\nmotor = 0.2\n")
    proc = duet("scripted", "--config", bad)
    assert proc.returncode != 0 and "malformed TOML" in proc.stderr and "Traceback" not in proc.stderr


def test_bench_json_reports_every_key_consistently(duet):
    proc = duet("bench", "--json", "--generations", 1, "--repeats", 2, "--threads", 2, check=True)
    r = json.loads(proc.stdout)
    assert r["repeats"] == 2
    for key in ("robot_cycles_per_second_1_thread", "robot_cycles_per_second_all_threads", "threads",
                "seconds_per_generation", "peak_rss_mb", "projected_full_experiment_seconds"):
        assert key in r, key
    assert r["threads"] == 2
    assert r["robot_cycles_per_second_1_thread"] > 0 and r["robot_cycles_per_second_all_threads"] > 0
    assert r["robot_cycles_per_second_runs_side_by_side"] > 0
    # the experiment's ten runs go side by side, one per thread: that is what is projected
    projected = r["seconds_per_generation_runs_side_by_side"] * 10 * 4800
    assert abs(r["projected_full_experiment_seconds"] - projected) <= 1e-9 * projected
    assert abs(r["scaling"] - r["robot_cycles_per_second_all_threads"] / r["robot_cycles_per_second_1_thread"]) < 1e-9
    # the fixed population's trials last long, as in most of a real run: the bench measures them
    assert 500 < r["mean_cycles_per_trial"] <= 900
    assert 0 < r["peak_rss_mb"] < 10_000
    assert r["vector_path"] in ("avx512", "avx2", "baseline")


def test_narrower_copies_of_the_loop_can_be_asked_for_and_give_the_same_run(duet, tmp_path):
    stores = {}
    for simd in ("auto", "avx2", "baseline"):
        out = tmp_path / simd
        duet("evolve", "--runs", 1, "--generations", 2, "--threads", 2, "--out", out, check=True,
             env={"DUET_SIMD": simd})
        db = sqlite3.connect(out / "runs.sqlite")
        stores[simd] = db.execute("SELECT run, generation, best, mean, min, std, best_index, best_genotype, fitness, cycles"
                                   " FROM generations ORDER BY run, generation").fetchall()
        db.close()
    assert len(stores["auto"]) == 2 and stores["auto"] == stores["baseline"] == stores["avx2"]
    paths = {}
    for simd in ("auto", "avx2", "baseline"):
        proc = duet("bench", "--json", "--generations", 1, "--repeats", 1, env={"DUET_SIMD": simd}, check=True)
        paths[simd] = json.loads(proc.stdout)["vector_path"]
    assert paths["baseline"] == "baseline"
    # a setting is a ceiling: never a wider copy than asked, and auto takes the widest there is
    assert paths["avx2"] in ("avx2", "baseline")
    assert paths["auto"] == max(paths.values(), key=("baseline", "avx2", "avx512").index)


def test_a_bad_simd_choice_is_refused_in_one_line(duet):
    proc = duet("bench", "--generations", 1, env={"DUET_SIMD": "avx9000"})
    assert proc.returncode != 0 and "DUET_SIMD" in proc.stderr and "avx9000" in proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_bench_rejects_a_bad_thread_count(duet):
    for args, name in [(("--threads", -1), "threads"), (("--repeats", 0), "repeats")]:
        proc = duet("bench", *args)
        assert proc.returncode != 0 and name in proc.stderr and "Traceback" not in proc.stderr
