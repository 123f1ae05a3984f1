"""`auscult replay`: how far the twin's command path, as a robot description configures it, predicts a logged run."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from auscult.cli.app import app, user_errors
from auscult.errors import ConfigError


@app.command("replay")
@user_errors
def replay(
    run: Annotated[Path, typer.Argument(metavar="RUN.mcap", help="The MCAP log of an `auscult deploy --record` run.")],
    robot: Annotated[str, typer.Option(help="Robot name or description YAML whose command path predicts the run "
                                       "(control.command_latency_s, servo_model, state_latency_s).")] = "ur5e",
    stiffness: Annotated[float | None, typer.Option(help="Chest stiffness \\[N/m] for the force prediction: required "
                                                    "for a real arm's run, fitted to the twin's truth in a dry "
                                                    "run's when not given.")] = None,
    json_out: Annotated[Path | None, typer.Option("--json", help="Write every figure as JSON here.")] = None,
    plot: Annotated[Path | None, typer.Option(help="Write a PNG here: logged vs predicted flange z \\[mm], their "
                                              "difference and the force \\[N].")] = None,
) -> None:
    """Run a deploy run's logged joint commands through the simulator's command path and report how far the
    predicted flange motion (RMS and max, mm) and force (RMS, N) are from the logged ones: the twin's fidelity on
    this arm."""
    from auscult.deploy.replay import format_replay, replay_run, write_plot
    from auscult.robots import load_robot

    for option, path in (("--json", json_out), ("--plot", plot)):
        if path is not None and not path.parent.is_dir():
            raise ConfigError(f"{option} {path}: folder {path.parent} does not exist")
    result = replay_run(run, load_robot(robot), stiffness)
    typer.echo(format_replay(result, run))
    if json_out is not None:
        try:
            json_out.write_text(json.dumps({"run": str(run), **result.figures()}, indent=2) + "\n", encoding="utf-8")
        except OSError as exc:
            raise ConfigError(f"--json {json_out}: cannot write ({exc.strerror or exc})") from None
        typer.echo(f"wrote {json_out}")
    if plot is not None:
        write_plot(result, plot)
        typer.echo(f"wrote {plot}")
