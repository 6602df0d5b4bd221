#!/usr/bin/env python3
"""Compares the speed of builds of the `generation` example on this shared machine.

    python scripts/compare-builds.py BUILD BUILD [BUILD ...] [ROUNDS] [GENERATIONS]

A BUILD is a binary, optionally after VAR=VALUE settings in the same argument, for example
"DUET_SIMD=baseline target/release/examples/generation". Build each with
`cargo build --release --example generation` and copy `target/release/examples/generation`
aside. The builds run in turn, one thread each, from the bench population, the order reversed
every other round; each round gives the ratio first/this of their seconds per generation, and
the median of those ratios is the verdict (neighbouring runs share the machine's load, so
their ratio is steadier than either time). Every build must print the same generations: a
change that alters any result is reported and stops the comparison.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys


def run(build: str, generations: int) -> tuple[float, list[str]]:
    env, words = dict(os.environ), build.split()
    while words and "=" in words[0]:
        name, value = words.pop(0).split("=", 1)
        env[name] = value
    out = subprocess.run([*words, str(generations), "1", "bench"], capture_output=True, text=True,
                         check=True, env=env).stdout.strip().splitlines()
    return float(out[-1].split()[0]), out[:-1]


def main() -> int:
    builds = [a for a in sys.argv[1:] if not a.isdigit()]
    numbers = [int(a) for a in sys.argv[1:] if a.isdigit()]
    if len(builds) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    rounds = numbers[0] if numbers else 16
    generations = numbers[1] if len(numbers) > 1 else 5
    times: list[list[float]] = [[] for _ in builds]
    ratios: list[list[float]] = [[] for _ in builds]
    reference = None
    for k in range(rounds):
        order = range(len(builds)) if k % 2 == 0 else reversed(range(len(builds)))
        this_round = {}
        for i in order:
            this_round[i], lines = run(builds[i], generations)
            reference = reference or lines
            if lines != reference:
                print(f"{builds[i]} gives different generations:", lines[:1], reference[:1], file=sys.stderr)
                return 1
            times[i].append(this_round[i])
        for i in range(len(builds)):
            ratios[i].append(this_round[0] / this_round[i])
    for i, build in enumerate(builds):
        print(f"{build}: best {min(times[i]):.4f} s/generation, median {statistics.median(times[i]):.4f}; "
              f"median ratio first/this {statistics.median(ratios[i]):.3f} ({rounds} rounds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
