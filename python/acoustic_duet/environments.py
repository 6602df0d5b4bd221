"""The task as an environment for learning agents: many worlds stepped in one call
(:class:`VectorEnv`), the reference controller as a policy (:class:`ScriptedPolicy`) and what
they share with the PettingZoo environment (:mod:`acoustic_duet.pettingzoo`).

An episode is one trial, or ``trials`` trials in a row with the placement rules of an
evaluation. Every cycle runs as in an evaluation, and the reward is the trial's score F at the
step the trial ends (0 before), so an episode's return is what evolution scores for the same
behaviour. Episode ``k`` after seeding with ``s`` is keyed (s, EPISODE_GENERATION, k), its trial
``t`` drawing from (s, EPISODE_GENERATION, k, t); docs/environments.md gives the details.
"""

from __future__ import annotations

import secrets
from collections.abc import Mapping, Sequence
from typing import Any, Optional, Union, overload

import numpy as np
import numpy.typing as npt

from . import _core
from .config import Config
from .simulation import ENVIRONMENTS, OUTCOMES, SENSORS

#: The two agents, robot 0 and robot 1.
AGENTS = ("robot_0", "robot_1")
#: What each entry of an agent's action is.
ACTIONS = ("left_wheel", "right_wheel", "speaker", "sc")
#: The generation number of the stream keys of every episode.
EPISODE_GENERATION: int = _core.EPISODE_GENERATION

ConfigLike = Union[Config, Mapping[str, Any], str, None]
EnvironmentLike = Union[str, Sequence[str], None]
FloatArray = npt.NDArray[np.float64]

__all__ = ["ACTIONS", "AGENTS", "ENVIRONMENTS", "EPISODE_GENERATION", "OUTCOMES", "SENSORS",
           "ScriptedPolicy", "VectorEnv"]


def brief(value: Any) -> str:
    """``repr(value)`` on one line and not too long, for error messages."""
    text = " ".join(repr(value).split())
    return text if len(text) <= 80 else text[:77] + "..."


def check_seed(seed: Any, name: str = "seed") -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"{name} = {brief(seed)}: expected an integer in [0, 2**64)")
    return int(seed)


def plan_of(environment: EnvironmentLike, trials: Optional[int]) -> tuple[Optional[list[str]], int]:
    """The trials' environments (``None``: drawn at random) and their number."""
    if trials is not None and (isinstance(trials, bool) or not isinstance(trials, (int, np.integer)) or trials < 1):
        raise ValueError(f"trials = {brief(trials)}: expected an integer >= 1")
    if environment is None:
        return None, int(trials or 1)
    names = [environment] if isinstance(environment, str) else list(environment)
    for name in names:
        if name not in ENVIRONMENTS:
            raise ValueError(f"environment {brief(name)} is unknown; expected one of {', '.join(ENVIRONMENTS)} or None")
    if not names:
        raise ValueError("environment = []: expected at least one environment")
    if isinstance(environment, str):
        return names * int(trials or 1), int(trials or 1)
    if trials is not None and trials != len(names):
        raise ValueError(f"trials = {trials}, but environment lists {len(names)} trials: give one of the two, "
                         "or make them agree")
    return names, len(names)


def fresh_seed() -> int:
    return secrets.randbits(64)


class ScriptedPolicy:
    """The hand-written reference controller (``duet scripted``) as a policy: each robot sees
    only its own observation and keeps its own memory. Use one instance per episode, or call
    :meth:`reset` when an episode begins.

    ``policy(observations)`` takes the PettingZoo env's observations ``{agent: (9,)}`` and
    returns its actions ``{agent: (4,)}``; given an array (2, 9) it returns an array (2, 4).
    """

    def __init__(self, config: ConfigLike = None) -> None:
        self.config = Config.coerce(config)
        self._pair = _core.ScriptedPair(self.config.to_json())

    def reset(self) -> None:
        self._pair.reset()

    def act(self, observations: Any) -> FloatArray:
        """Both robots' actions (2, 4) for their observations (2, 9)."""
        try:
            obs = np.asarray(observations, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"observations = {brief(observations)}: expected numbers in an array of shape (2, 9)") from None
        if obs.shape != (2, len(SENSORS)):
            raise ValueError(f"observations has shape {obs.shape}: expected (2, 9), one row per robot")
        return self._pair.act(obs)

    @overload
    def __call__(self, observations: Mapping[str, Any]) -> dict[str, FloatArray]: ...

    @overload
    def __call__(self, observations: FloatArray) -> FloatArray: ...

    def __call__(self, observations: Any) -> Any:
        if isinstance(observations, Mapping):
            missing = [a for a in AGENTS if a not in observations]
            if missing:
                raise ValueError(f"observations has no entry for {missing[0]!r}: expected {', '.join(AGENTS)}")
            try:
                rows = [np.asarray(observations[a], dtype=np.float64) for a in AGENTS]
            except (TypeError, ValueError):
                raise ValueError(f"observations = {brief(observations)}: expected 9 numbers per agent") from None
            for a, row in zip(AGENTS, rows):
                if row.shape != (len(SENSORS),):
                    raise ValueError(f"observations[{a!r}] has shape {row.shape}: expected (9,)")
            actions = self.act(np.stack(rows))
            return {a: actions[i] for i, a in enumerate(AGENTS)}
        return self.act(observations)


def _autoreset_name(mode: Any) -> str:
    value = getattr(mode, "value", mode)  # gymnasium.vector.AutoresetMode members too
    names = {"same_step": "same_step", "SameStep": "same_step", "next_step": "next_step", "NextStep": "next_step"}
    if not isinstance(value, str) or value not in names:
        raise ValueError(f"autoreset_mode = {brief(mode)}: expected 'same_step' or 'next_step' "
                         "(or gymnasium's AutoresetMode.SAME_STEP / NEXT_STEP)")
    return names[value]


class VectorEnv:
    """``num_envs`` independent worlds stepped in one call in the Rust core, in parallel with
    the GIL released: ``reset(seed) -> (obs (N, 2, 9), infos)`` and ``step(actions (N, 2, 4))
    -> (obs, rewards (N,), terminated (N,), truncated (N,), infos)``.

    Each world plays the episodes of the PettingZoo env: ``environment``, ``trials`` and
    ``config`` mean the same. ``reset(seed=s)`` seeds world ``i`` with ``s + i`` (or with the
    i-th of a list of seeds) and starts its episode 0; a world whose episode ends starts its
    seed's next episode by itself (``autoreset_mode``, as in Gymnasium: ``"same_step"`` returns
    the new episode's first observation at once and, at a step where some episode ended, keeps
    the ended one's last observation in ``infos["final_obs"]`` (N, 2, 9) and its info, with its
    ``return``, in ``infos["final_info"]``, valid where ``infos["_final_obs"]``; ``"next_step"`` returns the last observation and starts the next
    episode at the following step, whose action is ignored). World ``i`` therefore follows,
    step for step, the episodes a ``parallel_env`` seeded with ``s + i`` plays through
    ``reset()`` after ``reset()``.

    Infos hold arrays (N,): ``outcome`` (index into ``OUTCOMES``, -1 while the trial runs),
    ``environment`` (index into ``ENVIRONMENTS``), ``phase``, ``door_angle``, ``trial``,
    ``cycle`` and ``episode`` (the index of the world's episode of its seed). ``threads``
    (0 = every core) sets the worker pool.
    """

    def __init__(self, num_envs: int, environment: EnvironmentLike = None, trials: Optional[int] = None,
                 config: ConfigLike = None, autoreset_mode: Any = "same_step", threads: int = 0) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {brief(num_envs)}: expected an integer >= 1")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
            raise ValueError(f"threads = {brief(threads)}: expected an integer >= 0 (0 = every core)")
        self.num_envs = int(num_envs)
        self.config = Config.coerce(config)
        self.environments, self.trials = plan_of(environment, trials)
        self.autoreset_mode = _autoreset_name(autoreset_mode)
        self._seeds: Optional[list[int]] = None
        self._env = _core.VectorEnv(list(range(self.num_envs)), self.config.to_json(), self.environments,
                                    self.trials, self.autoreset_mode, int(threads))
        self.max_wheel_speed = float(self.config["robot.max_wheel_speed"])
        self.metadata: dict[str, Any] = {"autoreset_mode": self._gymnasium_mode()}

    def _gymnasium_mode(self) -> Any:
        try:
            from gymnasium.vector import AutoresetMode
        except ImportError:
            return self.autoreset_mode
        return AutoresetMode.SAME_STEP if self.autoreset_mode == "same_step" else AutoresetMode.NEXT_STEP

    # spaces, as Gymnasium's vector envs name them (they need gymnasium) ---------------------
    @property
    def single_observation_space(self) -> Any:
        """Both robots' observations, Box(0, 1, (2, 9))."""
        from gymnasium import spaces

        return spaces.Box(0.0, 1.0, (2, len(SENSORS)), np.float64)

    @property
    def single_action_space(self) -> Any:
        """Both robots' actions, Box (2, 4): wheels in cm/s, speaker and Sc in [0, 1]."""
        from gymnasium import spaces

        m = self.max_wheel_speed
        low = np.tile(np.array([-m, -m, 0.0, 0.0]), (2, 1))
        return spaces.Box(low, np.tile(np.array([m, m, 1.0, 1.0]), (2, 1)), dtype=np.float64)

    @property
    def observation_space(self) -> Any:
        from gymnasium.vector.utils import batch_space

        return batch_space(self.single_observation_space, self.num_envs)

    @property
    def action_space(self) -> Any:
        from gymnasium.vector.utils import batch_space

        return batch_space(self.single_action_space, self.num_envs)

    @property
    def threads(self) -> int:
        return int(self._env.threads)

    def keys(self) -> list[tuple[int, int]]:
        """Each world's (seed, episode index): its episode's stream key is (seed,
        EPISODE_GENERATION, episode)."""
        return list(self._env.keys())

    def state(self, world: int) -> dict[str, Any]:
        """World ``world``'s poses, door angle, lights, speakers, trial and cycle."""
        if isinstance(world, bool) or not isinstance(world, (int, np.integer)) or not 0 <= world < self.num_envs:
            raise ValueError(f"world = {brief(world)}: expected an integer in [0, {self.num_envs})")
        return dict(self._env.state(int(world)))

    def reset(self, seed: Any = None, options: Optional[Mapping[str, Any]] = None) -> tuple[FloatArray, dict[str, Any]]:
        """Seeds world ``i`` with ``seed + i`` (or the i-th of ``seed``, a list of N) and starts
        its episode 0; without a seed, every world starts its seed's next episode (the first
        reset without one draws a random seed)."""
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(f"options = {brief(options)}: expected a mapping or None")
        if seed is None and self._seeds is not None:
            return self._env.reset(None)
        if seed is None:
            seed = fresh_seed() % (2**64 - self.num_envs)
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            check_seed(seed)
            if seed + self.num_envs > 2**64:
                raise ValueError(f"seed = {brief(seed)}: world i is seeded with seed + i, so seed must be below "
                                 f"2**64 - {self.num_envs}")
            seeds = [int(seed) + i for i in range(self.num_envs)]
        elif isinstance(seed, (Sequence, np.ndarray)) and not isinstance(seed, str):
            seeds = [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed has {len(seeds)} entries: expected one per world ({self.num_envs})")
        else:
            raise ValueError(f"seed = {brief(seed)}: expected an integer in [0, 2**64), a list of {self.num_envs} or None")
        self._seeds = seeds
        return self._env.reset(seeds)

    def step(self, actions: Any) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.bool_],
                                          dict[str, Any]]:
        """One cycle of every world; ``actions[i, r]`` is robot r's (left wheel, right wheel,
        speaker, Sc) in world i: wheels in cm/s (clipped to the model's range), the speaker on
        and Sc 1 from 0.5 up."""
        if self._seeds is None:
            raise ValueError("step() before reset(): call reset(seed=...) first")
        try:
            a = np.ascontiguousarray(actions, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"actions: expected numbers in an array of shape ({self.num_envs}, 2, 4)") from None
        if a.shape != (self.num_envs, 2, len(ACTIONS)):
            raise ValueError(f"actions has shape {a.shape}: expected ({self.num_envs}, 2, 4), per world and robot "
                             "left wheel, right wheel (cm/s), speaker, Sc")
        return self._env.step(a)

    def close(self) -> None:
        """Nothing to release; for Gymnasium's interface."""

    def __repr__(self) -> str:
        return (f"VectorEnv(num_envs={self.num_envs}, environment={self.environments!r}, trials={self.trials}, "
                f"autoreset_mode={self.autoreset_mode!r})")
