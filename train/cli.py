"""The ``swarm-env`` command: run one episode, or a thesis sweep."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    import pandas as pd

    from swarm_env.train.experiment import Experiment, ResultStore

app = typer.Typer(add_completion=False, help="Simulate the thesis's e-puck swarms.")
PRESET_HELP = ("a preset: chapter4 to chapter8, detection or diagnosis, or a variant such as chapter7_braked "
               "or chapter8_witness (train/presets.py lists them)")

def _version(show: bool) -> None:
    if show:
        from importlib.metadata import version

        typer.echo(f"swarm-env {version('swarm-env')}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="print the version and exit")] = False,
) -> None:
    """Simulate the thesis's e-puck swarms."""


STARTS = ("layout", "random")


@app.command()
def run(
    scenario: Annotated[str, typer.Argument(
        help="a scenario by name: wander, foraging, transport, or any other that swarm_env/tasks/ declares")],
    robots: Annotated[int | None, typer.Option(help="swarm size (default: the preset's)")] = None,
    seed: Annotated[int, typer.Option()] = 0,
    max_time: Annotated[float | None, typer.Option(help="time cap, simulated seconds")] = None,
    gif: Annotated[Path | None, typer.Option(help="write an animated GIF of the run here")] = None,
    faults: Annotated[int, typer.Option(help="K random robots get a fault (the thesis's GPS fault by default)")] = 0,
    fault_type: Annotated[
        str,
        typer.Option(help="DEVICE, DEVICE:MODE or DEVICE:module:Class (a fault model), e.g. gps:bias, compass:stuck"),
    ] = "gps",
    onset: Annotated[str, typer.Option(help="fault onset: T (fixed, s), uniform:T or exponential:MTBF")] = "0",
    recovery: Annotated[
        str | None, typer.Option(help="none, shutdown, push, tandem, bridge or remove (turns the detector on)")
    ] = None,
    radio_range: Annotated[float | None, typer.Option(help="radio range, m (the chapter-5 presets use 2.2)")] = None,
    track_alone: Annotated[
        bool, typer.Option(help="a jumping broadcast track convicts with no third robot (not in the thesis; "
                                "turns the detector on)")
    ] = False,
    detector: Annotated[
        str | None, typer.Option(help="a detector of one's own, module:Class, in place of the thesis's (turns it on)")
    ] = None,
    mitigation: Annotated[
        str | None, typer.Option(help="a push-aside of one's own: module:Class, or a trained policy's .npz or "
                                      ".zip (with --recovery push)")
    ] = None,
    wander: Annotated[
        str | None, typer.Option(help="the controllers' wander slot: a trained policy's .npz or .zip, or "
                                      "module:Class (default: Braitenberg)")
    ] = None,
    starts: Annotated[str, typer.Option(
        help="layout (the thesis's start positions, which hold 20 robots) or random (non-overlapping random "
             "poses from the seed, for any swarm that fits)")] = "layout",
    set_: Annotated[list[str] | None, typer.Option(
        "--set", help="override any config field, KEY=VALUE or SECTION.FIELD=VALUE (repeatable), e.g. "
                      "--set radio.range=0.4 --set detector.recovery=push")] = None,
) -> None:
    """Run one episode with the thesis's controllers and print its metrics (and detection events, with faults)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    from swarm_env.errors import ConfigError
    from swarm_env.registry import scenario_config
    from swarm_env.tasks import SCENARIOS
    from swarm_env.train.episode import run_episode
    from swarm_env.train.overrides import merge, parse_sets

    ids = {found.name: env_id for env_id, found in SCENARIOS.items()}
    if scenario not in ids:
        raise typer.BadParameter(f"scenario={scenario!r} is not allowed: one of {sorted(ids)}")
    if starts not in STARTS:
        raise typer.BadParameter(f"--starts={starts!r} is not allowed: one of {STARTS}")
    overrides = {k: v for k, v in {"n_robots": robots, "max_time": max_time, "wander": wander}.items()
                 if v is not None}
    if starts == "random":
        overrides["starts"] = None
    try:
        spec = fault_spec(faults, fault_type, onset)
        if faults:
            overrides["faults"] = [spec]
        if radio_range is not None:
            overrides["radio"] = {"range": radio_range}
        if faults or recovery is not None or track_alone or detector or mitigation:
            overrides["detector"] = {
                "recovery": recovery or "shutdown", "track_alone": track_alone,
                "implementation": detector, "mitigation": mitigation,
            }
        config = scenario_config(ids[scenario], **merge(overrides, parse_sets(set_ or [])))
    except ConfigError as error:
        raise typer.BadParameter(str(error)) from error
    if not compiled_before():
        typer.echo("compiling the simulator's kernels: the first run on a machine takes about half a minute more")
    result = run_episode(config, seed, frame_every=8 if gif else 0, progress=True)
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
    if config.detector is not None:
        _print_detection(result)
    if gif:
        import imageio.v3 as iio

        typer.echo(f"writing the GIF ({len(result.frames)} frames)...")
        iio.imwrite(gif, result.frames, duration=int(1000 * 8 * config.dt / 4), loop=0)
        typer.echo(f"GIF: {gif} ({len(result.frames)} frames)")


def compiled_before() -> bool:
    """Whether numba's cache already holds kernels of this install (its index files sit beside the sources)."""
    import swarm_env

    return any(Path(swarm_env.__file__).parent.glob("**/__pycache__/*.nbi"))


def fault_spec(count: int, fault_type: str, onset: str) -> dict[str, object]:
    """A fault spec (as a dict) from the ``run`` options; bad values raise ConfigError naming the option,
    also when ``count`` is 0 (so a mistyped option never passes unnoticed)."""
    from swarm_env import plugins
    from swarm_env.errors import ConfigError
    from swarm_env.faults import MODES, ONSETS, FaultSpec

    if count < 0:
        raise ConfigError("--faults", count, "a number of faulty robots >= 0")
    device, _, mode = fault_type.partition(":")
    if device not in MODES:
        raise ConfigError("--fault-type", fault_type, f"DEVICE[:MODE] with DEVICE one of {tuple(MODES)}")
    mode = mode or next(iter(MODES[device]))
    if mode not in MODES[device] and not plugins.is_path(mode):
        raise ConfigError("--fault-type", fault_type, f"{device}:MODE with MODE one of {tuple(MODES[device])}, "
                          "or DEVICE:module:Class")
    kind, _, value = onset.rpartition(":")
    kind = kind or "fixed"
    try:
        onset_time = float(value)
    except ValueError as error:
        raise ConfigError("--onset", onset, "T, uniform:T or exponential:MTBF (seconds)") from error
    if kind not in ONSETS:
        raise ConfigError("--onset", onset, f"T, uniform:T or exponential:MTBF (seconds); kinds {ONSETS}")
    spec = {"device": device, "mode": mode, "count": count, "onset": kind, "onset_time": onset_time}
    FaultSpec(**{**spec, "count": max(count, 1)})
    return spec


PUSH_ENDS = {"wall": "the mitigator reached the wall", "stall": "it stalled", "timeout": "it timed out",
             "stopped": "the mitigator stopped", "released": "the policy let go"}
"""How ``run`` words each reason a push job ends (``recovery.END_REASONS``): a job that ends at the wall
may have lost its robot on the way, which the wall gap beside it tells."""


def _print_detection(result: object) -> None:
    import json

    from swarm_env.train.detection import PUSHED_TO_WALL

    run = result.run
    for event in json.loads(run["events"]):
        if event["kind"] != "suspicion":
            device = f" ({event['device']})" if event["device"] else ""
            who = f"robot {event['robot']:>3} by {event['by']:>3}"
            typer.echo(f"{event['time']:8.2f} s  {event['kind']:<14} {who}{device}")
    typer.echo(
        f"faults: {run['faults_detected']}/{run['faults_active']} detected, {run['faults_shut_down']} shut down, "
        f"{run['diagnoses_correct']} diagnosed correctly; false announcements {run['false_announcements']} "
        f"({run['false_per_robot_hour']:.3f} per robot-hour)"
    )
    if run["pushes_ended"]:
        typer.echo(f"push jobs ended: {run['pushes_ended']}; {run['pushes_to_wall']} left their robot within "
                   f"{PUSHED_TO_WALL:g} m of a wall")
    for name in ("suspicion_latency_s", "announcement_latency_s", "shutdown_latency_s"):
        values = ", ".join(f"{v:.2f}" for v in run[name])
        typer.echo(f"{name.replace('_', ' ')}: {values or '-'}")
    for row in result.robots:
        if row["fault_device"]:
            typer.echo(
                f"robot {row['robot']}: {row['fault_device']}:{row['fault_mode']} from {row['fault_onset_s']:.1f} s, "
                f"diagnosed {row['diagnosis'] or '-'}, GPS distance {row['gps_distance_m']:.1f} m "
                f"against {row['distance_m']:.1f} m true"
                + ("" if math.isnan(row["push_end_s"]) else f", pushed to {row['push_wall_gap_m']:.2f} m from a wall"
                   f" (push job ended: {PUSH_ENDS.get(row['push_end_reason'], '-')})")
            )


@app.command()
def experiment(
    name: Annotated[str, typer.Argument(help=PRESET_HELP)],
    out: Annotated[Path, typer.Option(help="folder for the Parquet results")] = Path("results"),
    backend: Annotated[str, typer.Option(help="local (worker processes) or ray")] = "local",
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    address: Annotated[str | None, typer.Option(help="Ray cluster address (default: RAY_ADDRESS or local)")] = None,
    seeds: Annotated[int | None, typer.Option(
        help="run seeds 0 to N-1 instead of the preset's (fewer, or more to extend a sweep on disk)")] = None,
) -> None:
    """Run (or resume) a thesis sweep and print our table beside the thesis's."""
    from swarm_env.train.experiment import run_experiment

    preset = _preset(name, seeds)
    store = run_experiment(preset, out, backend=backend, workers=workers, ray_address=address)
    _print_tables(name, preset, store, out)


@app.command()
def reproduce(
    seeds: Annotated[int | None, typer.Option(help="seeds 0 to N-1 per condition (default: the thesis's 10)")] = None,
    quick: Annotated[bool, typer.Option(
        help="a quick look: 2 seeds per condition, every run capped at 1200 s (weak evidence)")] = False,
    out: Annotated[Path, typer.Option(help="folder for the Parquet results and the report")] = Path("results"),
    backend: Annotated[str, typer.Option(help="local (worker processes) or ray")] = "local",
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    address: Annotated[str | None, typer.Option(help="Ray cluster address (default: RAY_ADDRESS or local)")] = None,
    variants: Annotated[str, typer.Option(
        help="comma-separated variant presets to run too, whose verdicts the claims table gives beside the "
        "default's (for example chapter7_detent,chapter7_detected)")] = "",
) -> None:
    """Run (or resume) every chapter's sweep, then write one report, Markdown and HTML, that opens with a
    verdict on each of the thesis's orderings."""
    from swarm_env.errors import ConfigError
    from swarm_env.train.reproduce import chapter_presets, collect, film, reliability_figure, run_chapters, write_report

    try:
        presets = chapter_presets(seeds, quick, tuple(name for name in variants.split(",") if name))
    except ConfigError as error:
        raise typer.BadParameter(str(error)) from error
    run_chapters(presets, out, backend=backend, workers=workers, ray_address=address)
    md_path, html_path = write_report(collect(presets, out), out, film(presets, out), reliability_figure(out))
    typer.echo(f"report: {html_path} (and {md_path})")


@app.command()
def report(
    name: Annotated[str, typer.Argument(help=PRESET_HELP)],
    out: Annotated[Path, typer.Option(help="folder for the Parquet results")] = Path("results"),
    seeds: Annotated[int | None, typer.Option(
        help="report seeds 0 to N-1 instead of the preset's, in the tables and the orderings")] = None,
    plot: Annotated[Path | None, typer.Option(
        help="also write box plots of the completion times beside the thesis's means to this file "
        "(.png, .svg or .pdf; needs the plots extra)")] = None,
) -> None:
    """Print the tables of a sweep from the results on disk, running nothing (a sweep may be unfinished)."""
    from swarm_env.errors import ConfigError
    from swarm_env.train.experiment import ResultStore
    from swarm_env.train.plots import check_path

    preset = _preset(name, seeds)
    if plot is not None:
        try:
            check_path(plot)
        except ConfigError as error:
            raise typer.BadParameter(str(error)) from error
    folder = out / preset.name
    if not (folder / "runs").is_dir():
        raise typer.BadParameter(f"out={str(out)!r} is not allowed: it has no results for {name} ({folder}); "
                                 f"run `swarm-env experiment {name} --out {out}` first")
    runs = _print_tables(name, preset, ResultStore(folder), out)
    if plot is not None and len(runs):
        _plot(name, preset, runs, plot)


def _plot(name: str, preset: Experiment, runs: pd.DataFrame, path: Path) -> None:
    from swarm_env.errors import ConfigError
    from swarm_env.train.sweep_tables import plot_sweep

    try:
        typer.echo(plot_sweep(name, preset, runs, path))
    except ConfigError as error:
        raise typer.BadParameter(str(error)) from error


def _preset(name: str, seeds: int | None) -> Experiment:
    import dataclasses

    from swarm_env.train.presets import PRESETS

    if name not in PRESETS:
        raise typer.BadParameter(f"name={name!r} is not allowed: one of {sorted(PRESETS)}")
    preset = PRESETS[name]
    if seeds is not None:
        if seeds < 1:
            raise typer.BadParameter(f"seeds={seeds} is not allowed: at least 1")
        preset = dataclasses.replace(preset, seeds=tuple(range(seeds)))
    return preset


def _print_tables(name: str, preset: Experiment, store: ResultStore, out: Path) -> pd.DataFrame:
    """Our tables beside the thesis's, for the preset's runs found in ``store`` (other experiments'
    runs for the thesis's orderings are read from ``out``); returns those runs."""
    from swarm_env.train.report import markdown
    from swarm_env.train.sweep_tables import sweep_tables

    found = sweep_tables(name, preset, store, out)
    typer.echo(f"{len(found.runs)} of {found.expected} runs on disk")
    if found.stale:
        typer.echo(f"warning: {len(found.stale)} of them (e.g. {found.stale[0]}) were made with other settings "
                   "than the preset gives now, or carry no config digest; rerun them into another --out to be sure")
    for caption, table in found.tables:
        typer.echo(f"{caption}:")
        typer.echo(markdown(table))
    if found.orderings is not None:
        typer.echo("the thesis's orderings:")
        typer.echo(markdown(found.orderings))
    for note in found.notes:
        typer.echo(note)
    return found.runs


@app.command()
def train(
    slot: Annotated[str, typer.Argument(help="the behaviour slot to learn: wander or mitigation")],
    algo: Annotated[str, typer.Option(help="ppo or sac")] = "ppo",
    steps: Annotated[int, typer.Option(help="total samples (robot steps) to train for")] = 1_000_000,
    seed: Annotated[int, typer.Option()] = 0,
    robots: Annotated[int, typer.Option(help="robots per arena (wander; a mitigation drill has two)")] = 10,
    arenas: Annotated[int | None, typer.Option(help="arenas side by side (default: the slot's config)")] = None,
    out: Annotated[Path | None, typer.Option(
        help="folder for checkpoints, TensorBoard logs and the model (default: results/train/SLOT)")] = None,
    checkpoint_every: Annotated[int, typer.Option(help="save a checkpoint every N samples")] = 100_000,
    config: Annotated[Path | None, typer.Option(
        help="a TOML file of hyperparameters (default: train/configs/SLOT.toml)")] = None,
) -> None:
    """Train an SB3 policy for a controller's behaviour slot (needs the train extra); a run killed part
    way goes on from its newest checkpoint when started again with the same --out."""
    from swarm_env.errors import ConfigError

    try:
        from swarm_env.train.training import TrainSpec
        from swarm_env.train.training import train as run_training
    except ImportError as error:
        raise typer.BadParameter(f"training needs the [train] extra: pip install -e '.[train]' ({error})") from error
    try:
        spec = TrainSpec(slot, algo, steps, seed, robots, arenas, checkpoint_every)
        out = out or Path("results/train") / slot
        card = run_training(spec, out, config=config)
    except ConfigError as error:
        raise typer.BadParameter(str(error)) from error
    typer.echo(f"trained {card['timesteps']} steps in {card['train_wall_s']:.0f} s: {out / 'model.zip'}, "
               f"{out / 'policy.npz'} (card: {out / 'card.json'})")


@app.command()
def evaluate(
    seeds: Annotated[int, typer.Option(help="seeds 0 to N-1 for every condition and behaviour")] = 20,
    wander: Annotated[Path | None, typer.Option(
        help="the learned wander policy (.npz, or .zip with the train extra; default: the shipped model)")] = None,
    mitigation: Annotated[Path | None, typer.Option(
        help="the learned mitigation policy (default: the shipped model, where there is one)")] = None,
    out: Annotated[Path, typer.Option(help="folder for the Parquet results, the report, plots and GIFs")] = Path(
        "results"),
    backend: Annotated[str, typer.Option(help="local (worker processes) or ray")] = "local",
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    tasks: Annotated[str, typer.Option(help="comma-separated: foraging, transport")] = "foraging,transport",
    gifs: Annotated[bool, typer.Option(help="also write a GIF of each wander (10 healthy foragers)")] = True,
) -> None:
    """Run the thesis's controllers scripted, with the learned wander and with the learned mitigation, on
    the same seeds, and write a report beside the thesis's numbers (medians, bootstrap CIs, Mann-Whitney
    tests, box plots, a GIF of each wander)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    from swarm_env.errors import ConfigError
    from swarm_env.train import evaluate as evaluation

    policy = wander or evaluation.SHIPPED_WANDER
    if mitigation is None and evaluation.SHIPPED_MITIGATION.is_file():
        mitigation = evaluation.SHIPPED_MITIGATION
    chosen = tuple(t.strip() for t in tasks.split(",") if t.strip())
    try:
        runs = evaluation.run(policy, seeds, out, backend=backend, workers=workers, tasks=chosen,
                              mitigation=mitigation)
    except ConfigError as error:
        raise typer.BadParameter(str(error)) from error
    folder = out / "evaluate"
    folder.mkdir(parents=True, exist_ok=True)
    path = evaluation.report(policy, runs, folder, mitigation)
    typer.echo(path.read_text())
    if gifs:
        for gif in evaluation.gifs(policy, folder):
            typer.echo(f"GIF: {gif}")
    typer.echo(f"report: {path}")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
