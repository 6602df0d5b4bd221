import os
import signal
import sqlite3

import pytest

from acoustic_duet.config import ConfigError
from acoustic_duet.experiment import load_experiment, register_runs, run_unfinished
from acoustic_duet.runs import StopFlag, code_version

SMALL = '"ga.population" = {pop}, "ga.parents" = {par}, "ga.elite" = 2, "evaluation.trials_per_environment" = 1'


def experiment_file(tmp_path, generations=6, pop=8, par=6):
    small = SMALL.format(pop=pop, par=par)
    path = tmp_path / "exp.toml"
    path.write_text(f"""
name = "tiny"
preset = "paper"
generations = {generations}
seeds = [1, 2]
[conditions.quiet]
set = {{ {small} }}
[conditions.noisier]
set = {{ {small}, "noise.motor" = 0.2 }}
""")
    return path


def rows(out):
    with sqlite3.connect(os.path.join(out, "runs.sqlite")) as db:
        return db.execute("SELECT run, generation, best, mean, best_index, best_genotype, fitness FROM generations"
                          " ORDER BY run, generation").fetchall()


def statuses(out):
    with sqlite3.connect(os.path.join(out, "runs.sqlite")) as db:
        return db.execute("SELECT condition, seed, status FROM runs ORDER BY run").fetchall()


def prepare(tmp_path, name, **kw):
    out = tmp_path / name
    register_runs(out, load_experiment(experiment_file(tmp_path, **kw)), code_version())
    return out


@pytest.fixture(scope="module")
def ray_cluster():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


def test_experiment_file_is_checked(tmp_path):
    exp = load_experiment(experiment_file(tmp_path))
    assert [c.name for c in exp.conditions] == ["quiet", "noisier"] and exp.seeds == [1, 2]
    assert exp.config(exp.conditions[1])["noise.motor"] == 0.2
    bad = tmp_path / "bad.toml"
    for text, fragment in [('seeds = "one"', "seeds"), ('[conditions.x]\nset = { "noise.motr" = 1 }', "noise.motr"),
                           ('colour = 3', "colour"), ('generations = 0', "generations"), ("[conditions", "malformed")]:
        bad.write_text(text)
        with pytest.raises(ConfigError, match=fragment):
            load_experiment(bad)


def test_local_and_ray_backends_give_identical_stores(tmp_path, ray_cluster):
    local, remote = prepare(tmp_path, "local"), prepare(tmp_path, "ray")
    assert run_unfinished(local, backend="local", cores=2)
    assert run_unfinished(remote, backend="ray")
    assert len(rows(local)) == 4 * 6
    assert rows(local) == rows(remote)
    assert statuses(local) == statuses(remote) == [("quiet", 1, "finished"), ("quiet", 2, "finished"),
                                                   ("noisier", 1, "finished"), ("noisier", 2, "finished")]


def test_one_two_and_three_cores_give_identical_stores(tmp_path):
    # with 2 or 3 cores the four runs step at once on one shared pool of threads
    stores = [prepare(tmp_path, f"cores{cores}") for cores in (1, 2, 3)]
    for cores, out in zip((1, 2, 3), stores):
        run_unfinished(out, cores=cores)
    assert len(rows(stores[0])) == 4 * 6
    assert rows(stores[0]) == rows(stores[1]) == rows(stores[2])


def test_a_killed_ray_worker_loses_nothing(tmp_path, ray_cluster):
    straight = prepare(tmp_path, "straight", generations=30, pop=24, par=18)
    run_unfinished(straight, cores=2)
    killed = prepare(tmp_path, "killed", generations=30, pop=24, par=18)
    victims = []

    def kill_once(info, stats, seconds, pid):
        if not victims and info.run == 0 and stats["generation"] == 3:
            victims.append(pid)
            os.kill(pid, signal.SIGKILL)

    assert run_unfinished(killed, backend="ray", on_generation=kill_once)
    assert victims and victims[0] != os.getpid(), "a worker process was killed"
    assert rows(killed) == rows(straight)


def test_restarting_an_interrupted_experiment_completes_only_what_is_missing(tmp_path):
    straight = prepare(tmp_path, "straight", generations=20, pop=24, par=18)
    run_unfinished(straight, cores=1)
    out = prepare(tmp_path, "interrupted", generations=20, pop=24, par=18)
    stop, seen = StopFlag(), []

    def stop_soon(info, stats, seconds, pid):
        seen.append(info.run)
        if len(seen) == 8:
            stop.requested = True

    assert not run_unfinished(out, cores=2, stop=stop, on_generation=stop_soon)
    before = rows(out)
    assert 8 <= len(before) < 80
    with sqlite3.connect(os.path.join(out, "runs.sqlite")) as db:
        timings = db.execute("SELECT run, generation, elapsed FROM generations").fetchall()
    # started again from the same file: nothing is registered twice, only what is missing runs
    assert register_runs(out, load_experiment(experiment_file(tmp_path, generations=20, pop=24, par=18)),
                         code_version()) == []
    assert run_unfinished(out, cores=2)
    with sqlite3.connect(os.path.join(out, "runs.sqlite")) as db:
        kept = db.execute("SELECT run, generation, elapsed FROM generations").fetchall()
    assert set(timings) <= set(kept), "stored generations were not recomputed"
    assert rows(out) == rows(straight)


def test_a_changed_condition_is_refused(tmp_path):
    out = prepare(tmp_path, "changed")
    path = experiment_file(tmp_path)
    path.write_text(path.read_text().replace('"noise.motor" = 0.2', '"noise.motor" = 0.3'))
    from acoustic_duet.store import StoreError

    with pytest.raises(StoreError, match="noisier"):
        register_runs(out, load_experiment(path), code_version())


def test_experiment_cli(duet, tmp_path):
    path = experiment_file(tmp_path, generations=2)
    proc = duet("experiment", path, "--out", tmp_path / "cli", check=True)
    assert "2 condition(s) x 2 seed(s)" in proc.stdout and "4 new run(s)" in proc.stdout
    again = duet("experiment", path, "--out", tmp_path / "cli", check=True)
    assert "0 new run(s)" in again.stdout
    bad = duet("experiment", tmp_path / "missing.toml")
    assert bad.returncode != 0 and "missing.toml" in bad.stderr and "Traceback" not in bad.stderr
