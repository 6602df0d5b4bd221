"""The ``duet`` command line."""

from __future__ import annotations

import json
import os
import sqlite3
import sys
from pathlib import Path

import click

from .config import Config, ConfigError
from .store import READ_ONLY, StoreError


def _config(preset: str, config_file: str | None, overrides: tuple[str, ...]) -> Config:
    base = Config.from_toml(config_file) if config_file else Config.preset(preset)
    return base.with_overrides(overrides)


config_options = [
    click.option("--preset", default="paper", show_default=True, help="Named configuration preset."),
    click.option("--config", "config_file", type=click.Path(dir_okay=False), help="TOML file (overrides --preset)."),
    click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
                 help="Override one field, e.g. --set noise.motor=0.2 (repeatable)."),
]


def with_config_options(f):
    for option in reversed(config_options):
        f = option(f)
    return f


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="acoustic-duet")
def cli() -> None:
    """acoustic-duet: the evolution of acoustic communication between two robots
    (Tuci & Ampatzis, 2007)."""


@cli.command()
@click.option("--trials", default=100, show_default=True, type=click.IntRange(min=1), help="Trials per environment.")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**64 - 1), help="Random seed.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object keyed by environment.")
@with_config_options
def scripted(trials: int, seed: int, as_json: bool, preset: str, config_file: str | None, overrides: tuple[str, ...]) -> None:
    """Run the hand-written reference controller and print its success per environment."""
    from .scripted import run_scripted

    summary = run_scripted(trials, seed, _config(preset, config_file, overrides))
    if as_json:
        click.echo(json.dumps(summary, indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"Reference controller: {trials} trials per environment, seed {seed}")
    for column in ("environment", "success %", "crash", "trial-and-error", "timeout"):
        table.add_column(column, justify="right")
    for env, row in summary.items():
        table.add_row(env, f"{100 * row['success_rate']:.1f}", str(row["crash"]),
                      str(row["trial_and_error"]), str(row["timeout"]))
    Console().print(table)


@cli.command()
@click.option("--evaluations", default=200, show_default=True, type=click.IntRange(min=1),
              help="Evaluations (8 trials each) per strategy.")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**64 - 1), help="Random seed.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON list, a row per strategy.")
@with_config_options
def landscape(evaluations, seed, as_json, preset, config_file, overrides) -> None:
    """Fitness of the full protocol and of each stepping stone, played by the reference controller."""
    from .landscape import fitness_landscape

    table = fitness_landscape(evaluations, seed, _config(preset, config_file, overrides))
    if as_json:
        click.echo(json.dumps(table.to_dict(orient="records"), indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    out = Table(title=f"Fitness of each strategy: {evaluations} evaluations, seed {seed}")
    for column in ("strategy", "F", "sd", "a", "b", "c", "E10 %", "E01 %", "E00 %", "E11 %"):
        out.add_column(column, justify="left" if column == "strategy" else "right", no_wrap=True)
    for r in table.to_dict(orient="records"):
        out.add_row(r["strategy"], f"{r['F']:.3f}", f"{r['F_sd']:.3f}", *(f"{r[k]:.2f}" for k in "abc"),
                    *(f"{100 * r[f'success_{e}']:.0f}" for e in ("E10", "E01", "E00", "E11")))
    console = Console()
    if not console.is_terminal:
        console = Console(width=110)
    console.print(out)


threads_option = click.option("--threads", default=0, show_default=True, type=click.IntRange(min=0),
                              help="Worker threads (0 = every core). Results do not depend on it.")


class _Progress:
    """One rich progress bar per run: generation, best and mean fitness, speed, time left."""

    def __init__(self, runs):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.bar = Progress(
            TextColumn("[bold]{task.description}[/]"), BarColumn(), MofNCompleteColumn(),
            TextColumn("best {task.fields[best]:.3f}  mean {task.fields[mean]:.3f}"),
            TextColumn("{task.fields[speed]}"), TimeRemainingColumn(), transient=False)
        self.tasks = {}
        for r in runs:
            label = f"run {r.run} ({r.condition}, seed {r.seed})" if r.condition != "default" else f"run {r.run} (seed {r.seed})"
            self.tasks[r.run] = self.bar.add_task(label, total=r.generations, completed=min(r.done, r.generations),
                                                  best=0.0, mean=0.0, speed="")

    def __enter__(self):
        self.bar.__enter__()
        return self

    def __exit__(self, *exc):
        self.bar.__exit__(*exc)

    def __call__(self, info, stats, seconds) -> None:
        self.bar.update(self.tasks[info.run], advance=1, best=stats["best"], mean=stats["mean"],
                        speed=f"{seconds:.2f} s/gen")


def _continue(out: str, threads: int, backend: str = "local", address: str | None = None) -> None:
    from .runs import StopFlag, continue_runs
    from .store import RunStore

    with RunStore.open(out, check=True) as store:
        runs = store.runs()
    read_only = [r.run for r in runs if r.status == READ_ONLY]
    for run in read_only:
        click.echo(f"run {run} is read-only (salvaged without its checkpoint) and is not continued")
    with StopFlag().installed() as stop, _Progress([r for r in runs if r.run not in read_only]) as progress:
        finished = continue_runs(out, threads=threads, stop=stop, progress=progress, backend=backend, address=address)
    if finished:
        click.echo(f"All {'other ' if read_only else ''}runs finished; stored in {out}")
    else:
        click.echo(f"Stopped after the last complete generation; continue with: duet resume {out}")
        sys.exit(130)


@cli.command()
@with_config_options
@click.option("--generations", type=click.IntRange(min=1), help="Generations per run (default: ga.generations, 4800).")
@click.option("--runs", default=1, show_default=True, type=click.IntRange(min=1), help="Independent runs, seeds S, S+1, ...")
@click.option("--seed", default=1, show_default=True, type=click.IntRange(0, 2**63 - 1), help="Seed of the first run.")
@threads_option
@click.option("--out", type=click.Path(file_okay=False), help="Output directory (default: runs/evolve-DATE-TIME).")
def evolve(preset, config_file, overrides, generations, runs, seed, threads, out) -> None:
    """Run the genetic algorithm; every generation is stored as it completes (Ctrl-C stops
    cleanly after the current one)."""
    import time

    from .runs import create_runs

    config = _config(preset, config_file, overrides)
    if generations:
        config = config.with_updates({"ga": {"generations": generations}})
    generations = config["ga.generations"]
    out = out or time.strftime("runs/evolve-%Y%m%d-%H%M%S")
    create_runs(out, config, runs, seed, generations)
    click.echo(f"Evolving {runs} run(s) x {generations} generations into {out}")
    _continue(out, threads)


@cli.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--backend", type=click.Choice(["local", "ray"]), default="local", show_default=True)
@click.option("--address", help="Ray cluster address (default: a local Ray started on demand).")
@click.option("--out", type=click.Path(file_okay=False), help="Run store (default: runs/NAME).")
@threads_option
def experiment(file, backend, address, out, threads) -> None:
    """Run every (condition, seed) of an experiment file into one store; started again, it
    completes only what is missing."""
    from .experiment import load_experiment, register_runs
    from .runs import code_version

    exp = load_experiment(file)
    out = out or f"runs/{exp.name}"
    added = register_runs(out, exp, code_version())
    click.echo(f"experiment {exp.name}: {len(exp.conditions)} condition(s) x {len(exp.seeds)} seed(s) "
               f"x {exp.generations} generations into {out} ({len(added)} new run(s))")
    _continue(out, threads, backend, address)


@cli.command()
@click.argument("directory", type=click.Path(file_okay=False))
@threads_option
@click.option("--backend", type=click.Choice(["local", "ray"]), default="local", show_default=True)
@click.option("--address", help="Ray cluster address (with --backend ray).")
def resume(directory, threads, backend, address) -> None:
    """Continue every unfinished run in DIRECTORY, bit-identical to an uninterrupted run."""
    _continue(directory, threads, backend, address)


@cli.command()
@click.argument("directory", type=click.Path(file_okay=False))
@threads_option
@click.option("--every", default=1, show_default=True, type=click.IntRange(min=1),
              help="Check every Nth generation only.")
def verify(directory, threads, every) -> None:
    """Re-evaluate stored best genotypes with their original random keys and confirm the
    stored fitness to the bit."""
    from .runs import verify_runs

    failed = False
    for r in verify_runs(directory, threads=threads, every=every):
        if r.ok:
            click.echo(f"run {r.run}: {r.checked} generation bests re-evaluated, all identical to the bit")
        else:
            failed = True
            g, stored, again = r.mismatches[0]
            from .runs import code_version

            made_by = "" if r.code_version == code_version() else \
                f" (the run was computed by {r.code_version}, this is {code_version()})"
            click.echo(f"run {r.run}: {len(r.mismatches)} of {r.checked} differ; first at generation {g}: "
                       f"stored {stored!r}, re-evaluated {again!r}{made_by}", err=True)
    if failed:
        sys.exit(1)


@cli.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--out", required=True, type=click.Path(file_okay=False), help="Directory of the new, small store.")
@click.option("--also", "also", multiple=True, metavar="RUN:GENERATION",
              help="Keep that generation's best of that run too (repeatable), e.g. a group found after the champion.")
@click.option("--ties", type=click.Choice(["first", "last"]), default=None,
              help="Rule paper: of the generations that reach a run's highest fitness, the champion is the first "
                   "(default) or the last.")
@click.option("--rule", type=click.Choice(["paper", "reevaluated", "success"]), default="paper", show_default=True,
              help="paper: the highest fitness recorded in the run; reevaluated: of the CANDIDATES generations "
                   "with the highest recorded fitness, the best with the highest mean over REPETITIONS fresh evaluations; "
                   "success: of the paper's champion and the bests of every EVERY-th generation, the one whose worst "
                   "environment succeeds most, post-evaluated in three stages (24 x 4, the best 10 at 24 x 25, the "
                   "best 3 at 24 x 100) on seeds 11-13, apart from the reported post-evaluation's.")
@click.option("--candidates", default=50, show_default=True, type=click.IntRange(min=1),
              help="Rule reevaluated: how many leading generations compete.")
@click.option("--repetitions", default=20, show_default=True, type=click.IntRange(min=1),
              help="Rule reevaluated: evaluations of each candidate, on trials evolution never drew.")
@click.option("--pool", type=click.Choice(["leading", "whole-run"]), default="leading", show_default=True,
              help="Rule reevaluated: the candidates are the generations with the highest recorded fitness "
                   "(leading), or the paper's champion and the generations whose bests score highest over "
                   "SCREENING fresh evaluations of every generation's best (whole-run).")
@click.option("--screening", default=2, show_default=True, type=click.IntRange(min=1),
              help="Rule reevaluated, pool whole-run: evaluations of every generation's best.")
@click.option("--every", default=5, show_default=True, type=click.IntRange(min=1),
              help="Rule success: the bests of every EVERY-th generation from the run's first champion generation compete.")
@click.option("--export", "export_path", type=click.Path(dir_okay=False),
              help="Rules reevaluated and success: write every candidate's scores to this CSV.")
@threads_option
def champions(directory, out, also, ties, rule, candidates, repetitions, pool, screening, every, export_path,
              threads) -> None:
    """Copy each run's champion (and the keys that re-evaluate it) into a small store that
    post-evaluate, trace, replay and verify work on without the full history."""
    from .store import RunStore

    if rule != "paper" and ties is not None:
        raise click.BadParameter(f"applies to --rule paper only; --rule {rule} breaks ties by the earliest "
                                 "generation", param_hint="--ties")
    if rule == "paper" and export_path is not None:
        raise click.BadParameter("applies to --rule reevaluated or success only", param_hint="--export")
    if rule != "reevaluated" and pool != "leading":
        raise click.BadParameter("applies to --rule reevaluated only", param_hint="--pool")
    if export_path is not None and not os.path.isdir(os.path.dirname(os.path.abspath(export_path))):
        raise click.BadParameter(f"{export_path!r}: its folder does not exist", param_hint="--export")
    extra: dict[int, list[int]] = {}
    for item in also:
        run, _, generation = item.partition(":")
        if not (run.isdigit() and generation.isdigit()):
            raise click.BadParameter(f"{item!r}: expected RUN:GENERATION, two integers >= 0", param_hint="--also")
        extra.setdefault(int(run), []).append(int(generation))
    with RunStore.open(directory) as store:
        chosen, table = None, None
        if rule == "reevaluated":
            chosen, table = _reevaluated_champions(store, candidates, repetitions, threads,
                                                   pool.replace("-", "_"), screening)
        elif rule == "success":
            chosen, table = _champions_by_success(store, every, threads)
        copied = store.copy_champions(out, extra, ties or "first", chosen)
    if export_path is not None and table is not None:
        table.to_csv(export_path, index=False)
    click.echo(f"{len(copied)} champion(s) copied into {out}")


def _reevaluated_champions(store, candidates: int, repetitions: int, threads: int, pool: str, screening: int):
    """({run: chosen generation}, every run's table of candidates)."""
    from .selection import reevaluate_leaders

    def describe(result) -> str:
        t = result.table.set_index("generation")
        return (f"generation {result.chosen} (recorded {t.evolved_fitness[result.chosen]:.4f}, "
                f"re-evaluated {t.mean_fitness[result.chosen]:.4f}); the paper's rule keeps generation "
                f"{result.paper} (recorded {t.evolved_fitness[result.paper]:.4f}, "
                f"re-evaluated {t.mean_fitness[result.paper]:.4f})")

    return _chosen_by_rule(store, lambda run: reevaluate_leaders(store, run, candidates, repetitions, threads,
                                                                 pool, screening), describe)


def _champions_by_success(store, every: int, threads: int):
    """({run: chosen generation}, every run's table of candidates and stages)."""
    from .selection import choose_by_success

    def describe(result) -> str:
        last = result.table[result.table.stage == result.table.stage.max()].set_index("generation")
        return (f"generation {result.chosen} (worst environment {last.worst[result.chosen]:.1f} %, "
                f"mean {last['mean'][result.chosen]:.1f} % at the last stage); the paper's rule keeps generation "
                f"{result.paper}")

    return _chosen_by_rule(store, lambda run: choose_by_success(store, run, every, threads=threads), describe)


def _chosen_by_rule(store, choose, describe):
    """Each finished run's champion by a rule (``choose(run)`` gives a result with ``chosen`` and
    ``table``, ``describe(result)`` its line): ({run: generation}, the runs' tables joined)."""
    import pandas as pd

    chosen, tables = {}, []
    for info in store.runs():
        if not info.done:
            continue
        result = choose(info.run)
        click.echo(f"run {info.run}: {describe(result)}")
        chosen[info.run] = result.chosen
        tables.append(result.table)
    return chosen, (pd.concat(tables) if tables else None)


@cli.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--out", required=True, type=click.Path(file_okay=False), help="Directory of the new store.")
def salvage(directory, out) -> None:
    """Copy everything still readable in a damaged store (runs, intact generations, each run's
    checkpoint, complete post-evaluations) into a new store; the damaged one is left as it is."""
    from .salvage import salvage_store

    for line in salvage_store(directory, out).lines():
        click.echo(line)


@cli.command("config")
@with_config_options
def show_config(preset, config_file, overrides) -> None:
    """Print the full resolved configuration as commented TOML."""
    click.echo(_config(preset, config_file, overrides).to_toml(), nl=False)


@cli.command()
@click.argument("directory", type=click.Path(file_okay=False))
@click.option("--format", "fmt", type=click.Choice(["csv", "parquet"]), default="csv", show_default=True)
@click.option("--out", type=click.Path(file_okay=False), help="Where to write (default: DIRECTORY/export).")
def export(directory, fmt, out) -> None:
    """Write the store's tables (runs, generations with best genotypes) as CSV or Parquet."""
    from pathlib import Path

    from .store import RunStore

    target = Path(out or Path(directory) / "export")
    target.mkdir(parents=True, exist_ok=True)
    with RunStore.open(directory) as store:
        for name in ("runs", "generations"):
            frame = store.table(name)
            path = target / f"{name}.{fmt}"
            if fmt == "csv":
                frame.to_csv(path, index=False)
            else:
                frame.to_parquet(path, index=False)
            click.echo(f"{path}: {len(frame)} rows")


run_option = click.option("--run", "run", default=0, show_default=True, type=click.IntRange(min=0), help="Run number in the store.")
genotype_option = click.option("--genotype", "which", default="best", show_default=True,
                               help="best (the highest fitness over the run, first generation to reach it), "
                                    "latest-best (the last generation to reach it), last, or a generation number.")
role = click.Choice(["lower", "upper", "both"])
protocol_run_option = click.option("--protocol-run", default=None, type=click.IntRange(min=0),
                                   help="Run whose champion the protocol figure traces (default: the one that succeeds most).")
protocol_genotype_option = click.option("--protocol-genotype", default="best", show_default=True,
                                        help="Which of that run's genotypes the protocol figure traces: best, latest-best, last, or a "
                                             "generation number.")


def _sequence(text: str) -> list[str]:
    from .simulation import ENVIRONMENTS

    envs = [e.strip() for e in text.split(",") if e.strip()]
    bad = [e for e in envs if e not in ENVIRONMENTS]
    if bad or not envs:
        raise click.BadParameter(f"{text!r}: expected a comma-separated list of {', '.join(ENVIRONMENTS)}",
                                 param_hint="--sequence")
    return envs


@cli.command("post-evaluate")
@click.argument("directory", type=click.Path(file_okay=False))
@run_option
@genotype_option
@click.option("--repetitions", default=100, show_default=True, type=click.IntRange(min=1),
              help="Evaluations per order (24 orders x repetitions x 4 trials).")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**63 - 1))
@threads_option
@click.option("--deafen", type=role, help="Microphone of that robot reads 0 (by the side it starts each trial in).")
@click.option("--mute", type=role, help="Speaker of that robot never sounds.")
@click.option("--clamp-sc", type=click.Choice(["0", "1"]), help="Force Sc to this value in both robots.")
@click.option("--export", "export_path", type=click.Path(dir_okay=False), help="Also write the summary table (CSV).")
def post_evaluate_cmd(directory, run, which, repetitions, seed, threads, deafen, mute, clamp_sc, export_path) -> None:
    """Post-evaluate a run's genotype as the paper did; store every trial and print the table."""
    from .analysis import run_post_evaluation
    from .post import Intervention

    iv = Intervention(deafen, mute, None if clamp_sc is None else int(clamp_sc))
    post, trials, summary = run_post_evaluation(directory, run, which, repetitions, seed, threads, iv)
    click.echo(f"post-evaluation {post} of run {run} ({which} genotype, intervention {iv.label}): "
               f"{len(trials)} trials")
    click.echo(summary.round(1).to_string())
    if export_path:
        summary.to_csv(export_path)
        click.echo(f"summary written to {export_path}")


@cli.command()
@click.argument("directories", nargs=-1, required=True, type=click.Path(file_okay=False))
@click.option("--repetitions", default=10, show_default=True, type=click.IntRange(min=1),
              help="Evaluations per order in each champion's post-evaluation (24 orders x repetitions x 4 trials).")
@click.option("--every", default=50, show_default=True, type=click.IntRange(min=1),
              help="Look for the first two-way group among every N-th generation's best.")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**63 - 1))
@threads_option
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Also write the per-run table (CSV) and, beside it, the per-condition table (.conditions.csv).")
def screen(directories, repetitions, every, seed, threads, out) -> None:
    """Classify every run's champion: two-way (>= 90 % in all four environments), both rotations
    (>= 50 % in all four), one rotation or none; and when a two-way group first appeared."""
    import pandas as pd

    from .screen import condition_table, screen_store

    runs = [r for d in directories for r in screen_store(d, repetitions, every, seed, threads)]
    if not runs:
        raise click.ClickException("no run in these stores has a stored generation yet")
    per_run = pd.DataFrame([r.row() for r in runs])
    table = condition_table(runs)
    click.echo(per_run.to_string(index=False))
    click.echo()
    click.echo(table.to_string(index=False))
    if out:
        per_run.to_csv(out, index=False)
        table.to_csv(str(Path(out).with_suffix("")) + ".conditions.csv", index=False)
        click.echo(f"tables written to {out}")


@cli.command()
@click.argument("directory", type=click.Path(file_okay=False))
@run_option
@genotype_option
@click.option("--sequence", default="E10,E01,E00,E11", show_default=True, help="Environments of the four trials.")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**63 - 1))
@click.option("--out", default="trace.csv", show_default=True, type=click.Path(dir_okay=False),
              help="Output file: .csv or .parquet.")
def trace(directory, run, which, sequence, seed, out) -> None:
    """Write the per-cycle trace of one evaluation of a run's genotype."""
    from .analysis import trace_champion

    if not out.endswith((".csv", ".parquet")):
        raise click.BadParameter(f"{out!r}: expected a .csv or .parquet file", param_hint="--out")
    champ, frame, trials, _ = trace_champion(directory, run, which, _sequence(sequence), seed)
    if out.endswith(".csv"):
        frame.to_csv(out, index=False)
    else:
        frame.to_parquet(out, index=False)
    outcomes = ", ".join(f"{t.environment} {t.outcome}" for t in trials.itertuples())
    click.echo(f"{out}: {len(frame)} cycles of run {run}'s genotype from generation {champ.generation} ({outcomes})")


@cli.command()
@click.argument("directories", nargs=-1, required=True, type=click.Path(file_okay=False))
@click.option("--out", default="figures", show_default=True, type=click.Path(file_okay=False))
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**63 - 1), help="Seed of the traced sequence.")
@protocol_run_option
@protocol_genotype_option
def figures(directories, out, seed, protocol_run, protocol_genotype) -> None:
    """Draw the paper's figures (PNG, SVG and the CSV behind each) from stored runs."""
    from .report import make_figures

    for name, paths in make_figures(list(directories), out, seed, protocol_run, protocol_genotype).items():
        click.echo(f"{name}: {', '.join(str(p) for p in paths)}")


@cli.command()
@click.argument("directories", nargs=-1, required=True, type=click.Path(file_okay=False))
@click.option("--out", default="report.md", show_default=True, type=click.Path(dir_okay=False))
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**63 - 1))
@protocol_run_option
@protocol_genotype_option
def report(directories, out, seed, protocol_run, protocol_genotype) -> None:
    """Write one Markdown and HTML report: configuration, runs, tables, figures, protocol
    measures, interventions and what each run's best group does."""
    from .report import make_report

    md, page = make_report(list(directories), out, seed, protocol_run=protocol_run,
                           protocol_genotype=protocol_genotype)
    click.echo(f"{md}\n{page}")


def _replay_source(directory, trace_file, run, which, sequence, seed):
    """The replay data of a stored run's genotype, or of a trace file written by duet trace."""
    import pandas as pd

    from .analysis import trace_champion
    from .replay import replay_data

    if trace_file:
        frame = pd.read_parquet(trace_file) if str(trace_file).endswith(".parquet") else pd.read_csv(trace_file)
        needed = {"trial", "environment", "outcome", "r0_x", "r1_x", "door_angle", "L3"}
        if not needed <= set(frame.columns):
            raise click.BadParameter(f"{trace_file!r} is not a trace written by duet trace", param_hint="--trace")
        return replay_data(frame, title=f"trace {trace_file}")
    if not directory:
        raise click.UsageError("give a run store DIRECTORY or --trace FILE")
    champ, frame, trials, _ = trace_champion(directory, run, which, _sequence(sequence), seed)
    title = f"{directory}: run {run} (seed {champ.run.seed}), genotype of generation {champ.generation}, seed {seed}"
    return replay_data(frame, trials, champ.run.config, title)


replay_options = [
    click.argument("directory", required=False, type=click.Path(file_okay=False)),
    click.option("--trace", "trace_file", type=click.Path(exists=True, dir_okay=False),
                 help="Replay a trace file from duet trace instead of a stored run."),
    run_option, genotype_option,
    click.option("--sequence", default="E10,E01,E00,E11", show_default=True, help="Environments of the four trials."),
    click.option("--seed", default=0, show_default=True, type=click.IntRange(0, 2**63 - 1)),
]


def with_replay_options(f):
    for option in reversed(replay_options):
        f = option(f)
    return f


@cli.command()
@with_replay_options
@click.option("--out", default="replay.html", show_default=True, type=click.Path(dir_okay=False))
def replay(directory, trace_file, run, which, sequence, seed, out) -> None:
    """Write a self-contained HTML replay of an evaluation (open it in any browser)."""
    from .replay import write_html

    path = write_html(_replay_source(directory, trace_file, run, which, sequence, seed), out)
    click.echo(f"{path}")


@cli.command()
@with_replay_options
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="FILE.gif or FILE.mp4")
@click.option("--fps", default=20, show_default=True, type=click.IntRange(1, 120))
@click.option("--speed", default=5.0, show_default=True, type=click.FloatRange(min=0.01),
              help="Simulated seconds per second of movie.")
def movie(directory, trace_file, run, which, sequence, seed, out, fps, speed) -> None:
    """Render the replay as a GIF (Pillow) or MP4 (ffmpeg) movie."""
    from .replay import write_movie

    if not out.lower().endswith((".gif", ".mp4")):
        raise click.BadParameter(f"{out!r}: expected a .gif or .mp4 file", param_hint="--out")
    path, frames = write_movie(_replay_source(directory, trace_file, run, which, sequence, seed), out, fps, speed)
    click.echo(f"{path}: {frames} frames at {fps} fps")


@cli.command()
@click.option("--threads", default=0, show_default=True, type=click.IntRange(min=0),
              help="Threads for the parallel measurement (0 = every core).")
@click.option("--generations", default=3, show_default=True, type=click.IntRange(min=1),
              help="Generations of the bench population evaluated per measurement.")
@click.option("--repeats", default=3, show_default=True, type=click.IntRange(min=1),
              help="Measurements of each kind; the median is reported (the machine may be shared).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench(threads, generations, repeats, as_json) -> None:
    """Measure simulation speed, scaling and memory; project the full 10 x 4800 experiment."""
    from .bench import run_bench

    r = run_bench(threads, generations, repeats)
    if as_json:
        click.echo(json.dumps(r, indent=2))
        return
    click.echo(f"evaluation loop compiled for:  {r['vector_path']}")
    click.echo(f"robot-cycles/s, 1 thread:      {r['robot_cycles_per_second_1_thread']:,.0f}")
    click.echo(f"robot-cycles/s, {r['threads']} threads:     {r['robot_cycles_per_second_all_threads']:,.0f}"
               f"  (x{r['scaling']:.2f})")
    click.echo(f"robot-cycles/s, {r['threads']} runs at once:  {r['robot_cycles_per_second_runs_side_by_side']:,.0f}"
               f"  (x{r['scaling_runs_side_by_side']:.2f})")
    click.echo(f"seconds per generation:        {r['seconds_per_generation']:.4f}"
               f"  ({r['mean_cycles_per_trial']:.0f} cycles per trial)")
    click.echo(f"peak RSS of duet evolve:       {r['peak_rss_mb']:.1f} MB")
    click.echo(f"projected 10 x 4800 run:       {r['projected_full_experiment_seconds'] / 60:.1f} min")


@cli.command("bench-env")
@click.option("--sizes", default="1,64,1024", show_default=True, help="Numbers of worlds of the VectorEnv, comma-separated.")
@click.option("--seconds", default=2.0, show_default=True, type=click.FloatRange(min=0.1),
              help="Seconds per measurement.")
@click.option("--repeats", default=3, show_default=True, type=click.IntRange(min=1),
              help="Measurements of each kind; the median is reported (the machine may be shared).")
@click.option("--threads", default=0, show_default=True, type=click.IntRange(min=0),
              help="Threads of the VectorEnv (0 = every core).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench_env(sizes, seconds, repeats, threads, as_json) -> None:
    """Robot-steps per second of the VectorEnv against a Python loop of Simulation.step."""
    from .bench import run_env_bench

    try:
        counts = tuple(int(s) for s in sizes.split(","))
    except ValueError:
        raise click.BadParameter(f"{sizes!r}: expected numbers of worlds such as 1,64,1024", param_hint="--sizes")
    if not counts or min(counts) < 1:
        raise click.BadParameter(f"{sizes!r}: every size must be at least 1", param_hint="--sizes")
    r = run_env_bench(counts, seconds, repeats, threads)
    if as_json:
        click.echo(json.dumps(r, indent=2))
        return
    click.echo(f"compiled for {r['vector_path']}, {r['threads']} threads")
    click.echo(f"Simulation.step loop:          {r['robot_steps_per_second_simulation_loop']:>12,.0f} robot-steps/s")
    for n, v in r["vector_env"].items():
        click.echo(f"VectorEnv, {n:>5} worlds:       {v['robot_steps_per_second']:>12,.0f} robot-steps/s"
                   f"  (x{v['times_simulation_loop']:.1f})")
    click.echo(f"evaluation loop, 1 thread:     {r['robot_cycles_per_second_evaluation_1_thread']:>12,.0f} robot-cycles/s"
               "  (the machine's speed at the moment)")


def main() -> None:
    from . import _core

    problem = _core.simd_setting_problem()
    if problem:
        click.echo(f"Error: {problem}", err=True)
        sys.exit(2)
    try:
        cli(standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("Aborted.", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        click.echo(f"Error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except (ConfigError, StoreError, ValueError, sqlite3.Error) as exc:
        click.echo(f"Error: {exc}", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        click.echo("Interrupted.", err=True)
        sys.exit(130)
