#!/usr/bin/env python3
"""Lines of code of duet-core's hot path: the world, the sensors, the networks, the trial
rules, the fitness and the dispatch between compiled copies. Counts lines that hold code,
leaving out blank lines, comments (// and ///) and test-only items (`#[cfg(test)]`).

    python scripts/hot-path-loc.py [--files] [--src crates/duet-core/src of another checkout]
"""
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "crates" / "duet-core" / "src"
HOT_PATH = [
    "cpu.rs", "lanes.rs", "trig.rs", "geometry.rs", "rng.rs",
    "sim/arena.rs", "sim/door.rs", "sim/robot.rs", "sim/sensors.rs", "sim/world.rs",
    "controller/ctrnn.rs", "controller/exp.rs", "controller/network.rs", "controller/reactive.rs",
    "task/trial.rs", "task/fitness.rs", "task/sequence.rs", "task/evaluation.rs", "task/episode.rs",
]
# counted where they exist: the lane engine's files, the exponential's later place, and the
# episodes' (moved from task/episode.rs when the scalar loop went)
OPTIONAL = [
    "engine/mod.rs", "engine/body.rs", "engine/brain.rs", "engine/rules.rs", "engine/single.rs",
    "exp.rs", "drive/episode.rs",
]


def code_lines(path: Path) -> int:
    """Code lines outside test-only items (an item under `#[cfg(test)]`, up to its closing
    brace)."""
    count, depth, skipping, armed = 0, 0, False, False
    for line in path.read_text().splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("//"):
            continue
        if stripped.startswith("#[cfg(test)]") and not skipping:
            armed = True
            continue
        if armed and not skipping and "{" in stripped:
            skipping, armed, depth = True, False, 0
        if skipping:
            depth += stripped.count("{") - stripped.count("}")
            if depth <= 0:
                skipping = False
            continue
        count += 1
    return count


def main() -> None:
    src = Path(sys.argv[sys.argv.index("--src") + 1]) if "--src" in sys.argv else SRC
    files = [f for f in HOT_PATH + OPTIONAL if (src / f).exists()]
    total = 0
    for f in files:
        n = code_lines(src / f)
        total += n
        if "--files" in sys.argv:
            print(f"{n:6d}  {f}")
    print(f"{total:6d}  hot path of duet-core ({len(files)} files)")


if __name__ == "__main__":
    main()
