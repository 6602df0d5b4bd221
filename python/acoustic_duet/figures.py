"""The paper's figures from stored runs, in one style, as PNG and SVG with the CSV behind each.

- ``fitness``: fitness of the best group per generation, every run (paper Fig. 3a);
- ``success``: post-evaluation success per run and environment, successful runs marked (Fig. 3b);
- ``protocol``: speaker and floor-sensor traces of both robots over a four-trial sequence with
  L3's state and the trial boundaries (Fig. 4);
- ``interventions``: success per environment under each stored intervention.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .simulation import ENVIRONMENTS

STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.alpha": 0.3,
}
LOWER_STYLE = {"color": "#1f4e9c", "linestyle": "-", "linewidth": 1.2}
UPPER_STYLE = {"color": "#c0392b", "linestyle": "--", "linewidth": 1.2}


@dataclass(frozen=True)
class RunRef:
    """A run of a store, with the label figures use for it."""

    directory: Path
    run: int
    label: str


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(STYLE)
    return plt


def _save(fig, out: Path, name: str, data) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "svg"):
        path = out / f"{name}.{ext}"
        fig.savefig(path, bbox_inches="tight")
        paths.append(path)
    csv = out / f"{name}.csv"
    data.to_csv(csv, index=False)
    paths.append(csv)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return paths


def fitness_curves(histories: dict[str, "object"], out: Path, oracle_until: int = 0) -> list[Path]:
    """Fig. 3a; ``oracle_until`` > 0 shades the generations of incremental evolution in which some
    trials took the oracle's Sc, whose F is not the task's."""
    import pandas as pd

    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    if oracle_until:
        ax.axvspan(0, oracle_until, color="0.9", zorder=0)
        ax.text(oracle_until / 2, 0.1, "oracle's Sc in some trials", color="grey", fontsize=8, ha="center")
    rows = []
    for label, h in histories.items():
        ax.plot(h.generation, h.best, linewidth=0.9, label=label)
        rows.append(pd.DataFrame({"run": label, "generation": h.generation, "best": h.best, "mean": h["mean"]}))
    ax.axhline(3.4, color="grey", linestyle=":", linewidth=1)
    # x in axes units: a history that starts late (a continued run) must not stretch the figure to 0
    ax.text(0.01, 3.42, "maximum 3.4", color="grey", fontsize=8, va="bottom", transform=ax.get_yaxis_transform())
    ax.set(xlabel="generation", ylabel="fitness F of the best group", ylim=(0, 3.6),
           title="Fitness of the best group per generation")
    if len(histories) <= 12:
        ax.legend(fontsize=8, ncol=2, loc="lower right")
    return _save(fig, out, "fig3a_fitness", pd.concat(rows) if rows else pd.DataFrame())


def success_heatmap(summaries: dict[str, "object"], out: Path, threshold: float = 98.0) -> list[Path]:
    import pandas as pd

    plt = _plt()
    labels = list(summaries)
    grid = np.array([[summaries[l].loc[e, "success %"] for e in ENVIRONMENTS] for l in labels]) if labels else np.zeros((0, 4))
    fig, ax = plt.subplots(figsize=(5.5, 0.45 * max(len(labels), 2) + 1.4))
    im = ax.imshow(grid, vmin=0, vmax=100, cmap="Greys", aspect="auto")
    ax.set_xticks(range(4), ENVIRONMENTS)
    ax.set_yticks(range(len(labels)), [f"{l}  ✓" if (grid[i] > threshold).all() else l for i, l in enumerate(labels)])
    ax.grid(False)
    for i in range(len(labels)):
        for j in range(4):
            ax.text(j, i, f"{grid[i, j]:.1f}", ha="center", va="center", fontsize=8,
                    color="white" if grid[i, j] > 55 else "black")
        if (grid[i] > threshold).all():
            ax.add_patch(plt.Rectangle((-0.5, i - 0.5), 4, 1, fill=False, edgecolor="#2e8b57", linewidth=2))
    ax.set_title(f"Post-evaluation success % (✓: > {threshold:g}% in every environment)")
    fig.colorbar(im, ax=ax, label="success %", shrink=0.8)
    data = pd.DataFrame(grid, columns=ENVIRONMENTS)
    data.insert(0, "run", labels)
    return _save(fig, out, "fig3b_success", data)


def protocol_traces(frame, trials, out: Path, title: str = "", name: str = "fig4_protocol") -> list[Path]:
    """Speaker (a) and floor sensor (b) of both robots over a traced sequence; robots are
    identified by the side they started the first trial in (upper dashed, lower solid)."""
    import pandas as pd

    plt = _plt()
    first = frame[frame.trial == frame.trial.min()].iloc[0]
    # the robot that started trial 1 in the lower side
    lower = 0 if first.r0_y - 0.0 < 0 else 1
    r_low, r_up = f"r{lower}", f"r{1 - lower}"
    t = frame.time.to_numpy()
    fig, axes = plt.subplots(2, 1, figsize=(9, 4.6), sharex=True)
    ax = axes[0]
    ax.step(t, frame[f"{r_low}_speaker"].astype(float) + 0.02, where="post", label="robot starting lower", **LOWER_STYLE)
    ax.step(t, frame[f"{r_up}_speaker"].astype(float) - 0.02, where="post", label="robot starting upper", **UPPER_STYLE)
    ax.set(yticks=[0, 1], yticklabels=["OFF", "ON"], ylabel="speaker", ylim=(-0.15, 1.32))
    ax.set_title(title or "Sound signals")
    ax.legend(fontsize=7, loc="center right", ncol=1)
    ax = axes[1]
    ax.plot(t, frame[f"{r_low}_FS"], **LOWER_STYLE)
    ax.plot(t, frame[f"{r_up}_FS"], **UPPER_STYLE)
    ax.plot(t, frame.L3.astype(float), color="black", linestyle=":", linewidth=1, label="L3 on")
    ax.set(ylabel="floor sensor", xlabel="time (s)", ylim=(-0.1, 1.15), yticks=[0, 0.5, 1])
    ax.legend(fontsize=8, loc="upper right")
    dt = frame.time.diff().median()
    starts = frame.groupby("trial").time.min() - dt
    ends = frame.groupby("trial").time.max()
    for k, (trial, start) in enumerate(starts.items()):
        for a in axes:
            a.axvline(start, color="grey", linewidth=0.8)
        env, outcome = trials.iloc[k].environment, trials.iloc[k].outcome
        middle = 0.5 * (start + ends[trial])
        axes[0].text(middle, 1.12 if k % 2 == 0 else 1.22, f"{k + 1}: {env}, {outcome.replace('_', '-')}",
                     fontsize=7, ha="center")
    data = pd.DataFrame({"time": t, "trial": frame.trial, "environment": frame.environment,
                         "speaker_lower": frame[f"{r_low}_speaker"], "speaker_upper": frame[f"{r_up}_speaker"],
                         "floor_lower": frame[f"{r_low}_FS"], "floor_upper": frame[f"{r_up}_FS"],
                         "L3": frame.L3, "outcome": frame.outcome})
    return _save(fig, out, name, data)


def intervention_bars(results: dict[str, dict[str, "object"]], out: Path) -> list[Path]:
    """``results[run][intervention label]`` = summary table."""
    import pandas as pd

    plt = _plt()
    rows = []
    for run, by_iv in results.items():
        for label, summary in by_iv.items():
            for env in ENVIRONMENTS:
                rows.append({"run": run, "intervention": label, "environment": env,
                             "success %": summary.loc[env, "success %"]})
    data = pd.DataFrame(rows, columns=["run", "intervention", "environment", "success %"])
    runs = list(results)
    fig, axes = plt.subplots(len(runs) or 1, 1, figsize=(8, 2.6 * max(len(runs), 1)), squeeze=False)
    for ax, run in zip(axes[:, 0], runs or [None]):
        if run is None:
            ax.text(0.5, 0.5, "no interventions stored", ha="center", transform=ax.transAxes)
            continue
        labels = list(results[run])
        width = 0.8 / max(len(labels), 1)
        for k, label in enumerate(labels):
            values = [results[run][label].loc[e, "success %"] for e in ENVIRONMENTS]
            ax.bar(np.arange(4) + (k - (len(labels) - 1) / 2) * width, values, width, label=label)
        ax.set_xticks(range(4), ENVIRONMENTS)
        ax.set(ylabel="success %", ylim=(0, 105), title=f"{run}: success under interventions")
        ax.legend(fontsize=7, ncol=3, loc="upper right")
    fig.tight_layout()
    return _save(fig, out, "fig_interventions", data)
