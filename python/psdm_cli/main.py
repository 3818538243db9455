"""The ``psdm`` Typer application: thin commands over the psdm package."""

from __future__ import annotations

import sys
import warnings

import typer
import typer.core

import psdm
from psdm_cli import commands

_display_type = typer.core.TyperOption.display_type_rich


def _no_type_on_flags(self: typer.core.TyperOption, ctx: typer.Context) -> str | None:
    """A flag takes no value, so its help row names no type (Typer prints "<bool>")."""
    return None if self.is_flag else _display_type(self, ctx)


typer.core.TyperOption.display_type_rich = _no_type_on_flags  # type: ignore[method-assign,assignment]


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:  # type: ignore[no-untyped-def]
    """psdm's warnings (a cache entry trained again, say) as one line on stderr, as
    the errors are, not Python's two lines with the source of the call."""
    print(f"psdm: warning: {category.__name__}: {message}", file=sys.stderr if file is None else file)


warnings.showwarning = _one_line_warning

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
app.command()(commands.arenas)
app.command()(commands.record)
app.command()(commands.train)
app.command()(commands.navigate)
app.command(name="eval")(commands.evaluate)
app.command()(commands.show)
