#!/usr/bin/env python3
"""Compares the speed of two builds of the `generation` example on this shared machine.

    python scripts/compare-builds.py OLD_BINARY NEW_BINARY [ROUNDS] [GENERATIONS]

Build each with `cargo build --release --example generation` and copy
`target/release/examples/generation` aside. The two run alternately, one thread each, from
the bench population; each round gives the ratio old/new of their seconds per generation, and
the median of those ratios is the verdict (neighbouring runs share the machine's load, so
their ratio is steadier than either time). Both builds must print the same generations:
a change that alters any result is reported and stops the comparison.
"""

from __future__ import annotations

import statistics
import subprocess
import sys


def run(binary: str, generations: int) -> tuple[float, list[str]]:
    out = subprocess.run([binary, str(generations), "1", "bench"], capture_output=True, text=True,
                         check=True).stdout.strip().splitlines()
    return float(out[-1].split()[0]), out[:-1]


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    old, new = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 16
    generations = int(sys.argv[4]) if len(sys.argv) > 4 else 5
    ratios, best = [], [float("inf"), float("inf")]
    for k in range(rounds):
        order = [(0, old), (1, new)] if k % 2 == 0 else [(1, new), (0, old)]
        times, lines = {}, {}
        for i, binary in order:
            times[i], lines[i] = run(binary, generations)
            best[i] = min(best[i], times[i])
        if lines[0] != lines[1]:
            print("the two builds give different generations:", lines[0][:1], lines[1][:1], file=sys.stderr)
            return 1
        ratios.append(times[0] / times[1])
    print(f"old {best[0]:.4f} s/generation, new {best[1]:.4f} (best of {rounds}); "
          f"median old/new ratio {statistics.median(ratios):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
