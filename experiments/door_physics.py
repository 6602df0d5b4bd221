"""The kinematic door checked against a rigid-body door (acoustic_duet.physics, pymunk).

Runs one grid of scripted pushes on the physics reference and on the core's kinematic door over
a sweep of door.min_lever_sum and door.friction, and writes docs/model/door_physics.md with its
table (.csv) and figure (.png). Four to six minutes on one core, no parallelism.

    python experiments/door_physics.py            # writes docs/model/door_physics.{md,csv,png}
    python experiments/door_physics.py --out DIR
"""

from __future__ import annotations

import argparse
import csv
import itertools
import sys
import time
from pathlib import Path

import numpy as np

from acoustic_duet.physics import (
    BLOCKED_DEG,
    CLASSES,
    START_OFF,
    Cell,
    PhysicsParams,
    grid,
    run_kinematic,
    run_physics,
    straight,
)

LEVER_SUMS = (0, 12, 16, 20, 24, 25, 26, 28, 30, 32)
FRICTIONS = (0.0, 0.3, 0.4, 0.5, 0.8, 1.0)
CONTACT_FRICTIONS = (0.0, 0.3, 0.4, 0.5, 0.6, 1.0)
MATERIAL_RANGE = (0.3, 0.4, 0.5, 0.6)
HINGE_LEVERS = (20.0, 25.0, 26.0, 28.0, 32.0)
TILTS = (-0.3, -0.15, 0.0, 0.15, 0.3)
S_VALUES = tuple(range(2, 21, 2))
CODE = {"opens": "O", "blocked": "b", "trial_and_error": "T", "crash": "C", "timeout": "t"}
NAME = {"opens": "opens", "blocked": "blocked", "trial_and_error": "trial-and-error",
        "crash": "crash", "timeout": "other timeout"}
#: Cells whose door angle is drawn.
SHOWN = (
    ("square push at 18 cm", straight("anticlockwise", 18)),
    ("square push at 14 cm", straight("anticlockwise", 14)),
    ("square push at 10 cm", straight("anticlockwise", 10)),
    ("at 4 cm, tilted 0.3 rad towards the pivot", straight("anticlockwise", 4, tilt=0.3)),
    ("at 16 cm, tilted 0.3 rad away from the pivot", straight("anticlockwise", 16, tilt=-0.3)),
    ("homing from x = 6 cm, 15 cm off the bar", Cell("homing", "anticlockwise", (6.0, 6.0), 0.0, 15.0)),
)


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def agreement(a: list[str], b: list[str]) -> float:
    return sum(x == y for x, y in zip(a, b)) / len(a)


def kin_key(lever_sum: float, friction: float) -> str:
    return f"kin L{lever_sum:g} f{friction:g}"


def push_table(cells: list[Cell], classes: list[str], rotation: str) -> list[str]:
    by_label = {c.label: CODE[k] for c, k in zip(cells, classes)}
    rows = ["| tilt (rad) | " + " | ".join(f"{s}" for s in S_VALUES) + " |",
            "|---|" + "---|" * len(S_VALUES)]
    for tilt in TILTS:
        name = {0.0: "0 (square)"}.get(tilt, f"{tilt:+.2f} " + ("towards" if tilt > 0 else "away"))
        row = [by_label.get(straight(rotation, s, tilt=tilt).label, "·") for s in S_VALUES]
        rows.append(f"| {name} | " + " | ".join(row) + " |")
    return rows


def other_table(cells: list[Cell], columns: dict[str, list[str]], rotation: str) -> list[str]:
    names = list(columns)
    rows = ["| start | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for i, c in enumerate(cells):
        if c.rotation != rotation or (c.kind == "push" and c.s[0] == c.s[1]):
            continue
        start = (f"pushes at {c.s[0]:g} and {c.s[1]:g} cm (lower, upper), square" if c.kind == "push"
                 else f"homing from x = ±{c.s[0]:g} cm, {c.start_off:g} cm off the bar")
        rows.append(f"| {start} | " + " | ".join(NAME[columns[n][i]] for n in names) + " |")
    return rows


def mirror_differences(cells: list[Cell], classes: list[str]) -> int:
    by = {(c.kind, c.s, c.tilt, c.start_off, c.rotation): k for c, k in zip(cells, classes)}
    return sum(1 for (kind, s, tilt, off, rot), k in by.items()
               if rot == "anticlockwise" and by.get((kind, s, tilt, off, "clockwise")) != k)


def counts(classes: list[str]) -> str:
    return ", ".join(f"{NAME[k]} {classes.count(k)}" for k in CLASSES if classes.count(k))


def plot(path: Path, traces: dict[str, dict[str, list[float]]], labels: dict[str, str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(12, 6.4), sharex=True, sharey=True)
    styles = {"physics": dict(color="k", lw=2.0), "kin0": dict(color="tab:red", ls="--", lw=1.4),
              "chosen": dict(color="tab:blue", ls=":", lw=2.0)}
    for ax, (title, series) in zip(axes.ravel(), traces.items()):
        for key, (deg, outcome) in series.items():
            t = np.arange(len(deg)) * 0.1
            keep = t <= 20.0
            ax.plot(t[keep], np.asarray(deg)[keep], label=f"{labels[key]}: {NAME[outcome]}", **styles[key])
        ax.set_title(title, fontsize=9)
        ax.axhline(BLOCKED_DEG, color="0.8", lw=0.8, zorder=0)
        ax.legend(fontsize=7, loc="upper left")
        ax.set_ylim(-3, 93)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("door opening (deg)")
    fig.suptitle("Door opening over time: rigid-body reference and kinematic rule (anticlockwise pair)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "docs" / "model")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.time()
    cells = grid()
    reference = PhysicsParams()
    log(f"{len(cells)} cells")

    columns: dict[str, list[str]] = {}
    results = {}
    physics_variants = [("phys", reference)]
    physics_variants += [(f"phys mu{mu:g}", reference.with_(contact_friction=mu)) for mu in CONTACT_FRICTIONS
                         if mu != reference.contact_friction]
    physics_variants += [(f"phys K{k:g}", reference.with_(hinge_lever=k)) for k in HINGE_LEVERS
                         if k != reference.hinge_lever]
    physics_variants += [("phys fine", reference.with_(substeps=40, iterations=40))]
    for name, params in physics_variants:
        runs = [run_physics(c, params) for c in cells]
        columns[name] = [r.cls for r in runs]
        results[name] = runs
        log(f"{name}: {counts(columns[name])} ({time.time() - started:.0f} s)")
    for lever_sum, friction in itertools.product(LEVER_SUMS, FRICTIONS):
        key = kin_key(lever_sum, friction)
        runs = [run_kinematic(c, lever_sum, friction) for c in cells]
        columns[key] = [r.cls for r in runs]
        results[key] = runs
    log(f"kinematic sweep done ({time.time() - started:.0f} s)")

    ref = columns["phys"]
    sweep = {(L, f): agreement(ref, columns[kin_key(L, f)]) for L, f in itertools.product(LEVER_SUMS, FRICTIONS)}
    material = {(L, f): float(np.mean([agreement(columns["phys" if mu == reference.contact_friction else f"phys mu{mu:g}"],
                                                 columns[kin_key(L, f)]) for mu in MATERIAL_RANGE]))
                for L, f in sweep}
    ranked = sorted(sweep, key=lambda k: (sweep[k], material[k]), reverse=True)
    chosen = ranked[0]
    chosen_key = kin_key(*chosen)
    zero_key = kin_key(0, 0.0)

    # --- files ---
    with open(args.out / "door_physics.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["kind", "rotation", "s_lower", "s_upper", "tilt", "start_off", "phys_max_door_deg", *columns])
        for i, c in enumerate(cells):
            w.writerow([c.kind, c.rotation, c.s[0], c.s[1], c.tilt, c.start_off,
                        f"{results['phys'][i].max_door_deg:.2f}", *(columns[k][i] for k in columns)])

    index = {c.label: i for i, c in enumerate(cells)}
    traces = {}
    for title, cell in SHOWN:
        i = index[cell.label]
        traces[title] = {k: (results[n][i].door_deg, results[n][i].cls)
                         for k, n in (("physics", "phys"), ("kin0", zero_key), ("chosen", chosen_key))}
    labels = {"physics": "physics", "kin0": "kinematic 0 / 0",
              "chosen": f"kinematic {chosen[0]:g} / {chosen[1]:g}"}
    plot(args.out / "door_physics.png", traces, labels)

    p = reference
    md: list[str] = []
    add = md.append
    add("# The door checked against physics")
    add("")
    add("Generated by `python experiments/door_physics.py` (needs pymunk: `pip install -e .[physics]`); "
        "do not edit by hand. The summary and the reasoning are in [docs/model.md](../model.md#the-door-checked-against-physics). "
        f"Every cell's class under every model is in [door_physics.csv](door_physics.csv).")
    add("")
    add("## The physics reference")
    add("")
    add("`acoustic_duet.physics` builds the same arena, bar and robots in pymunk (Chipmunk 2D). Units are cm, s "
        "and kg, so forces are in kg cm/s² (0.01 N) and torques in kg cm²/s² (10⁻⁴ N m).")
    add("")
    add("| Quantity | Value | Why |")
    add("|---|---|---|")
    add(f"| robot mass | {p.robot_mass} kg | an s-bot weighs about 660 g |")
    add(f"| floor friction (treels) | {p.floor_friction} | rubber tracks on the arena floor |")
    add(f"| drive force F | {p.drive_force:.0f} kg cm/s² ({p.drive_force / 100:.2f} N) | traction limit floor friction × m g: "
        f"the most a robot pushes with, or holds its line with, before its tracks slip; it reaches 6.5 cm/s in "
        f"{p.robot_mass * 6.5 / p.drive_force * 1000:.0f} ms, as instantly as the kinematic robots |")
    add(f"| turning torque | {p.drive_torque:.0f} kg cm²/s² | F × half the 9 cm wheel separation |")
    add(f"| hinge friction torque | {p.hinge_torque:.0f} kg cm²/s² = {p.hinge_lever:g} cm × F | one robot's full push at the "
        f"tip (24 cm) reaches {24 / p.hinge_lever:.0%} of it, so one robot never opens the door (paper §2); two robots do "
        f"when their levers add up to {p.hinge_lever:g} cm (both at {p.hinge_lever / 2:g} cm, say) |")
    add(f"| robot-bar friction | {p.contact_friction} | plastic shell on plastic or wood (0.3-0.6); the sweep below varies it |")
    add(f"| robot-robot friction | {p.robot_friction} | plastic on plastic |")
    add(f"| door | {p.door_mass} kg bar, 48 × 1 cm | a light wooden bar; only the hinge friction matters |")
    add(f"| time step | {p.substeps} sub-steps of {100 / p.substeps:g} ms per 0.1 s cycle, {p.iterations} solver iterations | "
        f"doubling both changes {sum(a != b for a, b in zip(ref, columns['phys fine']))} of {len(cells)} cells |")
    add("")
    add("The door is a dynamic bar on a pivot joint at (0, 0). Its hinge friction is a motor of rate 0 whose torque is "
        "capped at the friction torque (Coulomb friction); a rotary limit keeps it between 0 and 90° in the direction "
        "the environment allows and, moved up behind it every cycle, lets it turn only that way, like the kinematic door. "
        "Each robot is a disc dragged by a kinematic control body that moves as its wheels command (pymunk's tank "
        "example): a pivot joint capped at F and a gear joint capped at the turning torque, so a robot that pushes "
        "something immovable stalls. The outcome rules and distances are the core's (crash, trial-and-error by touch, "
        "success, timeout at 900 cycles), tested at the end of every 0.1 s cycle.")
    add("")
    add("## The grid")
    add("")
    add(f"Two robots, one per side, each on the arm it must push for the rotation (anticlockwise: lower robot on the "
        f"east arm, upper robot on the west arm; clockwise: the mirror image), both in phase 2, noise off. A pusher starts "
        f"with its centre {START_OFF:g} cm from the bar and drives straight at 6.5 cm/s on both wheels, aimed so that it "
        f"first touches the bar at s cm from the pivot; its heading is square to the bar or tilted by 0.15 or 0.3 rad "
        f"towards or away from the pivot. Both robots use the same s and tilt, except the asymmetric pairs (square). "
        f"Homing robots start facing the bar and steer straight at (0, 0) (full speed, the inner wheel slowed by "
        f"8 cm/s per radian of bearing error). Starts where a body would touch a side wall are left out (·): a square "
        f"push at 20 cm, or tilted towards the pivot from 18 cm. {len(cells)} cells, half per rotation.")
    add("")
    add(f"Classes: **O** opens (success), **b** blocked (timeout with the door never past {BLOCKED_DEG:g}°), "
        "**T** trial-and-error (a robot slid to, or was carried past, the pivot onto the other arm), **C** crash, "
        "**t** other timeout (the door opened some way and stuck). A run whose bodies and door stand still for 5 s "
        "is ended there as the timeout it would reach.")
    add("")
    for title, key in (("Physics reference", "phys"), ("Kinematic rule, min_lever_sum 0, friction 0 (the paper preset)", zero_key),
                       (f"Kinematic rule, min_lever_sum {chosen[0]:g}, friction {chosen[1]:g} (chosen)", chosen_key)):
        add(f"### {title}")
        add("")
        add(f"{counts(columns[key])}. Anticlockwise pair, s (cm) across:")
        add("")
        md.extend(push_table(cells, columns[key], "anticlockwise"))
        add("")
        diff = mirror_differences(cells, columns[key])
        add("The clockwise pair gives the mirror image, cell for cell." if diff == 0 else
            f"The clockwise pair differs from the mirror image in {diff} cells:")
        if diff:
            add("")
            md.extend(push_table(cells, columns[key], "clockwise"))
        add("")
    add("### Asymmetric pairs and homing (anticlockwise; the clockwise pair alike)")
    add("")
    md.extend(other_table(cells, {"physics": ref, "kinematic 0 / 0": columns[zero_key],
                                  f"kinematic {chosen[0]:g} / {chosen[1]:g}": columns[chosen_key]}, "anticlockwise"))
    add("")
    add("## Agreement over the sweep")
    add("")
    add("Fraction of the grid's cells in which the kinematic rule gives the physics reference's class, per "
        "`door.min_lever_sum` (rows, cm) and `door.friction` (columns). Thresholds of 25, 26, 30 and 32 cm and "
        "the friction 0.4 are included because the physics points at them.")
    add("")
    add("| min_lever_sum \\ friction | " + " | ".join(f"{f:g}" for f in FRICTIONS) + " |")
    add("|---|" + "---|" * len(FRICTIONS))
    for L in LEVER_SUMS:
        add(f"| {L:g} | " + " | ".join(("**%.2f**" if (L, f) == chosen else "%.2f") % sweep[(L, f)] for f in FRICTIONS) + " |")
    add("")
    add("Best settings (agreement with the reference; mean agreement with the physics at robot-bar friction "
        f"{', '.join(f'{m:g}' for m in MATERIAL_RANGE)}, the plausible range for the materials):")
    add("")
    add("| min_lever_sum | friction | agreement | over the friction range |")
    add("|---|---|---|---|")
    for k in ranked[:8]:
        add(f"| {k[0]:g} | {k[1]:g} | {sweep[k]:.3f} | {material[k]:.3f} |")
    add(f"| 0 | 0 | {sweep[(0, 0.0)]:.3f} | {material[(0, 0.0)]:.3f} |")
    add("")
    runner_up = [k for k in ranked[1:] if sweep[k] < sweep[chosen] or material[k] < material[chosen]][:2]
    add("## Chosen values")
    add("")
    add(f"**door.min_lever_sum = {chosen[0]:g} cm, door.friction = {chosen[1]:g}**: the setting whose classes agree "
        f"with the physics reference in the most cells ({round(sweep[chosen] * len(cells))} of {len(cells)}, "
        f"{sweep[chosen]:.0%}; the paper preset 0 / 0 agrees in {round(sweep[(0, 0.0)] * len(cells))}), ties broken by "
        f"the mean agreement over the physics at robot-bar friction {MATERIAL_RANGE[0]:g}-{MATERIAL_RANGE[-1]:g} "
        f"({material[chosen]:.3f}). Next: " + "; ".join(f"{k[0]:g} / {k[1]:g} at {sweep[k]:.0%} ({material[k]:.3f})"
                                                       for k in runner_up) + ". "
        f"Since the two rotations mirror each other exactly, the grid holds {len(cells) // 2} distinct starts and one "
        f"start more or less moves the agreement by {2 / len(cells):.1%}.")
    add("")
    add(f"- The threshold stands for the hinge: the physical door turns while the two pushes' torques, F times each "
        f"lever, beat the hinge's {p.hinge_lever:g} cm × F, and the best-matching threshold follows the hinge chosen "
        f"for the physics (table below). It lies a centimetre or so below the hinge: while the door turns, the rule lets "
        f"the contacts creep towards the pivot a little faster than the physics does (two pushes at 16 cm tilted "
        f"0.15 rad towards the pivot bottom out at a lever sum of 27.0 cm in the physics, 25.6 cm in the rule), so "
        f"it takes a slightly lower threshold to let the same pushes through.")
    add(f"- The friction stands for the robot-bar grip. In both models a push tilted less than atan(mu) from square "
        f"holds against a door that does not move; the rule's best value sits a little above the physical "
        f"{p.contact_friction:g}, because a physical robot holds its course with its traction as well, which the rule "
        f"can express only as more friction.")
    add("")
    add("## How the physics depends on its own choices")
    add("")
    add("Each physics variant changes one constant of the reference; the last columns give the kinematic setting that "
        "matches it best.")
    add("")
    add("| physics variant | classes | agreement with the reference | best kinematic setting | its agreement |")
    add("|---|---|---|---|---|")
    for name, params in physics_variants:
        if name == "phys fine":
            label = f"{params.substeps} sub-steps, {params.iterations} iterations"
        elif name == "phys":
            label = f"reference (friction {params.contact_friction:g}, hinge {params.hinge_lever:g} cm)"
        elif name.startswith("phys mu"):
            label = f"robot-bar friction {params.contact_friction:g}"
        else:
            label = f"hinge {params.hinge_lever:g} cm × F"
        best = max(sweep, key=lambda k: (agreement(columns[name], columns[kin_key(*k)]), material[k]))
        add(f"| {label} | {counts(columns[name])} | {agreement(ref, columns[name]):.2f} | "
            f"{best[0]:g} / {best[1]:g} | {agreement(columns[name], columns[kin_key(*best)]):.2f} |")
    add("")
    add("## Door angle over time")
    add("")
    add("![door angle over time](door_physics.png)")
    add("")
    add("## Where the chosen rule still differs from the physics")
    add("")
    add("| cell | physics | kinematic chosen |")
    add("|---|---|---|")
    for i, c in enumerate(cells):
        if c.rotation == "anticlockwise" and ref[i] != columns[chosen_key][i]:
            add(f"| {c.label.replace(' anticlockwise', '')} | {NAME[ref[i]]} (door {results['phys'][i].max_door_deg:.1f}°) | "
                f"{NAME[columns[chosen_key][i]]} (door {results[chosen_key][i].max_door_deg:.1f}°) |")
    add("")
    add("(Anticlockwise pair; the clockwise pair alike.)")
    (args.out / "door_physics.md").write_text("\n".join(md) + "\n")
    log(f"chosen min_lever_sum {chosen[0]:g}, friction {chosen[1]:g}: agreement {sweep[chosen]:.3f} "
        f"(0/0: {sweep[(0, 0.0)]:.3f}); wrote {args.out} in {time.time() - started:.0f} s")


if __name__ == "__main__":
    main()
