"""The ``psdm`` Typer application."""

from __future__ import annotations

import typer

import psdm

app = typer.Typer(
    name="psdm",
    help="Learn robot navigation from demonstration with a predictive sparse distributed memory.",
    no_args_is_help=True,
    add_completion=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"psdm {psdm.__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """psdm: sparse distributed memories, a simulated robot, and the seed's experiments."""


@app.command()
def info() -> None:
    """Print the version, the model format version and the memories' defaults."""
    typer.echo(f"psdm {psdm.__version__} (model format {psdm.FORMAT_VERSION})")
    for key, value in psdm.DEFAULTS.items():
        typer.echo(f"  {key} = {value}")
