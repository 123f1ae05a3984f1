"""Entry point of the `auscult` command: thin wrappers that parse, validate, call the library and print."""

import typer

app = typer.Typer(help="auscult: constant-force robotic auscultation toolkit.", no_args_is_help=True)


@app.callback()
def main() -> None:
    """Sim-to-real toolkit for robotic auscultation with a UR5e."""
