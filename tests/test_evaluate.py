import numpy as np
import pytest

import acoustic_duet as ad

TINY = {"ga": {"population": 8, "parents": 6, "elite": 2}, "evaluation": {"trials_per_environment": 1}}


def genotypes(n, seed=0):
    return np.random.default_rng(seed).uniform(size=(n, ad.GENOTYPE_LENGTH))


def test_genotype_length_and_decode_ranges():
    assert ad.GENOTYPE_LENGTH == 67
    lo, hi = ad.decode(np.zeros(67)), ad.decode(np.ones(67))
    assert lo["mm_weights"].shape == (8, 2) and lo["mc_weights"].shape == (6, 6)
    assert lo["mm_weights"].min() == -10 and hi["mc_weights"].max() == 10
    assert lo["mm_bias"].shape == (8,) and (lo["mm_bias"] == -5).all() and (hi["mm_bias"] == 5).all()
    assert (lo["mm_gain"] == 1).all() and (hi["mm_gain"] == 13).all(), "one gain shared by the inputs"
    assert (lo["mc_gain"], hi["mc_gain"]) == (1, 13)
    assert np.allclose(lo["mc_tau"], 0.1) and np.allclose(hi["mc_tau"], 100)
    mid = ad.decode(np.full(67, 0.5))
    assert np.allclose(mid["mc_weights"], 0) and np.allclose(mid["mc_tau"], 10 ** 0.5)


def test_evaluate_returns_fitness_and_one_row_per_trial():
    g = genotypes(5)
    result = ad.evaluate(g, seed=3, generation=2)
    assert result.fitness.shape == (5,) and result.fitness.dtype == np.float64
    t = result.trials
    assert len(t) == 5 * 8
    assert list(t.columns) == ["genotype", "trial", "environment", "outcome", "cycles",
                               "a0", "b0", "c0", "a1", "b1", "c1", "F"]
    assert set(t.environment) <= set(ad.ENVIRONMENTS)
    assert (t.groupby("genotype").environment.value_counts() == 2).all(), "two trials per environment"
    assert np.allclose(t.groupby("genotype").F.mean().to_numpy(), result.fitness)
    assert ((t.F >= 0) & (t.F <= 3.4)).all()
    order = ad.trial_order(3, 2)
    assert list(t[t.genotype == 0].environment) == order, "the generation's shared order"
    assert list(t[t.genotype == 4].environment) == order


def test_evaluate_is_the_same_on_one_and_two_threads():
    g = genotypes(6, seed=1)
    a = ad.evaluate(g, seed=1, generation=7, threads=1)
    b = ad.evaluate(g, seed=1, generation=7, threads=2)
    assert a.fitness.tobytes() == b.fitness.tobytes()
    assert a.trials.equals(b.trials)


def test_evaluate_keys_and_order_change_the_draws():
    g = genotypes(1, seed=2)
    base = ad.evaluate(g, seed=1, generation=0).fitness[0]
    assert ad.evaluate(g, seed=1, generation=0).fitness[0] == base
    fixed = ad.evaluate(g, seed=1, generation=0, order=["E00", "E11"])
    assert len(fixed.trials) == 2 and list(fixed.trials.environment) == ["E00", "E11"]
    shifted = ad.evaluate(g, seed=1, generation=0, indices=[5]).trials
    assert not shifted.equals(ad.evaluate(g, seed=1, generation=0).trials)


@pytest.mark.parametrize("bad, fragment", [
    (np.zeros((3, 66)), r"shape \(3, 66\)"),
    (np.zeros((2, 3, 67)), "shape"),
    (np.full((1, 67), np.nan), "NaN"),
    (np.full((1, 67), 1.5), "outside"),
    ("abc", "genotypes"),
])
def test_evaluate_rejects_bad_genotypes(bad, fragment):
    with pytest.raises(ValueError, match=fragment):
        ad.evaluate(bad)


def test_evaluate_rejects_bad_arguments():
    g = genotypes(1)
    with pytest.raises(ValueError, match="order"):
        ad.evaluate(g, order=["E10", "E22"])
    with pytest.raises(ValueError, match="seed"):
        ad.evaluate(g, seed=-1)
    with pytest.raises(ValueError, match="threads"):
        ad.evaluate(g, threads=-2)
    with pytest.raises(ValueError, match="genotype"):
        ad.decode(np.zeros(12))


@pytest.mark.parametrize("overrides, fragment", [
    (["ga.population=3"], "ga.population"),
    (["ga.elite=80"], "ga.elite"),
    (["ga.crossover_probability=1.5"], "ga.crossover_probability"),
    (["ga.mutation_probability=-0.1"], "ga.mutation_probability"),
    (["trial.dt=0"], "trial.dt"),
    (["fitness.phase2_shaping=\"wiggle\""], "fitness.phase2_shaping"),
    (["ga.population=\"many\""], "ga.population"),
    (["fitness.categorisation_unbroken_share=1.5"], "fitness.categorisation_unbroken_share"),
])
def test_impossible_ga_and_fitness_settings_name_their_field(overrides, fragment):
    with pytest.raises(ad.ConfigError, match=fragment):
        ad.Config().with_overrides(overrides)


def test_the_unbroken_share_blends_the_two_readings_of_c_trial_by_trial():
    from acoustic_duet.bench import bench_population

    g = bench_population()[:16]
    def components(fitness):
        return ad.evaluate(g, ad.Config({"fitness": fitness}), seed=2, generation=7).trials[["c0", "c1"]].to_numpy()
    span, unbroken = components({}), components({"categorisation_span": "unbroken"})
    blended = components({"categorisation_unbroken_share": 0.25})
    assert (span != unbroken).any(), "some Sc turned right late, or went wrong after being right"
    assert np.allclose(blended, 0.75 * span + 0.25 * unbroken, rtol=0, atol=1e-12)
    assert (components({"categorisation_unbroken_share": 0.0}) == span).all()


def test_every_shaping_variant_runs():
    g = genotypes(2, seed=4)
    for shaping in ("push_point", "door", "goal_distance"):
        c = ad.Config({"fitness": {"phase2_shaping": shaping}})
        assert ad.evaluate(g, c).fitness.shape == (2,)


def test_per_input_mm_is_the_shared_form_when_every_input_has_input_1s_bias_and_gain():
    oracle = ad.Config.preset("lights-inside-fs-speaker-16").with_overrides(["controller.sc_source=oracle_phase2"])
    per_input = oracle.with_overrides(["controller.mm_form=per_input"])
    g = genotypes(4, seed=5)
    g[1, 18:32] = np.tile(g[1, 16:18], 7)
    g[3, 18:32] = np.tile(g[3, 16:18], 7)
    shared = ad.evaluate(g, config=oracle, seed=2, generation=1)
    own = ad.evaluate(g, config=per_input, seed=2, generation=1)
    assert shared.trials[shared.trials.genotype.isin([1, 3])].equals(own.trials[own.trials.genotype.isin([1, 3])])
    assert not shared.trials[shared.trials.genotype.isin([0, 2])].equals(own.trials[own.trials.genotype.isin([0, 2])])
    assert (ad.decode(g[0], config=per_input)["mm_gain"] != ad.decode(g[0], config=oracle)["mm_gain"]).any()


def test_per_round_evaluations_restart_every_four_trials():
    rounds = ad.Config.preset("lights-inside-fs-speaker-16-rounds")
    one = rounds.with_overrides(["evaluation.sequences=one"])
    order = ad.trial_order(5, 3, rounds)
    assert len(order) == 16
    assert all(sorted(order[k:k + 4]) == sorted(ad.ENVIRONMENTS) for k in range(0, 16, 4)), order
    g = genotypes(6, seed=4)
    a = ad.evaluate(g, rounds, seed=5, generation=3).trials
    b = ad.evaluate(g, one, seed=5, generation=3, order=order).trials
    assert list(a.environment[a.genotype == 0]) == order
    first = (a.trial < 4).to_numpy()
    assert a[first].reset_index(drop=True).equals(b[first].reset_index(drop=True)), "the first round alike"
    assert not a[~first].reset_index(drop=True).equals(b[~first].reset_index(drop=True))
    assert np.allclose(a.groupby("genotype").F.mean(), ad.evaluate(g, rounds, seed=5, generation=3).fitness)
