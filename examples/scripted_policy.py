"""The reference controller solving the task through the PettingZoo environment's own API.

    pip install 'acoustic-duet[rl]'
    python examples/scripted_policy.py [--episodes 100] [--seed 0]

prints, for each environment, how many episodes ended in each outcome.
"""

from __future__ import annotations

import argparse
from collections import Counter

import acoustic_duet as ad
from acoustic_duet.pettingzoo import parallel_env


def run(environment: str, episodes: int, seed: int) -> Counter[str]:
    env = parallel_env(environment=environment)
    outcomes: Counter[str] = Counter()
    for k in range(episodes):
        observations, infos = env.reset(seed=seed if k == 0 else None)
        policy = ad.ScriptedPolicy()
        while env.agents:
            observations, rewards, terminations, truncations, infos = env.step(policy(observations))
        outcomes[str(infos["robot_0"]["outcome"])] += 1
    env.close()
    return outcomes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=100, help="episodes per environment")
    parser.add_argument("--seed", type=int, default=0, help="seed of each environment's first episode")
    args = parser.parse_args()
    print(f"{'environment':<12}{'success':>9}  other outcomes")
    for environment in ad.ENVIRONMENTS:
        outcomes = run(environment, args.episodes, args.seed)
        others = ", ".join(f"{o} {n}" for o, n in sorted(outcomes.items()) if o != "success") or "-"
        print(f"{environment:<12}{outcomes['success'] / args.episodes:>8.0%}  {others}")


if __name__ == "__main__":
    main()
