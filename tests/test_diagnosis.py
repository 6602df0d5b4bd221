"""Fitness spread and mutant neighbourhoods of a genotype (docs/replication.md)."""

from pathlib import Path

import numpy as np
import pytest

import acoustic_duet as ad
from acoustic_duet.diagnosis import fitness_spread, mutant_neighbourhood

CHAMPIONS = Path(__file__).resolve().parent.parent / "data" / "replication" / "champions"


@pytest.fixture(scope="module")
def champion():
    return ad.load_run(CHAMPIONS, 5)


def test_the_spread_is_of_fresh_evaluations_with_the_evolution_keys(champion):
    genes, config = champion.best_genotype(), champion.config
    f = fitness_spread(genes, config, evaluations=12, seed=3)
    assert f.shape == (12,) and f.std() > 0
    # the first eight are generation 0's copies 0..7 under that seed
    again = ad.evaluate(np.repeat(genes[None, :], 8, 0), config, seed=3, generation=0, threads=1).fitness
    assert np.array_equal(f[:8], again)


def test_children_without_mutation_score_as_the_parent_does(champion):
    genes, config = champion.best_genotype(), champion.config
    parent, kids = mutant_neighbourhood(genes, config, children=3, probability=0.0, evaluations=8)
    assert (kids.genes_mutated == 0).all()
    # an unmutated child is the parent evaluated under the child's own keys
    own_keys = ad.evaluate(np.repeat(genes[None, :], 8, 0), config, seed=7, generation=1001, threads=1).fitness
    assert kids.F[1] == pytest.approx(own_keys.mean(), abs=1e-12)
    assert kids.delta_F[1] == pytest.approx(kids.F[1] - parent["F"], abs=1e-12)
    parent2, kids2 = mutant_neighbourhood(genes, config, children=3, probability=0.5, evaluations=8)
    assert parent2 == parent
    assert (kids2.genes_mutated > 10).all()
    assert 0.0 <= parent["anticlockwise"] <= 1.0 and 0.0 <= parent["clockwise"] <= 1.0


def test_bad_arguments_name_the_value(champion):
    with pytest.raises(ValueError, match="probability = 2"):
        mutant_neighbourhood(champion.best_genotype(), champion.config, probability=2)
    with pytest.raises(ValueError, match="evaluations = 0"):
        fitness_spread(champion.best_genotype(), champion.config, evaluations=0)


def test_g4_needs_its_own_sound_to_hold_sc_in_phase_one():
    from acoustic_duet.diagnosis import phase_one_sound
    from acoustic_duet.post import Intervention

    hearing = phase_one_sound(CHAMPIONS, 3, sequences=3)
    deaf = phase_one_sound(CHAMPIONS, 3, sequences=3, intervention=Intervention(deafen="both"))
    assert hearing["sc_1"] > 0.8 and hearing["speaker_on"] > 0.2
    assert deaf["sc_1"] == 0.0 and deaf["crash_after_first"] == 1.0


def test_the_mirrored_mm_pushes_the_other_rotation_given_the_same_sc(champion):
    from acoustic_duet.diagnosis import mirror_mm, mirror_test

    genes, config = champion.best_genotype(), champion.config
    assert np.array_equal(mirror_mm(mirror_mm(genes)), genes)
    assert not np.array_equal(mirror_mm(genes), genes)
    assert np.array_equal(mirror_mm(genes)[18:], genes[18:]), "MC is left as it is"
    table = mirror_test(genes, config, repetitions=1).set_index(["MM", "Sc"])
    # g6 pushes clockwise holding Sc = 1; its mirror image, given Sc = 1, pushes anticlockwise
    original = table.loc[("as evolved", "clamped to 1"), "clockwise success %"]
    mirrored = table.loc[("mirrored", "clamped to 1"), "anticlockwise success %"]
    assert original > 60 and mirrored > 60 and abs(original - mirrored) < 25, table
    assert table.loc[("mirrored", "clamped to 1"), "clockwise success %"] < 10


def test_the_sc_weight_sweep_covers_the_grid_and_sc_weights_matter(champion):
    from acoustic_duet.diagnosis import sc_weight_sweep

    genes = champion.best_genotype()
    t = sc_weight_sweep(genes, champion.config, steps=3, evaluations=2)
    assert len(t) == 16
    assert sorted(set(t["gene 14 (Sc to left wheel)"])) == sorted([0.0, 0.5, 1.0, genes[14]])
    assert sorted(set(t["gene 15 (Sc to right wheel)"])) == sorted([0.0, 0.5, 1.0, genes[15]])
    own = t[(t["gene 14 (Sc to left wheel)"] == genes[14]) & (t["gene 15 (Sc to right wheel)"] == genes[15])]
    # g6 pushes clockwise holding Sc = 1, so how Sc drives the wheels decides whether it still can
    assert own["clockwise success %"].iloc[0] > 50 and t["clockwise success %"].min() < 20
    with pytest.raises(ValueError, match="steps"):
        sc_weight_sweep(champion.best_genotype(), champion.config, steps=1)


PHASE2_SCREEN = CHAMPIONS.parent / "screens" / "oracle-phase2" / "champions"


def test_door_work_finds_the_failing_rotation_worked_open_from_next_to_the_pivot():
    from acoustic_duet.diagnosis import door_work

    # seed 4's champion of the phase-2 oracle screen opens anticlockwise; clockwise, it only
    # nudges the door from a couple of centimetres off the pivot
    run = ad.load_run(PHASE2_SCREEN, 3)
    t = door_work(run.best_genotype(), run.config, sequences=2).set_index("rotation")
    assert t.loc["anticlockwise", "success %"] > 90 and t.loc["clockwise", "success %"] == 0
    assert t.loc["clockwise", "failed trials with the door moved %"] > 50
    assert t.loc["clockwise", "median lever while turning (cm)"] < 4 < t.loc["anticlockwise", "median lever while turning (cm)"]
    assert 0 < t.loc["clockwise", "largest opening in failed trials (deg)"] < 45
    # it opens the door reversing into it, and nudges it the other way driving forwards
    assert t.loc["anticlockwise", "forwards while turning %"] < 10 < 90 < t.loc["clockwise", "forwards while turning %"]


def test_two_way_search_moves_only_mm_and_reports_each_iteration():
    pytest.importorskip("cma")
    from acoustic_duet.diagnosis import two_way_search

    run = ad.load_run(PHASE2_SCREEN, 3)
    genes = run.best_genotype()
    history, best = two_way_search(genes, run.config, iterations=2, population=4, keys=1, threads=1)
    assert list(history.iteration) == [0, 1]
    assert np.array_equal(best[18:], genes[18:]) and best.shape == genes.shape
    assert ((0 <= history["anticlockwise success %"]) & (history["anticlockwise success %"] <= 100)).all()
    assert (history.objective <= 1.5).all() and (history.objective >= 0).all()


def test_the_zone_and_the_door_look_alike_only_with_the_lights_at_the_end_walls():
    from acoustic_duet.diagnosis import zone_door_twins

    assert zone_door_twins("paper") < 0.05
    assert zone_door_twins("physical") > 0.5
    assert zone_door_twins({"arena": {"side_light_y": 40.0}}) > 0.5


def test_sc_timing_tells_a_late_switch_from_a_categorisation_ready_at_the_door():
    from acoustic_duet.diagnosis import SC_WINDOWS, sc_timing

    screens = CHAMPIONS.parent / "screens"
    # g1 of lights-inside-sc-trial-end reaches the door with the wrong Sc in E10 and E01 and
    # turns it some ten seconds later; the oracle's Sc is right throughout
    late = ad.load_run(CHAMPIONS.parent / "lights-inside-sc-trial-end" / "champions", 0)
    t = sc_timing(late.best_genotype(), late.config).set_index("environment")
    assert list(t.columns) == [label for label, _, _ in SC_WINDOWS]
    for env in ("E10", "E01"):
        assert t.loc[env, "first 2 s of phase 2"] < 0.05 < 0.9 < t.loc[env, "after 10 s of phase 2"]
    oracle = ad.load_run(screens / "oracle-lights-inside-whole-trial" / "champions", 0)
    t = sc_timing(oracle.best_genotype(), oracle.config)
    assert (t.drop(columns="environment").fillna(1.0).to_numpy() == 1.0).all()


def test_with_and_without_oracle_tells_a_constant_sc_from_a_missing_push():
    from acoustic_duet.diagnosis import with_and_without_oracle

    # g6 of lights-inside-sc-unbroken holds Sc = 1 and pushes clockwise with it: the oracle's
    # Sc = 0 in E00 and E11 takes that push away, and gives it no anticlockwise one in exchange
    store = CHAMPIONS.parent / "lights-inside-sc-unbroken" / "champions"
    generation = ad.RunStore.open(store).best_genotype(5)[0]
    row = with_and_without_oracle(store, 5, [None], repetitions=1).iloc[0]
    assert row["generation"] == generation and row["F"] > 2
    assert row["own E00"] > 90 and row["own E11"] > 90 and row["oracle E00"] < 10
    assert row["own E10"] < 5 and row["oracle E10"] < 5
    # it holds Sc = 1: right through E10 and E01, never in E00 and E11
    assert row["own Sc E10"] > 95 and row["own Sc E00"] < 5
    # g4 of the same study opens the door anticlockwise more often when the oracle's Sc = 1
    # reaches it in phase 1 too (whole trial) than from phase 2 on; its own columns do not move
    whole, later = (with_and_without_oracle(store, 3, [None], repetitions=1, oracle=o).iloc[0]
                    for o in ("oracle", "oracle_phase2"))
    own = [c for c in whole.index if c.startswith("own")]
    assert (whole[own] == later[own]).all() and whole["oracle E10"] > later["oracle E10"] + 10


def test_mc_reach_keeps_mm_and_replaces_mc():
    from acoustic_duet.diagnosis import mc_reach

    # g6 of lights-inside-sc-unbroken pushes clockwise with the Sc = 1 its MC holds: a fresh MC
    # takes that away more often than a mutated copy of its own does
    champion = ad.load_run(CHAMPIONS.parent / "lights-inside-sc-unbroken" / "champions", 5)
    fresh = mc_reach(champion.best_genotype(), champion.config, samples=24, mode="random", generations=1)
    mutants = mc_reach(champion.best_genotype(), champion.config, samples=24, mode="mutant", generations=1)
    assert list(fresh.columns) == ["F", "clockwise", "anticlockwise"] and len(fresh) == 24
    assert mutants.clockwise.mean() > fresh.clockwise.mean() + 0.2
    assert (fresh.anticlockwise < 0.5).all()
    with pytest.raises(ValueError, match="mode"):
        mc_reach(champion.best_genotype(), champion.config, mode="all")


def test_the_hand_built_mc_sets_sc_by_the_sound_as_designed():
    from acoustic_duet.diagnosis import OWN_VOICE_MC, mc_genes
    from acoustic_duet.post import trace_sequence

    # an MM that finds its zone whatever Sc is: the whole-trial oracle screen's first champion
    champion = ad.load_run(CHAMPIONS.parent / "screens" / "oracle-lights-inside-whole-trial" / "champions", 0)
    config = champion.config.with_updates({"controller": {"sc_source": "network"}})
    genes = champion.best_genotype().copy()
    genes[18:] = mc_genes(*OWN_VOICE_MC, config=config)
    frame, _, _ = trace_sequence(genes, config, seed=1, order=["E00", "E10", "E01", "E11"], index=0)
    expected = {"E00": 0, "E10": 1, "E01": 1, "E11": 1}
    checked = 0
    for (_, env), trial in frame.groupby(["trial", "environment"], sort=False):
        phase_two = trial[trial.phase == 2]
        if len(phase_two):
            first = phase_two.iloc[0]
            assert int(first.r0_sc) == int(first.r1_sc) == expected[env], env
            checked += 1
        on_black = trial[[f"r{r}_FS" for r in (0, 1)]].to_numpy() == 1.0
        speaking = trial[[f"r{r}_speaker" for r in (0, 1)]].to_numpy().astype(bool)
        assert (speaking[1:] == on_black[:-1]).all(), env  # the speaker follows the floor one cycle late
    assert checked >= 3
    with pytest.raises(ValueError, match="beta_1"):
        mc_genes(13.0, {1: dict(beta=-9.0)})


def test_mc_features_reads_what_fresh_mcs_do_in_phase_one():
    from acoustic_duet.diagnosis import mc_features

    champion = ad.load_run(CHAMPIONS.parent / "screens" / "oracle-lights-inside-whole-trial" / "champions", 0)
    t = mc_features(champion.best_genotype(), champion.config, samples=6)
    assert list(t.columns) == ["speaker on black", "speaker on grey", "Sc = 1 hearing", "Sc = 1 silent"]
    assert len(t) == 6 and t["speaker on black"].notna().sum() >= 3
    values = t.to_numpy()
    assert ((values[~np.isnan(values)] >= 0) & (values[~np.isnan(values)] <= 1)).all()
    # the draws differ: fresh MCs do not all sound alike
    assert t["speaker on black"].nunique() > 1


def test_zone_overlap_is_part_of_phase_one():
    from acoustic_duet.diagnosis import zone_overlap

    champion = ad.load_run(CHAMPIONS.parent / "sc-trial-end" / "champions", 8)
    t = zone_overlap(champion.best_genotype(), champion.config, orders=2)
    assert len(t) >= 4 and set(t.environment) <= set(ad.ENVIRONMENTS)
    assert (t["both on zones (s)"] <= t["phase 1 (s)"]).all()
    # phase 1 ends once both robots have stood 6 s on their zones, the later of them at the end
    assert (t["both on zones (s)"] > 0).all() and t["phase 1 (s)"].min() >= 6


def test_success_by_start_tells_the_trials_after_a_success_from_placed_ones():
    from acoustic_duet.diagnosis import success_by_start

    # g2 of the MM-only screen under lights-inside-fs-speaker-16: F = 3.4 on 16 trials, yet it
    # opens the door anticlockwise almost only when a success has just left the robots at
    # their next zone
    run = ad.load_run(CHAMPIONS.parent / "screens" / "oracle-fs-speaker-16" / "champions", 1)
    t = success_by_start(run.best_genotype(), run.config, evaluations=16, traces=4)
    assert list(t.index) == ["after a success", "placed"]
    assert t["share of trials"].sum() == pytest.approx(1.0)
    assert t.loc["after a success", "anticlockwise success"] > 0.8 > 0.2 > t.loc["placed", "anticlockwise success"]
    assert t.loc["after a success", "phase 1 median (cycles)"] < t.loc["placed", "phase 1 median (cycles)"]
    replaced = run.config.with_overrides(["trial.after_success=replace"])
    t = success_by_start(run.best_genotype(), replaced, evaluations=16, traces=4)
    assert list(t.index) == ["placed"]
    # a group that succeeds everywhere (g7 of the preset at generation 1740): run per round,
    # a quarter of its trials start a sequence, from a placement
    with ad.RunStore.open(CHAMPIONS.parent / "lights-inside-fs-speaker-16" / "champions") as store:
        genes, config = store.best_genotype(6, 1740)[3], store.run(6).config
    for sequences, placed in (("one", 1 / 16), ("per_round", 1 / 4)):
        t = success_by_start(genes, config.with_overrides([f"evaluation.sequences={sequences}"]), evaluations=16,
                             traces=2)
        assert t.loc["placed", "share of trials"] == pytest.approx(placed, abs=0.02), sequences
    with pytest.raises(ValueError, match="evaluations = 0"):
        success_by_start(run.best_genotype(), run.config, evaluations=0)


def test_post_evaluation_by_start_splits_the_paper_post_evaluation_by_how_each_trial_starts():
    from acoustic_duet.diagnosis import POST_STARTS, post_evaluation_by_start
    from acoustic_duet.post import post_evaluate, summarise

    run = ad.load_run(CHAMPIONS.parent / "screens" / "oracle-fs-speaker-16" / "champions", 1)
    t = post_evaluation_by_start(run.best_genotype(), run.config, repetitions=2)
    assert list(t.index) == ["all", *POST_STARTS]
    assert t.loc["all", "trials"] == 24 * 2 * 4 == t.trials.iloc[1:].sum()
    assert t.loc["first of a sequence", "trials"] == 24 * 2
    whole = summarise(post_evaluate(run.best_genotype(), run.config, repetitions=2))
    for e in ad.ENVIRONMENTS:
        assert t.loc["all", f"{e} %"] == pytest.approx(whole.loc[e, "success %"])
    weighted = (t.trials.iloc[1:] * t["success %"].iloc[1:]).sum() / t.loc["all", "trials"]
    assert weighted == pytest.approx(t.loc["all", "success %"])
    # g2 opens the door anticlockwise almost only after a success has left the robots at a zone
    assert t.loc["after a success", "success %"] > t.loc["first of a sequence", "success %"] + 20


def test_first_trials_by_arrival_times_the_two_robots_reaching_the_bar():
    from acoustic_duet.diagnosis import first_trials_by_arrival, success_by_arrival_lag

    run = ad.load_run(CHAMPIONS.parent / "lights-inside-fs-speaker-16-rounds" / "champions", 4)
    oracle = ad.Config.coerce(run.config).with_overrides(['controller.sc_source="oracle"'])
    trials = first_trials_by_arrival(run.best_genotype(), oracle, sequences=30)
    assert (trials.groupby("environment").size() == 30).all()
    assert (trials.phase1_gap.dropna() >= 0).all() and (trials.arrival_lag.dropna() >= 0).all()
    table = success_by_arrival_lag(trials)
    assert table.trials.sum() == trials.arrival_lag.notna().sum()
    # with the right Sc throughout, g5 of the four-rounds study loses its clockwise first trials
    # only when one robot reaches the bar well before the other
    assert table.loc[("clockwise", "0-5"), "success"] > table.loc[("clockwise", ">10"), "success"] + 0.3
    assert table.xs("anticlockwise").success.min() > 0.9
    with pytest.raises(ValueError, match="sequences = 0"):
        first_trials_by_arrival(run.best_genotype(), oracle, sequences=0)
