"""Screens: champions classified by the rotations they open, and the variants a screen varies."""

from pathlib import Path

import numpy as np
import pytest

import acoustic_duet as ad
from acoustic_duet.post import post_evaluate, summarise
from acoustic_duet.screen import classify, condition_table, screen_store

TINY = ["--set", "ga.population=8", "--set", "ga.parents=6", "--set", "ga.elite=2",
        "--set", "evaluation.trials_per_environment=1"]


def success(e10, e01, e00, e11):
    return {"E10": e10, "E01": e01, "E00": e00, "E11": e11}


@pytest.mark.parametrize("rates, cls", [
    (success(99, 95, 90, 91), "two-way"),
    (success(99, 95, 89.9, 91), "both rotations"),
    (success(60, 55, 50, 70), "both rotations"),
    (success(99, 99, 49, 0), "one rotation"),
    (success(0, 10, 80, 51), "one rotation"),
    (success(99, 0, 99, 0), "none"),
    (success(0, 0, 0, 0), "none"),
])
def test_classes(rates, cls):
    assert classify(rates) == cls


def test_the_oracle_makes_every_phase_two_sc_right():
    # an evolved genotype of the bench population: its groups reach phase 2
    raw = (Path(ad.__file__).parent / "data" / "bench_population.f64").read_bytes()
    genes = np.frombuffer(raw, dtype="<f8").reshape(-1, 67)[0]
    for config, always_right in ((ad.Config().with_overrides(["controller.sc_source=\"oracle\""]), True),
                                 (ad.Config(), False)):
        trials = post_evaluate(genes, config, repetitions=2)
        trials = trials[trials.phase2_cycles > 0]
        right = (trials.sc_correct_lower == trials.phase2_cycles) & (trials.sc_correct_upper == trials.phase2_cycles)
        if always_right:
            assert len(trials) > 0 and right.all()
        else:
            assert not right.all()


def test_config_lists_the_variants_with_their_defaults(duet):
    text = duet("config", check=True).stdout
    for line in ('sc_source = "network"', "min_lever_sum = 0.0", "friction = 0.0", 'trial_and_error = "touch"'):
        assert line in text
    bad = duet("evolve", "--generations", "1", "--set", 'controller.sc_source="psychic"')
    assert bad.returncode != 0 and "controller.sc_source" in bad.stderr and "Traceback" not in bad.stderr


def test_screen_classifies_every_run_of_a_store(duet, tmp_path):
    out = tmp_path / "store"
    duet("evolve", "--generations", "3", "--runs", "2", "--out", out, "--set", 'controller.sc_source="oracle"', *TINY,
         check=True)
    runs = screen_store(out, repetitions=1, every=1)
    assert [r.run for r in runs] == [0, 1]
    for r in runs:
        assert r.cls in ("two-way", "both rotations", "one rotation", "none")
        assert r.generations == 3
        # the classification is that of the champion's own post-evaluation
        with ad.store.RunStore.open(out) as store:
            _, _, _, genes = store.best_genotype(r.run)
            info = store.run(r.run)
        s = summarise(post_evaluate(genes, info.config, repetitions=1))
        assert classify({e: s.loc[e, "success %"] for e in s.index}) == r.cls
    table = condition_table(runs)
    assert table.loc[0, "runs"] == 2
    assert table.loc[0, ["two-way", "both rotations", "one rotation", "none"]].sum() == 2
    proc = duet("screen", out, "--repetitions", "1", "--out", tmp_path / "screen.csv", check=True)
    assert "two-way" in proc.stdout and (tmp_path / "screen.conditions.csv").exists()
