"""The psdm command line (Typer): thin commands over the psdm package."""
