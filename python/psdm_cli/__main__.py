"""Allows ``python -m psdm_cli``."""

from psdm_cli.entry import main

main()
