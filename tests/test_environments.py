"""The task as an environment: the PettingZoo env against PettingZoo's own tests, the reference
policy through it, returns against the core's scoring, the vector env against separate
episodes, and bad input."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

import acoustic_duet as ad
from acoustic_duet import _core
from acoustic_duet.environments import AGENTS, EPISODE_GENERATION
from acoustic_duet.pettingzoo import env as aec_env
from acoustic_duet.pettingzoo import parallel_env, raw_env
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test


def play(env, policy, seed=None):
    """One episode of ``policy`` (a callable on the observations); returns the rewards of robot
    0 at each step and the infos of the last."""
    obs, infos = env.reset(seed=seed)
    rewards = []
    while env.agents:
        obs, rew, term, trunc, infos = env.step(policy(obs))
        assert rew["robot_0"] == rew["robot_1"], "one team reward"
        rewards.append(rew["robot_0"])
    return rewards, infos["robot_0"]


def test_parallel_api_test_passes():
    parallel_api_test(parallel_env(), num_cycles=1000)
    parallel_api_test(parallel_env(environment=["E10", "E00"], config={"trial": {"max_cycles": 120}}),
                      num_cycles=400)


def test_parallel_seed_test_passes():
    parallel_seed_test(lambda: parallel_env())
    parallel_seed_test(lambda: parallel_env(environment="E11", trials=2))


# a robot facing away from every light with nothing within IR range reads all zeros
@pytest.mark.filterwarnings("ignore:Observation numpy array is all zeros")
def test_aec_env_passes_the_aec_api_test():
    api_test(aec_env(environment="E01"), num_cycles=300)
    aec = raw_env()
    aec.reset(seed=3)
    assert aec.agents == list(AGENTS)


@pytest.mark.parametrize("environment", ad.ENVIRONMENTS)
def test_the_scripted_policy_solves_each_environment(environment):
    env = parallel_env(environment=environment)
    successes = 0
    for k in range(100):
        policy = ad.ScriptedPolicy()
        rewards, info = play(env, policy, seed=8086 if k == 0 else None)
        successes += info["outcome"] == "success"
        assert info["environment"] == environment
    assert env.key == (8086, 99)
    assert successes >= 95, f"{environment}: {successes} of 100"


def test_an_episode_return_is_the_score_the_core_gives_the_same_trials():
    orders = [["E10", "E11", "E01", "E00"], ["E00"], ["E11", "E11"]]
    for order in orders:
        env = parallel_env(environment=order)
        for k in range(4):
            policy = ad.ScriptedPolicy()
            rewards, _ = play(env, policy, seed=31 if k == 0 else None)
            seed, index = env.key
            core = _core.scripted_evaluation(order, seed, EPISODE_GENERATION, index)
            assert sum(rewards) == pytest.approx(float(core["F"].sum()), abs=1e-9)
            ends = [r for r in rewards if r != 0.0]
            assert len(ends) <= len(order)
            np.testing.assert_allclose(sorted(ends), sorted(f for f in core["F"] if f != 0.0), atol=1e-9)
    # random environments: the core scores the environment each episode drew
    env = parallel_env()
    for k in range(12):
        rewards, info = play(env, ad.ScriptedPolicy(), seed=5 if k == 0 else None)
        core = _core.scripted_evaluation([info["environment"]], 5, EPISODE_GENERATION, k)
        assert sum(rewards) == pytest.approx(float(core["F"][0]), abs=1e-9)
        assert rewards[-1] == sum(rewards) and 0.0 < rewards[-1] <= 3.4


def test_sc_enters_only_the_reward():
    """The same episode with Sc wrong all along: the same trajectory, less reward."""

    def lying(policy):
        def act(obs):
            actions = policy(obs)
            return {a: np.array([*v[:3], 1.0 - v[3]]) for a, v in actions.items()}
        return act

    env = parallel_env(environment="E01")
    trajectories, returns = [], []
    for make in (lambda p: p, lying):
        obs, _ = env.reset(seed=12)
        policy = make(ad.ScriptedPolicy())
        seen, total = [obs["robot_0"].copy()], 0.0
        while env.agents:
            obs, rew, *_ = env.step(policy(obs))
            seen.append(obs["robot_0"].copy())
            total += rew["robot_0"]
        trajectories.append(np.array(seen))
        returns.append(total)
    np.testing.assert_array_equal(trajectories[0], trajectories[1])
    # c_i counts the cycles of phase 2 with Sc right, and the cycles after a success as right
    assert returns[0] == pytest.approx(3.4) and 2.4 < returns[1] < 3.3, returns


def test_reset_is_deterministic_and_the_next_episode_is_another():
    env = parallel_env()
    first, info = env.reset(seed=77)
    again, info_again = parallel_env().reset(seed=77)
    np.testing.assert_array_equal(first["robot_0"], again["robot_0"])
    assert info == info_again
    nxt, _ = env.reset()
    assert env.key == (77, 1)
    assert not np.array_equal(first["robot_1"], nxt["robot_1"])
    assert parallel_env().observation_space("robot_0").contains(first["robot_0"])


def test_random_environments_cover_all_four():
    env = parallel_env()
    seen = set()
    for k in range(40):
        _, infos = env.reset(seed=2 if k == 0 else None)
        seen.add(infos["robot_0"]["environment"])
    assert seen == set(ad.ENVIRONMENTS)


def test_trials_run_in_a_row_and_the_episode_ends_after_the_last():
    env = parallel_env(environment="E00", trials=3, config={"trial": {"max_cycles": 30}})
    env.reset(seed=1)
    still = {a: np.zeros(4) for a in AGENTS}
    steps, trials = 0, []
    while env.agents:
        _, rew, term, trunc, infos = env.step(still)
        steps += 1
        if infos["robot_0"]["outcome"] is not None:
            trials.append(infos["robot_0"]["trial"])
    assert trials == [0, 1, 2] and steps == 90
    assert trunc == {a: True for a in AGENTS} and term == {a: False for a in AGENTS}
    with pytest.raises(ValueError, match="reset"):
        env.step(still)


def test_state_and_render():
    env = parallel_env(environment="E10", render_mode="rgb_array")
    obs, _ = env.reset(seed=4)
    policy = ad.ScriptedPolicy()
    for _ in range(30):
        obs, *_ = env.step(policy(obs))
    state = env.state()
    assert state.shape == env.state_space.shape and env.state_space.contains(state)
    assert state[10:12].tolist() == [1.0, 0.5], "E10: black near L1, grey near L2"
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (660, 320, 3)
    colours = {tuple(c) for c in frame.reshape(-1, 3)[::7]}
    assert len(colours) > 10, "an arena, not a blank canvas"
    with pytest.warns(UserWarning, match="render_mode"):
        assert parallel_env().render() is None


def random_actions(rng, n):
    a = rng.uniform(size=(n, 2, 4))
    a[..., :2] = rng.uniform(-6.5, 6.5, size=(n, 2, 2))
    return a


@pytest.mark.parametrize("mode", ["same_step", "next_step"])
def test_vector_env_plays_world_by_world_the_episodes_of_separate_envs(mode):
    n, seed = 5, 40
    config = {"trial": {"max_cycles": 50}}
    vec = ad.VectorEnv(n, trials=2, config=config, autoreset_mode=mode, threads=2)
    alone = [parallel_env(trials=2, config=config) for _ in range(n)]
    obs, infos = vec.reset(seed=seed)
    for i, env in enumerate(alone):
        o, inf = env.reset(seed=seed + i)
        np.testing.assert_array_equal(obs[i], np.stack([o[a] for a in AGENTS]))
        assert ad.ENVIRONMENTS[infos["environment"][i]] == inf["robot_0"]["environment"]
    rng = np.random.default_rng(0)
    pending = [False] * n
    ended = 0
    for t in range(260):
        actions = random_actions(rng, n)
        obs, rew, term, trunc, infos = vec.step(actions)
        for i, env in enumerate(alone):
            if pending[i]:  # next_step: this step starts the next episode
                o, _ = env.reset()
                pending[i] = False
                np.testing.assert_array_equal(obs[i], np.stack([o[a] for a in AGENTS]))
                assert (rew[i], term[i], trunc[i]) == (0.0, False, False)
                continue
            o, r, te, tr, inf = env.step({a: actions[i, k] for k, a in enumerate(AGENTS)})
            last = np.stack([o[a] for a in AGENTS])
            assert rew[i] == r["robot_0"] and term[i] == te["robot_0"] and trunc[i] == tr["robot_0"]
            if not (te["robot_0"] or tr["robot_0"]):
                np.testing.assert_array_equal(obs[i], last)
                assert infos["cycle"][i] == inf["robot_0"]["cycle"]
                assert infos["door_angle"][i] == inf["robot_0"]["door_angle"]
                continue
            ended += 1
            if mode == "next_step":
                np.testing.assert_array_equal(obs[i], last)
                pending[i] = True
            else:
                assert infos["_final_obs"][i] and infos["_final_info"][i]
                np.testing.assert_array_equal(infos["final_obs"][i], last)
                final = infos["final_info"]
                assert ad.OUTCOMES[final["outcome"][i]] == inf["robot_0"]["outcome"]
                o, _ = env.reset()
                np.testing.assert_array_equal(obs[i], np.stack([o[a] for a in AGENTS]))
                assert infos["outcome"][i] == -1 and infos["cycle"][i] == 0
        if mode == "same_step" and (term | trunc).any():
            assert infos["_final_obs"].sum() == (term | trunc).sum()
        else:
            assert "final_obs" not in infos and "final_info" not in infos
        assert [k for k in vec.keys()] == [env.key for env in alone]
    assert ended >= 10, ended


def test_vector_env_returns_are_the_episodes_scores():
    """Same-step infos carry each ended episode's return: the sum of its trials' F."""
    vec = ad.VectorEnv(8, environment="E10", trials=2, config={"trial": {"max_cycles": 40}})
    vec.reset(seed=3)
    totals = np.zeros(8)
    returns = []
    forward = np.zeros((8, 2, 4))
    forward[..., :2] = 3.0
    for _ in range(200):
        _, rew, term, trunc, infos = vec.step(forward)
        totals += rew
        done = term | trunc
        if done.any():
            np.testing.assert_allclose(infos["final_info"]["return"][done], totals[done])
            returns.extend(totals[done])
            totals[done] = 0.0
    assert len(returns) >= 8 and all(0.0 <= r <= 6.8 for r in returns) and max(returns) > 0.0


def test_vector_env_speaks_gymnasium():
    gymnasium = pytest.importorskip("gymnasium")
    from gymnasium.vector import AutoresetMode

    vec = ad.VectorEnv(3, autoreset_mode=AutoresetMode.NEXT_STEP)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert vec.observation_space.shape == (3, 2, 9) and vec.action_space.shape == (3, 2, 4)
    obs, infos = vec.reset(seed=[5, 6, 7])
    assert vec.observation_space.contains(obs)
    assert vec.keys() == [(5, 0), (6, 0), (7, 0)]
    assert "final_obs" not in infos
    obs, *_ = vec.step(vec.action_space.sample())
    assert isinstance(vec.single_action_space, gymnasium.spaces.Box)
    vec.reset()
    assert vec.keys() == [(5, 1), (6, 1), (7, 1)]


def one_line_error(call, *words):
    with pytest.raises(ValueError) as err:
        call()
    message = str(err.value)
    assert "\n" not in message, message
    for w in words:
        assert w in message, message


def test_bad_input_is_a_one_line_value_error():
    env = parallel_env()
    env.reset(seed=0)
    good = {a: np.zeros(4) for a in AGENTS}
    one_line_error(lambda: env.step({**good, "robot_1": np.zeros(3)}), "robot_1", "(3,)")
    one_line_error(lambda: env.step({**good, "robot_0": [0, math.nan, 0, 0]}), "robot_0", "nan")
    one_line_error(lambda: env.step({**good, "robot_0": ["a", 0, 0, 0]}), "robot_0")
    one_line_error(lambda: env.step({"robot_0": np.zeros(4)}), "robot_1")
    one_line_error(lambda: env.step({**good, "robot_7": np.zeros(4)}), "robot_7")
    one_line_error(lambda: env.step(np.zeros((2, 4))), "actions")
    one_line_error(lambda: parallel_env(environment="E12"), "E12")
    one_line_error(lambda: parallel_env(environment=[]), "environment")
    one_line_error(lambda: parallel_env(environment=["E10", "E01"], trials=3), "trials")
    one_line_error(lambda: parallel_env(trials=0), "trials")
    one_line_error(lambda: parallel_env(render_mode="human"), "render_mode")
    one_line_error(lambda: parallel_env(config={"trial": {"max_cycles": -1}}), "max_cycles")
    for seed in (-1, 2**64, 1.5, "7", True):
        one_line_error(lambda: env.reset(seed=seed), "seed")
    one_line_error(lambda: env.observation_space("robot_2"), "robot_2")
    one_line_error(lambda: ad.ScriptedPolicy()(np.zeros((2, 8))), "(2, 8)")
    one_line_error(lambda: ad.ScriptedPolicy()({"robot_0": np.zeros(9)}), "robot_1")

    vec = ad.VectorEnv(4)
    one_line_error(lambda: vec.step(np.zeros((4, 2, 4))), "reset")
    vec.reset(seed=1)
    one_line_error(lambda: vec.step(np.zeros((3, 2, 4))), "(3, 2, 4)", "(4, 2, 4)")
    bad = np.zeros((4, 2, 4))
    bad[2, 1, 3] = math.nan
    one_line_error(lambda: vec.step(bad), "actions[2, 1, 3]", "NaN")
    bad[2, 1, 3] = math.inf
    one_line_error(lambda: vec.step(bad[:, :, :]), "actions[2, 1, 3]", "inf")
    one_line_error(lambda: vec.step("fast"), "actions")
    one_line_error(lambda: vec.reset(seed=[1, 2]), "seed", "4")
    one_line_error(lambda: vec.reset(seed=[1, 2, -3, 4]), "seed[2]")
    one_line_error(lambda: vec.reset(seed=2**64 - 2), "seed")
    one_line_error(lambda: vec.state(4), "world")
    one_line_error(lambda: ad.VectorEnv(0), "num_envs")
    one_line_error(lambda: ad.VectorEnv(2, autoreset_mode="later"), "autoreset_mode")
    one_line_error(lambda: ad.VectorEnv(2, environment="E2"), "E2")
    one_line_error(lambda: ad.VectorEnv(2, threads=-1), "threads")
    # a non-contiguous or float32 array is fine
    obs, *_ = vec.step(np.zeros((4, 2, 8), dtype=np.float32)[:, :, ::2])
    assert obs.shape == (4, 2, 9)


EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "scripted_policy.py"


def test_the_example_prints_success_per_environment():
    out = subprocess.run([sys.executable, str(EXAMPLE), "--episodes", "3", "--seed", "4"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [line.split() for line in out.splitlines()[1:]]
    assert [r[0] for r in rows] == list(ad.ENVIRONMENTS)
    assert all(r[1].endswith("%") for r in rows)


def test_the_example_type_checks_strictly():
    pytest.importorskip("mypy")
    proc = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", str(EXAMPLE)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_bench_env_reports_each_size_against_the_simulation_loop(duet):
    proc = duet("bench-env", "--sizes", "1,8", "--seconds", "0.1", "--repeats", "1", "--json", check=True)
    r = json.loads(proc.stdout)
    assert set(r["vector_env"]) == {"1", "8"}
    assert r["robot_steps_per_second_simulation_loop"] > 0
    for v in r["vector_env"].values():
        assert v["times_simulation_loop"] == pytest.approx(
            v["robot_steps_per_second"] / r["robot_steps_per_second_simulation_loop"])
    bad = duet("bench-env", "--sizes", "0")
    assert bad.returncode != 0 and "--sizes" in bad.stderr and "Traceback" not in bad.stderr


def test_the_native_module_stub_matches_the_module():
    pytest.importorskip("mypy")
    proc = subprocess.run([sys.executable, "-m", "mypy.stubtest", "acoustic_duet._core"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
