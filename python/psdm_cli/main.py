"""The ``psdm`` Typer application: thin commands over the psdm package."""

from __future__ import annotations

import typer

import psdm
from psdm_cli import commands

app = typer.Typer(
    name="psdm",
    help="Learn robot navigation from demonstration with a predictive sparse distributed memory.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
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


app.command()(commands.info)
app.command()(commands.record)
app.command()(commands.train)
app.command()(commands.navigate)
app.command(name="eval")(commands.evaluate)
app.command()(commands.show)
