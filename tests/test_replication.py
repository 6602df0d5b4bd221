"""The shipped champions of the replication study re-post-evaluate to their documented success
rates, within sampling error."""

import math
from pathlib import Path

import pandas as pd
import pytest

import acoustic_duet as ad
from acoustic_duet.post import post_evaluate, summarise

DATA = Path(__file__).resolve().parent.parent / "data" / "replication"


def test_a_shipped_champion_reproduces_its_documented_success_rates():
    documented = {r: pd.read_csv(DATA / f"post_run{r}.csv", index_col=0) for r in range(10)}
    # the champion with the most varied success (rates between 0 and 100 test the most)
    run = max(documented, key=lambda r: documented[r]["success %"].mean())
    champion = ad.load_run(DATA / "champions", run)
    trials = post_evaluate(champion.best_genotype(), champion.config, seed=1, repetitions=4)
    again = summarise(trials)
    for env in ad.ENVIRONMENTS:
        p = documented[run].loc[env, "success %"] / 100
        n = again.loc[env, "trials"]
        tolerance = 4 * math.sqrt(max(p * (1 - p), 0.01) / n)
        assert abs(again.loc[env, "success %"] / 100 - p) <= tolerance, (run, env, p, again.loc[env, "success %"])


@pytest.mark.parametrize("study, run, generation, table", [
    ("lights-inside-fs-speaker-continued", 0, 5470, "post_g5470.csv"),
    ("lights-inside-fs-speaker-16", 6, 1740, "post_run6_g1740.csv"),
    ("lights-inside-fs-speaker-16", 6, 4799, "post_run6_g4799.csv"),
    ("lights-inside-fs-speaker-16-more", 7, 4150, "post_run7_g4150.csv"),
    ("handover-late-partner-voice-fs-speaker-16", 5, 3400, "post_run5_g3400.csv"),
    ("handover-kept-partner-voice-fs-speaker-16", 5, 1525, "post_run5_g1525.csv"),
    ("handover-half-kept-partner-voice-fs-speaker-16", 5, 4600, "post_run5_g4600.csv"),
    ("early-sc-half-kept-partner-voice-fs-speaker-16", 5, 3000, "post_run5.csv"),
])
def test_the_groups_that_succeed_everywhere_reproduce_their_documented_rates(study, run, generation, table):
    shipped = DATA / study
    documented = pd.read_csv(shipped / table, index_col=0)
    assert (documented["success %"] > 98).all()
    with ad.RunStore.open(shipped / "champions") as store:
        genes, config = store.best_genotype(run, generation)[3], store.run(run).config
    again = summarise(post_evaluate(genes, config, seed=1, repetitions=4))
    for env in ad.ENVIRONMENTS:
        p = documented.loc[env, "success %"] / 100
        n = again.loc[env, "trials"]
        tolerance = 4 * math.sqrt(max(p * (1 - p), 0.01) / n)
        assert abs(again.loc[env, "success %"] / 100 - p) <= tolerance, (env, p, again.loc[env, "success %"])


@pytest.mark.parametrize("study, preset, differs_from", [
    ("lights-inside-fs-speaker-16", "lights-inside-fs-speaker-16", "lights-inside"),
    ("lights-inside-fs-speaker-16-more", "lights-inside-fs-speaker-16", "lights-inside"),
    ("lights-inside-fs-speaker-16-fresh", "lights-inside-fs-speaker-16", "lights-inside"),
    ("lights-inside-fs-speaker-16-replaced", "lights-inside-fs-speaker-16-replaced", "lights-inside-fs-speaker-16"),
    ("lights-inside-fs-speaker-24", "lights-inside-fs-speaker-24", "lights-inside-fs-speaker-16"),
    ("lights-inside-fs-speaker-16-rounds", "lights-inside-fs-speaker-16-rounds", "lights-inside-fs-speaker-16"),
])
def test_the_named_preset_is_the_condition_its_studies_ran(study, preset, differs_from):
    from acoustic_duet.experiment import load_experiment

    experiment = load_experiment(Path(__file__).resolve().parent.parent / "experiments" / f"{study}.toml")
    config = ad.Config.preset(preset)
    assert [experiment.config(condition) for condition in experiment.conditions] == [config]
    assert config != ad.Config.preset(differs_from)


def test_every_champion_verifies_to_the_bit(duet):
    for champions, runs in ((DATA / "champions", 10), (DATA / "sc-trial-end" / "champions", 10),
                            (DATA / "sc-trial-end-partner-voice" / "champions", 6),
                            (DATA / "lights-inside-sc-trial-end" / "champions", 6),
                            (DATA / "lights-inside-sc-unbroken" / "champions", 8),
                            (DATA / "lights-inside-incremental" / "champions", 2),
                            (DATA / "lights-inside-handover" / "champions", 2),
                            (DATA / "lights-inside-handover-unbroken" / "champions", 4),
                            (DATA / "lights-inside-te-earned" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-continued" / "champions", 1),
                            (DATA / "lights-inside-fs-speaker-16" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-more" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-fresh" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-fresh" / "champions-reevaluated", 10),
                            (DATA / "handover-fs-speaker-16" / "champions", 10),
                            (DATA / "handover-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "lights-inside-fs-speaker-16-replaced" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-replaced" / "champions-reevaluated", 10),
                            (DATA / "lights-inside-fs-speaker-24" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-24" / "champions-reevaluated", 10),
                            (DATA / "lights-inside-fs-speaker-16-press-credit" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-press-credit" / "champions-reevaluated", 10),
                            (DATA / "lights-inside-fs-speaker-16-partner-voice" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-partner-voice" / "champions-reevaluated", 10),
                            (DATA / "lights-inside-fs-speaker-16-plain-roulette" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-plain-roulette" / "champions-reevaluated", 10),
                            (DATA / "lights-inside-fs-speaker-16-two-way-runs" / "champions", 2),
                            (DATA / "lights-inside-fs-speaker-16-two-way-runs" / "champions-reevaluated", 2),
                            (DATA / "lights-inside-fs-speaker-16-rounds" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-rounds" / "champions-reevaluated", 10),
                            (DATA / "lights-inside-fs-speaker-16-mutation" / "champions", 10),
                            (DATA / "lights-inside-fs-speaker-16-mutation" / "champions-reevaluated", 10),
                            (DATA / "handover-phase2-fs-speaker-16" / "champions", 10),
                            (DATA / "handover-phase2-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "handover-scored-fs-speaker-16" / "champions", 10),
                            (DATA / "handover-scored-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "handover-scored-unbroken-fs-speaker-16" / "champions", 10),
                            (DATA / "handover-scored-unbroken-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "handover-late-partner-voice-fs-speaker-16" / "champions", 10),
                            (DATA / "handover-late-partner-voice-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "handover-kept-partner-voice-fs-speaker-16" / "champions", 10),
                            (DATA / "handover-kept-partner-voice-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "handover-half-kept-partner-voice-fs-speaker-16" / "champions", 10),
                            (DATA / "handover-half-kept-partner-voice-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "early-sc-half-kept-partner-voice-fs-speaker-16" / "champions", 10),
                            (DATA / "early-sc-half-kept-partner-voice-fs-speaker-16" / "champions-reevaluated", 10),
                            (DATA / "early-sc-half-kept-partner-voice-fs-speaker-16" / "champions-by-success", 10),
                            (DATA / "early-sc-half-kept-partner-voice-fs-speaker-16-more" / "champions", 10),
                            (DATA / "early-sc-half-kept-partner-voice-fs-speaker-16-more" / "champions-reevaluated", 10),
                            (DATA / "early-sc-half-kept-partner-voice-fs-speaker-16-more" / "champions-by-success", 10)):
        proc = duet("verify", champions, check=True)
        assert proc.stdout.count("all identical to the bit") == runs, champions


@pytest.mark.parametrize("study, runs", [
    ("lights-inside-fs-speaker-16-fresh", 10), ("handover-fs-speaker-16", 10),
    ("lights-inside-fs-speaker-16-replaced", 10), ("lights-inside-fs-speaker-24", 10),
    ("lights-inside-fs-speaker-16-press-credit", 10), ("lights-inside-fs-speaker-16-partner-voice", 10),
    ("lights-inside-fs-speaker-16-plain-roulette", 10), ("lights-inside-fs-speaker-16-two-way-runs", 2),
    ("lights-inside-fs-speaker-16-rounds", 10), ("lights-inside-fs-speaker-16-mutation", 10),
    ("handover-phase2-fs-speaker-16", 10), ("handover-scored-fs-speaker-16", 10),
    ("handover-scored-unbroken-fs-speaker-16", 10), ("handover-late-partner-voice-fs-speaker-16", 10),
    ("handover-kept-partner-voice-fs-speaker-16", 10), ("handover-half-kept-partner-voice-fs-speaker-16", 10),
    ("early-sc-half-kept-partner-voice-fs-speaker-16", 10), ("early-sc-half-kept-partner-voice-fs-speaker-16-more", 10)])
def test_the_reevaluated_champions_are_the_generations_their_table_chose(study, runs):
    shipped = DATA / study
    candidates = pd.read_csv(shipped / "candidates.csv")
    chosen = candidates[candidates.chosen].set_index("run").generation
    assert len(chosen) == runs
    with ad.RunStore.open(shipped / "champions-reevaluated") as store, ad.RunStore.open(shipped / "champions") as paper:
        for run, generation in chosen.items():
            assert store.best_genotype(run)[0] == generation
            by_rule = candidates[candidates.run == run].iloc[0]  # the highest recorded F, the paper's champion
            assert paper.best_genotype(run)[0] == by_rule.generation
            top = candidates[candidates.run == run].mean_fitness.max()
            assert candidates[(candidates.run == run) & candidates.chosen].mean_fitness.iloc[0] == top


@pytest.mark.parametrize("study, runs", [("early-sc-half-kept-partner-voice-fs-speaker-16", 10),
                                         ("early-sc-half-kept-partner-voice-fs-speaker-16-more", 10)])
def test_the_champions_by_success_are_the_generations_their_table_kept_last(study, runs):
    shipped = DATA / study
    candidates = pd.read_csv(shipped / "candidates-by-success.csv")
    last = candidates[candidates.stage == candidates.stage.max()]
    assert (last.repetitions == 100).all() and set(candidates.stage) == {0, 1, 2}
    with ad.RunStore.open(shipped / "champions-by-success") as store:
        assert len(store.runs()) == runs
        for run, rows in last.groupby("run"):
            assert rows.kept.sum() == 1
            best = rows.sort_values(["worst", "mean", "generation"], ascending=[False, False, True]).iloc[0]
            assert rows[rows.kept].generation.iloc[0] == best.generation == store.best_genotype(run)[0]


def test_every_screen_champion_verifies_to_the_bit(duet):
    screens = sorted((DATA / "screens").glob("*/champions"))
    assert len(screens) >= 22
    for champions in screens:
        runs = len(ad.RunStore.open(champions).runs())
        proc = duet("verify", champions, check=True)
        assert runs > 0 and proc.stdout.count("all identical to the bit") == runs, champions


def test_phase_two_measures_see_a_categorisation_the_sound_settles_late():
    from acoustic_duet.post import Intervention
    from acoustic_duet.protocol import protocol_measures

    # g9 of the sc-trial-end study: Sc is set by the sound after the phase switch, not before
    champion = ad.load_run(DATA / "sc-trial-end" / "champions", 8)
    heard = protocol_measures(champion.best_genotype(), champion.config, seed=1, per_order=1)
    assert (heard["I(rotation; Sc) phase 2"] > 0.3).all()
    assert (heard["I(rotation; Sc) start of phase 2"] < 0.1).all()
    deaf = protocol_measures(champion.best_genotype(), champion.config, seed=1, per_order=1,
                             intervention=Intervention(deafen="both"))
    assert (deaf["I(rotation; Sc) phase 2"].abs() < 0.05).all()
