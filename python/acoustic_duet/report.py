"""``duet figures`` and ``duet report``: every figure and table from one or more stores."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

from .analysis import latest_post, select_genotype, trace_champion
from .figures import RunRef, fitness_curves, intervention_bars, protocol_traces, success_heatmap
from .post import is_successful, summarise
from .protocol import protocol_measures
from .simulation import ENVIRONMENTS
from .store import RunStore, first_champion_generation


def run_refs(directories: list[str]) -> list[RunRef]:
    refs = []
    for d in directories:
        with RunStore.open(d) as store:
            for info in store.runs():
                label = f"run {info.run} (seed {info.seed})" if len(directories) == 1 else f"{Path(d).name}:{info.run}"
                refs.append(RunRef(Path(d), info.run, label))
    return refs


def _collect(refs: list[RunRef]):
    histories, summaries, interventions, posts = {}, {}, {}, {}
    for ref in refs:
        with RunStore.open(ref.directory) as store:
            histories[ref.label] = store.history(ref.run)
            row, trials = latest_post(store, ref.run)
            if trials is not None:
                summaries[ref.label] = summarise(trials)
                posts[ref.label] = row
            table = store.post_evaluations(ref.run)
            by_iv = {}
            for label in table.intervention.unique():
                _, t = latest_post(store, ref.run, label)
                by_iv[label] = summarise(t)
            if len(by_iv) > 1:
                interventions[ref.label] = by_iv
    return histories, summaries, interventions, posts


def _protocol_ref(refs: list[RunRef], summaries: dict, run: Optional[int] = None) -> Optional[RunRef]:
    """The run asked for (the first store's run of that number), else the run whose champion
    post-evaluates best (mean success), else the first run."""
    if not refs:
        return None
    if run is not None:
        chosen = [r for r in refs if r.run == run]
        if not chosen:
            raise ValueError(f"--protocol-run {run}: no such run in {refs[0].directory}")
        return chosen[0]
    scored = [r for r in refs if r.label in summaries]
    if not scored:
        return refs[0]
    return max(scored, key=lambda r: summaries[r.label]["success %"].mean())


def _oracle_until(refs: list[RunRef]) -> int:
    """The end of the runs' oracle stages and handovers, the latest over the runs (0: none had any)."""
    until = 0
    for ref in refs:
        with RunStore.open(ref.directory) as store:
            until = max(until, first_champion_generation(store.run(ref.run).config))
    return until


def make_figures(directories: list[str], out: str | Path, seed: int = 0,
                 protocol_run: Optional[int] = None, protocol_genotype: str = "best") -> dict[str, list[Path]]:
    out = Path(out)
    refs = run_refs(directories)
    histories, summaries, interventions, _ = _collect(refs)
    made = {"fitness": fitness_curves(histories, out, oracle_until=_oracle_until(refs))}
    if summaries:
        made["success"] = success_heatmap(summaries, out)
    ref = _protocol_ref(refs, summaries, protocol_run)
    if ref is not None:
        champ, frame, trials, _ = trace_champion(ref.directory, ref.run, protocol_genotype, seed=seed)
        which = "best genotype" if protocol_genotype == "best" else "genotype"
        made["protocol"] = protocol_traces(frame, trials, out,
                                           title=f"{ref.label}, {which} (generation {champ.generation}): sound signals")
    made["interventions"] = intervention_bars(interventions, out)
    return made


def _cell(value, floatfmt: str) -> str:
    import numpy as np

    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return "-" if value != value else floatfmt.format(value + 0.0).replace("-0.000", "0.000")
    return str(value)


def _markdown_table(frame, floatfmt: str = "{:.1f}") -> str:
    cols = [frame.index.name or ""] + list(frame.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for idx, *values in frame.itertuples(name=None):
        lines.append("| " + " | ".join([str(idx)] + [_cell(v, floatfmt) for v in values]) + " |")
    return "\n".join(lines)


def describe(label: str, summary, measures) -> str:
    """A plain-language account of what a run's best group does."""
    s = summary["success %"]
    rates = ", ".join(f"{e} {s[e]:.0f}%" for e in ENVIRONMENTS)
    parts = [f"**{label}.**"]
    cw, acw = s[["E00", "E11"]].min(), s[["E10", "E01"]].min()
    if is_successful(summary):
        parts.append(f"The group solves the task: more than 98% success in every environment ({rates}).")
    elif s.max() < 10:
        parts.append(f"The group rarely gets through the door ({rates}).")
    elif acw >= 50 and s[["E00", "E11"]].max() < 10:
        parts.append(f"It opens the door only anticlockwise, so it succeeds only in E10 and E01 ({rates}): "
                     "it pushes the same way whatever the floor colours.")
    elif cw >= 50 and s[["E10", "E01"]].max() < 10:
        parts.append(f"It opens the door only clockwise, so it succeeds only in E00 and E11 ({rates}): "
                     "it pushes the same way whatever the floor colours.")
    else:
        parts.append(f"Its success varies by environment ({rates}).")
    fails = summary[["crash %", "trial_and_error %", "timeout %"]].mean()
    if fails.max() > 1:
        cause = {"crash %": "collisions with the walls", "trial_and_error %": "trial-and-error (touching both arms)",
                 "timeout %": "running out of time"}[fails.idxmax()]
        parts.append(f"Its failures are mostly {cause} ({fails.max():.0f}% of all trials).")
    if measures is not None:
        speaker = measures["speaker on % phase 1"].mean()
        i_env = measures["I(environment; speaker) phase 1"].max()
        i_sc = measures["I(rotation; Sc) start of phase 2"].mean()
        if speaker < 1:
            parts.append("Its robots stay almost silent in phase 1.")
        elif speaker > 99:
            parts.append("Its robots sound without pause in phase 1: a constant tone tells the partner nothing.")
        else:
            parts.append(f"Its robots sound {speaker:.0f}% of the phase-1 time; what they emit carries "
                         f"up to {i_env:.2f} bits per cycle about the environment.")
        i_sc_later = measures["I(rotation; Sc) phase 2"].mean()
        parts.append(f"At the start of phase 2, Sc carries {i_sc:.2f} bits about the rotation needed "
                     f"(1 bit would be a perfect categorisation), and {i_sc_later:.2f} bits over all of phase 2.")
        if i_sc_later >= 0.3 and min(cw, acw) < 50:
            parts.append("So MC does categorise the environment, but MM pushes the same way whatever Sc says.")
    return " ".join(parts)


def make_report(directories: list[str], out: str | Path, seed: int = 0, with_measures: bool = True,
                protocol_run: Optional[int] = None, protocol_genotype: str = "best") -> tuple[Path, Path]:
    import markdown

    out = Path(out)
    fig_dir = out.parent / (out.stem + "_figures")
    refs = run_refs(directories)
    histories, summaries, interventions, posts = _collect(refs)
    figures = make_figures(directories, fig_dir, seed, protocol_run, protocol_genotype)
    rel = lambda p: p.relative_to(out.parent).as_posix()
    md = ["# acoustic-duet report", ""]
    md += ["Stores: " + ", ".join(f"`{d}`" for d in directories), ""]
    with RunStore.open(refs[0].directory) as store:
        config = store.run(refs[0].run).config
    md += ["## Runs", "", "| run | seed | generations | best F | generation of best | status |", "|---|---|---|---|---|---|"]
    for ref in refs:
        h = histories[ref.label]
        with RunStore.open(ref.directory) as store:
            info = store.run(ref.run)
        judged = h[h.generation >= first_champion_generation(info.config)]  # the champion's generations
        best = judged.loc[judged.best.idxmax()] if len(judged) else None
        md.append(f"| {ref.label} | {info.seed} | {len(h)}/{info.generations} | "
                  f"{best.best:.3f} | {int(best.generation)} | {info.status} |" if best is not None else
                  f"| {ref.label} | {info.seed} | 0/{info.generations} | - | - | {info.status} |")
    md += ["", f"![fitness]({rel(figures['fitness'][0])})", ""]
    if "success" in figures:
        md += ["## Post-evaluation", "", "Each run's best genotype, 24 orders x repetitions x 4 trials "
               "(success in grey; ✓ marks more than 98% in every environment).", "",
               f"![success]({rel(figures['success'][0])})", ""]
    md += ["## What each run's best group does", ""]
    measures_by_run = {}
    for ref in refs:
        if ref.label not in summaries:
            md += [f"**{ref.label}.** Not post-evaluated yet (`duet post-evaluate {ref.directory} --run {ref.run}`).", ""]
            continue
        measures = None
        if with_measures:
            with RunStore.open(ref.directory) as store:
                champ = select_genotype(store, ref.run, "best")
            measures = protocol_measures(champ.genotype, champ.run.config, int(posts[ref.label].seed),
                                         int(posts[ref.label].repetitions))
            measures_by_run[ref.label] = measures
        md += [describe(ref.label, summaries[ref.label], measures), "",
               _markdown_table(summaries[ref.label].drop(columns=["trials"])), ""]
        if measures is not None:
            md += ["Protocol measures (bits, Miller-Madow corrected):", "",
                   _markdown_table(measures, "{:.3f}"), ""]
    if "protocol" in figures:
        md += ["## The protocol in a four-trial sequence", "",
               "Speaker and floor sensor of both robots over the sequence E10, E01, E00, E11 "
               "(dashed: the robot that started trial 1 in the upper side; dotted: L3 on).", "",
               f"![protocol]({rel(figures['protocol'][0])})", ""]
    if interventions:
        md += ["## Interventions", "", "Success % per environment with a robot deafened (microphone reads 0), "
               "muted (speaker never sounds) or with Sc clamped.", "", f"![interventions]({rel(figures['interventions'][0])})", ""]
        for run, by_iv in interventions.items():
            import pandas as pd

            table = pd.DataFrame({label: s["success %"] for label, s in by_iv.items()}).T
            table.index.name = run
            md += [_markdown_table(table), ""]
    md += ["## Configuration", "", "```toml", config.to_toml().rstrip(), "```", ""]
    text = "\n".join(md)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    body = markdown.markdown(text, extensions=["tables", "fenced_code"])
    page = ("<!doctype html><html><head><meta charset='utf-8'><title>acoustic-duet report</title>"
            "<style>body{font-family:sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem}"
            "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
            "img{max-width:100%}pre{background:#f6f6f6;padding:0.5rem;overflow:auto}</style></head><body>"
            f"{body}</body></html>")
    html_path = out.with_suffix(".html")
    html_path.write_text(page)
    return out, html_path
