"""The ``swarm-env`` command: run one episode, or a thesis sweep."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(add_completion=False, help="Simulate the thesis's e-puck swarms.")

SCENARIOS = {"wander": "Wander-v0", "foraging": "Foraging-v0", "transport": "Transport-v0"}


@app.command()
def run(
    scenario: Annotated[str, typer.Argument(help="wander, foraging or transport")],
    robots: Annotated[int | None, typer.Option(help="swarm size (default: the preset's)")] = None,
    seed: Annotated[int, typer.Option()] = 0,
    max_time: Annotated[float | None, typer.Option(help="time cap, simulated seconds")] = None,
    gif: Annotated[Path | None, typer.Option(help="write an animated GIF of the run here")] = None,
) -> None:
    """Run one episode with the thesis's controllers and print its metrics."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    from swarm_env.errors import ConfigError
    from swarm_env.registry import scenario_config
    from train.episode import run_episode

    if scenario not in SCENARIOS:
        raise typer.BadParameter(f"scenario={scenario!r} is not allowed: one of {sorted(SCENARIOS)}")
    overrides = {k: v for k, v in {"n_robots": robots, "max_time": max_time}.items() if v is not None}
    try:
        config = scenario_config(SCENARIOS[scenario], **overrides)
    except ConfigError as error:
        raise typer.BadParameter(str(error)) from error
    result = run_episode(config, seed, frame_every=8 if gif else 0)
    r = result.run
    typer.echo(f"{scenario}, {r['n_robots']} robots, seed {seed}: {r['outcome']} at {r['time_s']:.1f} s "
               f"({r['objects_delivered']} objects delivered; {r['wall_s']:.1f} s wall)")
    typer.echo(f"{'robot':>5} {'distance m':>11} {'GPS distance m':>15} {'energy J':>9}")
    for row in result.robots:
        typer.echo(
            f"{row['robot']:>5} {row['distance_m']:>11.2f} {row['gps_distance_m']:>15.2f} {row['energy_j']:>9.1f}"
        )
    typer.echo(f"{'swarm':>5} {r['distance_swarm_m']:>11.2f} {r['gps_distance_swarm_m']:>15.2f} "
               f"{r['energy_swarm_j']:>9.1f}")
    typer.echo("delivery times s: " + ", ".join(f"{t:.1f}" for t in r["delivery_times_s"]))
    if gif:
        import imageio.v3 as iio

        iio.imwrite(gif, result.frames, duration=int(1000 * 8 * config.dt / 4), loop=0)
        typer.echo(f"GIF: {gif} ({len(result.frames)} frames)")


@app.command()
def experiment(
    name: Annotated[str, typer.Argument(help="chapter4 or chapter6")],
    out: Annotated[Path, typer.Option(help="folder for the Parquet results")] = Path("results"),
    backend: Annotated[str, typer.Option(help="local (worker processes) or ray")] = "local",
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    address: Annotated[str | None, typer.Option(help="Ray cluster address (default: RAY_ADDRESS or local)")] = None,
    seeds: Annotated[int | None, typer.Option(help="run only the first N seeds")] = None,
) -> None:
    """Run (or resume) a thesis sweep and print our table beside the thesis's."""
    import dataclasses

    from train.experiment import run_experiment
    from train.presets import PRESETS, THESIS_TABLES
    from train.report import compare, markdown

    if name not in PRESETS:
        raise typer.BadParameter(f"name={name!r} is not allowed: one of {sorted(PRESETS)}")
    preset = PRESETS[name]
    if seeds is not None:
        preset = dataclasses.replace(preset, seeds=preset.seeds[:seeds])
    store = run_experiment(preset, out, backend=backend, workers=workers, ray_address=address)
    runs = store.runs()
    keys = {task.key for task in preset.tasks()}
    runs = runs[runs["key"].isin(keys)]
    typer.echo(markdown(compare(runs, THESIS_TABLES[name])))
    typer.echo(f"wall time of the runs: {runs['wall_s'].sum():.0f} s of compute")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
