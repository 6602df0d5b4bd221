"""The ``duet`` command line."""

from __future__ import annotations

import json
import sys

import click

from .config import Config, ConfigError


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


def main() -> None:
    try:
        cli(standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("Aborted.", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        click.echo(f"Error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except (ConfigError, ValueError) as exc:
        click.echo(f"Error: {exc}", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        click.echo("Interrupted.", err=True)
        sys.exit(130)
