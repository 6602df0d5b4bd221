"""The revolving-door task as a PettingZoo environment (``pip install 'acoustic-duet[rl]'``).

``parallel_env(**kwargs)`` is the :class:`DuetParallelEnv` (PettingZoo's Parallel API),
``raw_env(**kwargs)`` the same converted to the AEC API and ``env(**kwargs)`` that with
PettingZoo's order-enforcing wrapper, as PettingZoo's own environments provide them. Two agents,
``robot_0`` and ``robot_1``, act at every cycle; docs/environments.md describes spaces, reward,
episodes and seeding.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Mapping
from typing import Any, Optional

import numpy as np
from gymnasium import spaces
# pettingzoo ships no type information
from pettingzoo import AECEnv, ParallelEnv  # type: ignore[import-untyped]
from pettingzoo.utils import conversions, wrappers  # type: ignore[import-untyped]

from . import _core
from .config import Config
from .environments import (ACTIONS, AGENTS, ConfigLike, EnvironmentLike, FloatArray, brief, check_seed,
                           fresh_seed, plan_of)
from .simulation import ENVIRONMENTS, SENSORS

__all__ = ["DuetParallelEnv", "env", "parallel_env", "raw_env"]

#: Floor reading of each colour, as FS reports it.
_COLOUR = {"0": 0.5, "1": 1.0}


def _action(agent: str, value: Any) -> FloatArray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"actions[{agent!r}] = {brief(value)}: expected 4 numbers: left wheel, right wheel (cm/s), "
                         "speaker, Sc") from None
    if a.shape != (len(ACTIONS),):
        raise ValueError(f"actions[{agent!r}] has shape {a.shape}: expected (4,): left wheel, right wheel (cm/s), "
                         "speaker, Sc")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"actions[{agent!r}] = {a.tolist()}: every entry must be a finite number")
    return a


class DuetParallelEnv(ParallelEnv[str, FloatArray, FloatArray]):  # type: ignore[misc]
    """Two s-bots on either side of the revolving door, each seeing its own nine readings.

    ``environment``: one of E10, E01, E00, E11 for every trial, a list giving each trial's, or
    ``None`` for one drawn at random for each trial. ``trials``: trials per episode (default 1,
    or the length of the list); more than one runs a sequence with the paper's placement rules
    and no reset between trials. ``config``: a preset name, TOML path, :class:`Config` or
    mapping of overrides. ``render_mode``: ``None`` or ``"rgb_array"`` (a frame as ``duet
    movie`` draws it).
    """

    metadata = {"name": "acoustic_duet_v0", "render_modes": ["rgb_array"], "render_fps": 10,
                "is_parallelizable": True}

    def __init__(self, environment: EnvironmentLike = None, trials: Optional[int] = None,
                 config: ConfigLike = None, render_mode: Optional[str] = None) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {brief(render_mode)}: expected None or 'rgb_array'")
        self.config = Config.coerce(config)
        self.environments, self.trials = plan_of(environment, trials)
        self.render_mode = render_mode
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self._episode = _core.Episode(self.config.to_json(), self.environments, self.trials)
        self._seed: Optional[int] = None
        self._next_episode = 0
        self._trails: list[tuple[list[float], list[float]]] = [([], []), ([], [])]
        self._scene: Any = None
        m = float(self.config["robot.max_wheel_speed"])
        self._observation_space = spaces.Box(0.0, 1.0, (len(SENSORS),), np.float64)
        self._action_space = spaces.Box(np.array([-m, -m, 0.0, 0.0]), np.array([m, m, 1.0, 1.0]), dtype=np.float64)
        big = float(self.config["arena.length"])
        self.state_space = spaces.Box(-big, big, (14,), np.float64)

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Box:
        """IR1..IR5, AL1, AL2, FS, SI (``ad.SENSORS``), each in [0, 1], noise included."""
        self._agent_index(agent)
        return self._observation_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Box:
        """Left and right wheel speed (cm/s, clipped to the model's range), speaker (on from
        0.5 up) and Sc (1 from 0.5 up; it only enters the reward)."""
        self._agent_index(agent)
        return self._action_space

    def _agent_index(self, agent: str) -> int:
        if agent not in AGENTS:
            raise ValueError(f"agent {brief(agent)} is unknown; expected one of {', '.join(AGENTS)}")
        return AGENTS.index(agent)

    @property
    def key(self) -> tuple[int, int]:
        """The current episode's (seed, index): its stream key is (seed, EPISODE_GENERATION,
        index)."""
        if self._seed is None:
            raise ValueError("no episode yet: call reset() first")
        return self._seed, self._next_episode - 1

    def reset(self, seed: Optional[int] = None,
              options: Optional[dict[str, Any]] = None) -> tuple[dict[str, FloatArray], dict[str, dict[str, Any]]]:
        """Starts episode 0 of ``seed``, or without one the next episode of the last seed (the
        first reset without one draws a random seed)."""
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(f"options = {brief(options)}: expected a mapping or None")
        if seed is not None:
            self._seed, self._next_episode = check_seed(seed), 0
        elif self._seed is None:
            self._seed, self._next_episode = fresh_seed(), 0
        self._episode.reset(self._seed, self._next_episode)
        self._next_episode += 1
        self.agents = list(AGENTS)
        self._trails = [([], []), ([], [])]
        if self.render_mode is not None:
            self._remember_poses()
        obs = self._episode.observe()
        info = dict(self._episode.info())
        return {a: obs[i] for i, a in enumerate(AGENTS)}, {a: dict(info) for a in AGENTS}

    def step(self, actions: dict[str, Any]) -> tuple[dict[str, FloatArray], dict[str, float], dict[str, bool],
                                                     dict[str, bool], dict[str, dict[str, Any]]]:
        """One cycle (0.1 s) with both robots' actions. The reward, the same for both, is the
        trial's score F at the step the trial ends and 0 before."""
        if not self.agents:
            raise ValueError("the episode has ended (or never began): call reset() to start one")
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions = {brief(actions)}: expected a dict {{agent: action}} for {', '.join(AGENTS)}")
        unknown = [a for a in actions if a not in AGENTS]
        if unknown:
            raise ValueError(f"actions has an entry for unknown agent {unknown[0]!r}; expected {', '.join(AGENTS)}")
        missing = [a for a in AGENTS if a not in actions]
        if missing:
            raise ValueError(f"actions has no entry for {missing[0]!r}: both robots act at every cycle")
        joint = np.stack([_action(a, actions[a]) for a in AGENTS])
        obs, reward, terminated, truncated, info = self._episode.step(joint)
        if self.render_mode is not None:
            if info["outcome"] is not None:
                self._trails = [([], []), ([], [])]
            self._remember_poses()
        if terminated or truncated:
            self.agents = []
        return ({a: obs[i] for i, a in enumerate(AGENTS)}, {a: reward for a in AGENTS},
                {a: terminated for a in AGENTS}, {a: truncated for a in AGENTS}, {a: dict(info) for a in AGENTS})

    def state(self) -> FloatArray:
        """The global state, for centralised critics: per robot x, y (cm), cos and sin of the
        heading, then the door angle (rad), the phase (1 or 2), the floor readings of the zones
        near L1 and L2 (0.5 grey, 1 black) and what each speaker did at the last cycle."""
        s = self._episode.state()
        poses = s["poses"]
        env = s["environment"]
        return np.array([
            poses[0, 0], poses[0, 1], np.cos(poses[0, 2]), np.sin(poses[0, 2]),
            poses[1, 0], poses[1, 1], np.cos(poses[1, 2]), np.sin(poses[1, 2]),
            s["door_angle"], float(s["phase"]), _COLOUR[env[1]], _COLOUR[env[2]],
            float(s["speakers"][0]), float(s["speakers"][1]),
        ], dtype=np.float64)

    def _remember_poses(self) -> None:
        poses = self._episode.state()["poses"]
        for i in (0, 1):
            self._trails[i][0].append(float(poses[i, 0]))
            self._trails[i][1].append(float(poses[i, 1]))

    def render(self) -> Optional[np.ndarray]:
        """With ``render_mode="rgb_array"``, the current frame as an (H, W, 3) uint8 array."""
        if self.render_mode is None:
            warnings.warn("render() without a render_mode: create the env with render_mode='rgb_array'",
                          stacklevel=2)
            return None
        from .replay import ZONE_COLOURS, Scene, arena_of

        if self._scene is None:
            self._scene = Scene(arena_of(self.config))
        s = self._episode.state()
        dt = float(self.config["trial.dt"])
        self._scene.draw(ZONE_COLOURS[s["environment"]], s["lights"], s["door_angle"],
                         [tuple(p) for p in s["poses"]], s["speakers"], self._trails,
                         f"trial {s['trial'] + 1} {s['environment']}  t = {s['cycle'] * dt:.1f} s  "
                         f"phase {s['phase']}")
        frame: np.ndarray = self._scene.rgb()
        return frame

    def close(self) -> None:
        self._scene = None


def parallel_env(**kwargs: Any) -> DuetParallelEnv:
    """The task as a PettingZoo ParallelEnv; the keyword arguments of :class:`DuetParallelEnv`."""
    return DuetParallelEnv(**kwargs)


def raw_env(**kwargs: Any) -> AECEnv[str, FloatArray, Optional[FloatArray]]:
    """:func:`parallel_env` converted to PettingZoo's AEC API (robot 0 acts, then robot 1, and
    the world steps once both have)."""
    return conversions.parallel_to_aec(parallel_env(**kwargs))


def env(**kwargs: Any) -> AECEnv[str, FloatArray, Optional[FloatArray]]:
    """:func:`raw_env` with PettingZoo's order-enforcing wrapper."""
    return wrappers.OrderEnforcingWrapper(raw_env(**kwargs))
