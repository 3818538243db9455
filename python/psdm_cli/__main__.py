"""Allows ``python -m psdm_cli``."""

from psdm_cli.main import app

app()
