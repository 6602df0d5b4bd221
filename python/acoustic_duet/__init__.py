"""acoustic-duet: two simulated s-bots evolve a one-bit acoustic protocol to open a revolving
door together, after Tuci & Ampatzis (2007).

The simulation runs in a Rust core (``acoustic_duet._core``, private); this package is the
user's side: configuration, the step-by-step :class:`Simulation`, the task as an environment
(:class:`VectorEnv`, :mod:`acoustic_duet.pettingzoo`), the reference controller and the ``duet``
command line.
"""

from ._core import __version__
from .config import Config, ConfigError
from .environments import ScriptedPolicy, VectorEnv
from .evaluation import GENOTYPE_LENGTH, EvaluationResult, decode, evaluate, trial_order
from .runs import Run, load_run
from .store import RunStore, StoreError
from .scripted import run_scripted
from .simulation import ENVIRONMENTS, OUTCOMES, SENSORS, SimState, Simulation

__all__ = [
    "__version__",
    "Config",
    "ConfigError",
    "EvaluationResult",
    "GENOTYPE_LENGTH",
    "Run",
    "RunStore",
    "StoreError",
    "decode",
    "evaluate",
    "load_run",
    "trial_order",
    "ENVIRONMENTS",
    "OUTCOMES",
    "SENSORS",
    "SimState",
    "Simulation",
    "run_scripted",
    "ScriptedPolicy",
    "VectorEnv",
]
