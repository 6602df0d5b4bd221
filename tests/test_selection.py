import sqlite3

import numpy as np
import pandas as pd
import pytest

import acoustic_duet as ad
from acoustic_duet.selection import FIRST_REEVALUATION_GENERATION, reevaluate_leaders
from acoustic_duet.store import RunStore

TINY = ["--set", "ga.population=8", "--set", "ga.parents=6", "--set", "ga.elite=2",
        "--set", "evaluation.trials_per_environment=1"]


@pytest.fixture
def evolved(duet, tmp_path):
    out = tmp_path / "full"
    duet("evolve", "--generations", 12, "--seed", 3, "--out", out, *TINY, check=True)
    return out


def test_the_candidates_are_the_generations_with_the_highest_recorded_fitness(evolved):
    with RunStore.open(evolved) as store:
        result = reevaluate_leaders(store, 0, candidates=5, repetitions=3)
        history = store.table("generations")
    expected = history.sort_values(["best", "generation"], ascending=[False, True]).head(5)
    assert list(result.table.generation) == list(expected.generation)
    assert np.allclose(result.table.evolved_fitness, expected.best)
    assert result.paper == store_best_first(evolved)
    assert result.table.chosen.sum() == 1 and result.table.set_index("generation").chosen[result.chosen]


def store_best_first(path):
    with RunStore.open(path) as store:
        return store.best_genotype(0)[0]


def test_the_champion_has_the_highest_mean_over_trials_evolution_never_drew(evolved):
    with RunStore.open(evolved) as store:
        result = reevaluate_leaders(store, 0, candidates=6, repetitions=4)
        info = store.run(0)
        genes = np.stack([store.best_genotype(0, int(g))[3] for g in result.table.generation])
    again = np.mean([ad.evaluate(genes, info.config, info.seed, FIRST_REEVALUATION_GENERATION + r,
                                 indices=[0] * len(genes)).fitness for r in range(4)], axis=0)
    assert np.array_equal(result.table.mean_fitness.to_numpy(), again)
    top = result.table[result.table.mean_fitness == result.table.mean_fitness.max()]
    assert result.chosen == top.generation.min()


def test_equal_genotypes_score_equally_and_the_earliest_wins(evolved):
    with sqlite3.connect(evolved / "runs.sqlite") as db:  # every generation's best made the same genotype
        blob = db.execute("SELECT best_genotype FROM generations WHERE generation = 7").fetchone()[0]
        db.execute("UPDATE generations SET best_genotype = ?", (blob,))
    with RunStore.open(evolved) as store:
        result = reevaluate_leaders(store, 0, candidates=4, repetitions=2)
    assert result.table.mean_fitness.nunique() == 1
    assert result.chosen == result.table.generation.min()


def test_the_choice_does_not_depend_on_the_thread_count(evolved):
    with RunStore.open(evolved) as store:
        one = reevaluate_leaders(store, 0, candidates=5, repetitions=3, threads=1)
        two = reevaluate_leaders(store, 0, candidates=5, repetitions=3, threads=2)
    pd.testing.assert_frame_equal(one.table, two.table)


def test_more_candidates_than_generations_takes_them_all_and_bad_counts_are_refused(evolved):
    with RunStore.open(evolved) as store:
        assert len(reevaluate_leaders(store, 0, candidates=100, repetitions=1).table) == 12
        for name in ("candidates", "repetitions"):
            with pytest.raises(ad.StoreError, match=f"{name} = 0"):
                reevaluate_leaders(store, 0, **{name: 0})


def test_champions_by_the_reevaluated_rule_copy_the_chosen_generation_and_verify(duet, evolved, tmp_path):
    table_path = tmp_path / "candidates.csv"
    proc = duet("champions", evolved, "--out", tmp_path / "champ", "--rule", "reevaluated",
                "--candidates", 5, "--repetitions", 3, "--export", table_path, check=True)
    table = pd.read_csv(table_path)
    chosen = int(table[table.chosen].generation.iloc[0])
    assert f"run 0: generation {chosen} " in proc.stdout and "the paper's rule keeps generation" in proc.stdout
    assert ad.load_run(tmp_path / "champ").best_record()[0] == chosen
    ok = duet("verify", tmp_path / "champ")
    assert ok.returncode == 0 and "identical to the bit" in ok.stdout


def test_champions_refuse_options_of_the_other_rule_and_a_kept_generation_above_the_choice(duet, evolved, tmp_path):
    for args, named in ((["--rule", "reevaluated", "--ties", "last"], "--ties"),
                        (["--export", tmp_path / "x.csv"], "--export"),
                        (["--rule", "reevaluated", "--export", tmp_path / "no" / "x.csv"], "its folder does not exist"),
                        (["--rule", "reevaluated", "--candidates", 0], "--candidates"),
                        (["--pool", "whole-run"], "--pool"),
                        (["--rule", "reevaluated", "--pool", "all"], "--pool"),
                        (["--rule", "reevaluating"], "--rule")):
        proc = duet("champions", evolved, "--out", tmp_path / "bad", *args)
        assert proc.returncode != 0 and named in proc.stderr and "Traceback" not in proc.stderr
        assert not (tmp_path / "bad").exists()
    with RunStore.open(evolved) as store:  # a chosen generation below the run's record cannot keep the record beside it
        history = store.table("generations").sort_values("best")
        low, high = int(history.generation.iloc[0]), int(history.generation.iloc[-1])
        with pytest.raises(ad.StoreError, match=f"generation {high} .* would take the place of the champion .generation {low}"):
            store.copy_champions(tmp_path / "bad", {0: [high]}, chosen={0: low})
        store.copy_champions(tmp_path / "low", chosen={0: low})
    assert ad.load_run(tmp_path / "low").best_record()[0] == low
    assert not (tmp_path / "bad").exists()


def test_the_whole_run_pool_screens_every_generation_and_keeps_the_papers_champion(evolved):
    with RunStore.open(evolved) as store:
        result = reevaluate_leaders(store, 0, candidates=4, repetitions=2, pool="whole_run", screening=3)
        info = store.run(0)
        bests = store.generation_bests(0)
        leading = reevaluate_leaders(store, 0, candidates=4, repetitions=2)
    assert result.paper == leading.paper == store_best_first(evolved)
    assert result.table.generation.iloc[0] == result.paper, "the paper's champion competes, first"
    others = [b for b in bests if b[0] != result.paper]
    genes = np.stack([b[3] for b in others])
    screened = np.mean([ad.evaluate(genes, info.config, info.seed, 2**33 + r, indices=[0] * len(genes)).fitness
                        for r in range(3)], axis=0)
    top = sorted(range(len(others)), key=lambda k: (-screened[k], others[k][0]))[:3]
    assert set(result.table.generation.iloc[1:]) == {others[k][0] for k in top}
    assert set(result.table.generation) != set(leading.table.generation), "another pool than the leading one"
    with RunStore.open(evolved) as store:
        with pytest.raises(ad.StoreError, match="pool 'all'"):
            reevaluate_leaders(store, 0, pool="all")


def test_kept_oracle_trials_count_in_a_runs_generations_but_not_in_the_reevaluation(duet, tmp_path):
    from acoustic_duet.bench import bench_population

    out = tmp_path / "kept"
    duet("evolve", "--generations", 4, "--seed", 5, "--out", out, *TINY, "--set", "controller.oracle_kept=2", check=True)
    duet("verify", out, check=True)  # the generations were scored with their kept oracle trials
    with RunStore.open(out) as store:
        config, seed = store.run(0).config, store.run(0).seed
    plain = config.with_updates({"controller": {"oracle_kept": 0}})
    genes = bench_population()[:8]
    def fitness(c, generation):
        return ad.evaluate(genes, c, seed, generation).fitness.tolist()
    assert fitness(config, 2) != fitness(plain, 2)
    for generation in (FIRST_REEVALUATION_GENERATION, FIRST_REEVALUATION_GENERATION + 5):
        assert fitness(config, generation) == fitness(plain, generation)


def test_the_success_rule_keeps_at_each_stage_the_candidates_whose_worst_environment_succeeds_most(evolved):
    from acoustic_duet.post import post_evaluate, summarise
    from acoustic_duet.selection import FIRST_SELECTION_SEED, choose_by_success

    with RunStore.open(evolved) as store:
        result = choose_by_success(store, 0, every=3, stages=((1, 3), (2, 1)))
        info = store.run(0)
        genes = {int(g): store.best_genotype(0, int(g))[3] for g in result.table.generation.unique()}
        paper = store.best_genotype(0)[0]
    first = result.table[result.table.stage == 0]
    assert set(first.generation) == {0, 3, 6, 9, paper}, "every third generation's best and the paper's champion"
    assert first.kept.sum() == 3 and set(result.table[result.table.stage == 1].generation) == set(first.generation[first.kept])
    for _, row in result.table.iterrows():  # each stage on its own seed, never the reported post-evaluation's 0
        rates = summarise(post_evaluate(genes[int(row.generation)], info.config, seed=FIRST_SELECTION_SEED + int(row.stage),
                                        repetitions=int(row.repetitions)))["success %"].to_numpy()
        assert np.array_equal(rates, row[list(ad.ENVIRONMENTS)].to_numpy(dtype=float))
    ranked = first.sort_values(["worst", "mean", "generation"], ascending=[False, False, True])
    assert set(ranked.generation[:3]) == set(first.generation[first.kept])
    last = result.table[result.table.stage == 1].sort_values(["worst", "mean", "generation"], ascending=[False, False, True])
    assert result.chosen == last.generation.iloc[0] and result.paper == paper


def test_duet_champions_by_success_copies_the_chosen_generation(duet, evolved, tmp_path):
    out, table = tmp_path / "by-success", tmp_path / "candidates.csv"
    proc = duet("champions", evolved, "--out", out, "--rule", "success", "--every", 4, "--export", table, check=True)
    chosen = int(proc.stdout.split("run 0: generation ")[1].split()[0])
    with RunStore.open(out) as store:
        assert store.best_genotype(0)[0] == chosen
    written = pd.read_csv(table)
    assert set(written.stage) == {0, 1, 2} and written[(written.stage == 2) & written.kept].generation.tolist() == [chosen]
    bad = duet("champions", evolved, "--out", tmp_path / "x", "--rule", "success", "--ties", "last")
    assert bad.returncode != 0 and "--ties" in bad.stderr and "Traceback" not in bad.stderr
    bad = duet("champions", evolved, "--out", tmp_path / "y", "--rule", "success", "--every", 0)
    assert bad.returncode != 0 and "--every" in bad.stderr and "Traceback" not in bad.stderr
