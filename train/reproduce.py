"""``swarm-env reproduce``: every chapter of the thesis through the experiment runner, and one report.

The report is written twice from the same content, as Markdown (``report.md``) and as a self-contained
HTML page (``report.html``, its box plots embedded as PNG data). It opens with the claims table: each of
the thesis's orderings (``swarm_env.train.presets.THESIS_ORDERINGS``) with its verdict, ``reproduced`` (our
test agrees with the thesis), ``not reproduced`` (our data go the other way) or ``inconclusive``
(our test is not significant), and its evidence, with the verdicts of the sensitivity variants that rerun it
(``--variants``): a claim that holds under a variant and not by default points at the setting that variant
changes. Then, chapter by chapter, our tables beside the
thesis's and the box plots of the completion times beside its means. Every number comes from the
results files under ``out`` and the thesis's own tables.
"""

from __future__ import annotations

import base64
import dataclasses
import html
import os
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from swarm_env.errors import ConfigError
from swarm_env.train.episode import run_episode
from swarm_env.train.experiment import Experiment, ResultStore, Task, run_experiment, run_experiments
from swarm_env.train.plots import draw_latencies
from swarm_env.train.presets import PRESETS, THESIS_ORDERINGS
from swarm_env.train.reliability import THESIS_EXAMPLE
from swarm_env.train.reliability import draw as draw_reliability
from swarm_env.train.report import markdown, run_latencies
from swarm_env.train.sweep_tables import SweepTables, plot_sweep, sweep_tables

CHAPTERS = ("chapter4", "chapter5", "chapter6", "chapter7", "chapter8")
"""The thesis's experiments, in its order."""
QUICK_SEEDS = 2
QUICK_CAP_S = 1200.0
"""``--quick``: seeds per condition, and the time cap of every run (the transport's runs take up to 2 h)."""
VERDICTS = {"yes": "reproduced", "no": "not reproduced", "not significant": "inconclusive"}
"""Our verdict on a thesis ordering, from the ``holds`` column of ``swarm_env.train.report.orderings``."""


FILMS = (
    ("foraging, 3 GPS faults pushed aside", "chapter5", "pushed_aside", 10, 40.0, 12),
    ("transport, 4 GPS faults shut down", "chapter7", "gps4_shut_down", 12, 600.0, 150),
)
"""The scenarios filmed for the report: caption, preset, condition, robots, seconds filmed and steps
between frames (seed 0 of the preset's condition)."""


@dataclass
class Chapter:
    """One chapter's preset, its tables, the PNG of its box plots (``None`` when nothing completed) and
    its other figures (caption, PNG)."""

    name: str
    tables: SweepTables
    plot: Path | None
    figures: list[tuple[str, Path]] = dataclasses.field(default_factory=list)


def chapter_presets(seeds: int | None = None, quick: bool = False,
                    variants: tuple[str, ...] = ()) -> dict[str, Experiment]:
    """The chapters' presets, and the ``variants`` of theirs named: their own seeds, ``seeds`` seeds from 0,
    or the quick variant (few seeds, every run capped at :data:`QUICK_CAP_S`)."""
    for name in variants:
        if name not in THESIS_ORDERINGS or name in CHAPTERS or not name.startswith(tuple(f"{c}_" for c in CHAPTERS)):
            choices = sorted(n for n in THESIS_ORDERINGS if n not in CHAPTERS)
            raise ConfigError("variants", name, f"a variant of a chapter preset with orderings: one of {choices}")
    presets = {}
    for name in (*CHAPTERS, *variants):
        preset = PRESETS[name]
        count = QUICK_SEEDS if quick and seeds is None else seeds
        if count is not None:
            if count < 1:
                raise ConfigError("seeds", count, "at least 1")
            preset = dataclasses.replace(preset, seeds=tuple(range(count)))
        if quick:
            conditions = {c: {**o, "max_time": min(o.get("max_time", QUICK_CAP_S), QUICK_CAP_S)}
                          for c, o in preset.conditions.items()}
            preset = dataclasses.replace(preset, conditions=conditions)
        presets[name] = preset
    return presets


def run_chapters(presets: dict[str, Experiment], out: Path, backend: str = "local", workers: int | None = None,
                 ray_address: str | None = None) -> None:
    """Run (or resume) every chapter's sweep into ``out``: locally through one pool for all chapters
    (``run_experiments``), on Ray chapter by chapter (Ray schedules their runs itself)."""
    if backend == "local" and (workers or os.cpu_count() or 1) > 1:
        run_experiments(list(presets.values()), out, workers=workers)
        return
    for preset in presets.values():
        run_experiment(preset, out, backend=backend, workers=workers, ray_address=ray_address)


def collect(presets: dict[str, Experiment], out: Path) -> list[Chapter]:
    """Each chapter's tables from the results under ``out``, and its box plots drawn to ``out/report/``."""
    folder = out / "report"
    folder.mkdir(parents=True, exist_ok=True)
    chapters = []
    for name, preset in presets.items():
        store_folder = out / preset.name
        if not (store_folder / "runs").is_dir():
            raise ConfigError("out", str(out), f"a folder with results for {name}: run `swarm-env reproduce` "
                              f"or `swarm-env experiment {name} --out {out}` first")
        tables = sweep_tables(name, preset, ResultStore(store_folder), out)
        plot = None
        if len(tables.runs) and tables.runs["completed"].any():
            plot = folder / f"{name}.png"
            plot_sweep(name, preset, tables.runs, plot)
        chapter = Chapter(name, tables, plot)
        latencies = _latencies(tables.runs)
        if latencies:
            path = folder / f"{name}_latency.png"
            draw_latencies(latencies, f"{name}: fault onset to shutdown, by condition", path)
            chapter.figures.append(("detection latency", path))
        chapters.append(chapter)
    return chapters


def _latencies(runs: pd.DataFrame) -> dict[str, list[float]]:
    """Each condition's onset-to-shutdown latencies, from its runs' rows (none for a fault-free sweep)."""
    if not len(runs) or "shutdown_latency_s" not in runs:
        return {}
    found = {condition: run_latencies(group["shutdown_latency_s"]) for condition, group in runs.groupby("condition")}
    return {condition: values for condition, values in found.items() if values}


@dataclass
class Film:
    """A scenario's short GIF and its last frame as a PNG snapshot."""

    caption: str
    gif: Path
    snapshot: Path


def film(presets: dict[str, Experiment], out: Path) -> list[Film]:
    """A GIF and a snapshot of each of :data:`FILMS` whose preset is in ``presets``, drawn by the renderer
    (robots by state, faulty GPS readings beside their robots, radio links, legend, scale bar)."""
    import imageio.v3 as iio

    folder = out / "report"
    folder.mkdir(parents=True, exist_ok=True)
    films = []
    for caption, name, condition, n, seconds, every in FILMS:
        if name not in presets:
            continue
        preset = presets[name]
        task = Task(preset.name, preset.scenario, condition, preset.conditions[condition], n, 0)
        config = task.config()
        config = config.with_overrides(max_time=min(seconds, config.max_time))
        frames = run_episode(config, 0, frame_every=every).frames
        stem = folder / f"{name}_{condition}"
        gif, snapshot = stem.with_suffix(".gif"), stem.with_suffix(".png")
        iio.imwrite(gif, frames, duration=250, loop=0)
        iio.imwrite(snapshot, frames[-1])
        films.append(Film(f"{caption}, the first {config.max_time:g} s of seed 0", gif, snapshot))
    return films


def reliability_figure(out: Path) -> tuple[str, Path]:
    """Eq. 2.3's k-out-of-N curve for Figure 2.7's swarm beside the fault injector's, and its caption."""
    example = THESIS_EXAMPLE
    path = out / "report" / "reliability.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    gap = draw_reliability(path, example["k"], example["n"], example["mtbf"], example["horizon"])
    caption = (f"k-out-of-N reliability (eq. 2.3, Figure 2.7's k = {example['k']}, N = {example['n']}, MTBF = "
               f"{example['mtbf']:g} s) against the fault injector's exponential onsets; largest gap {gap:.3f}")
    return caption, path


def variant_verdicts(chapters: list[Chapter]) -> dict[str, list[str]]:
    """For each thesis claim, the verdict of every variant among ``chapters`` that reruns it: its suffix,
    verdict, mean ratio and p (a variant's claim is the thesis's, followed by ", suffix")."""
    found: dict[str, list[str]] = {}
    for chapter in chapters:
        table = chapter.tables.orderings
        if chapter.name in CHAPTERS or table is None:
            continue
        suffix = chapter.name.split("_", 1)[1]
        for _, row in table.iterrows():
            claim = row["thesis ordering"]
            if claim.endswith(f", {suffix}"):
                verdict = VERDICTS.get(row["holds"], row["holds"])
                found.setdefault(claim[: -len(suffix) - 2], []).append(
                    f"{suffix}: {verdict} ({row['our mean ratio']}, p {row['p']})")
    return found


def claims(chapters: list[Chapter]) -> pd.DataFrame:
    """The claims table: every thesis ordering with our verdict, its evidence, and the verdicts of the
    variants that rerun it."""
    variants = variant_verdicts(chapters)
    rows = []
    for chapter in chapters:
        table = chapter.tables.orderings
        if chapter.name not in CHAPTERS or table is None:
            continue
        for _, row in table.iterrows():
            rows.append({
                "chapter": chapter.name,
                "claim": row["thesis ordering"],
                "verdict": VERDICTS.get(row["holds"], row["holds"]),
                "thesis ratio": row["thesis ratio"],
                "our mean ratio": row["our mean ratio"],
                "95 % CI": row["95 % CI"],
                "Cliff's delta": row["Cliff's delta"],
                "p": row["p"],
                "runs": row["runs"],
                "under variants": "; ".join(variants.get(row["thesis ordering"], [])) or "-",
            })
    return pd.DataFrame(rows)


def write_report(chapters: list[Chapter], out: Path, films: list[Film] | None = None,
                 reliability: tuple[str, Path] | None = None) -> tuple[Path, Path]:
    """``out/report/report.md`` and ``out/report/report.html`` from the chapters' tables and figures, the
    scenarios' films and the reliability curve."""
    folder = out / "report"
    folder.mkdir(parents=True, exist_ok=True)
    table = claims(chapters)
    md = ["# The thesis, reproduced", "", "## Claims", "", markdown(table) if len(table) else "(no orderings yet)"]
    page = [f"<h1>The thesis, reproduced</h1><h2>Claims</h2>{_html_table(table)}"]
    if films:
        md += ["", "## The scenarios"]
        page.append("<h2>The scenarios</h2>")
        for shown in films:
            md += ["", shown.caption, "", f"![{shown.caption}]({shown.gif.name}) ![snapshot]({shown.snapshot.name})"]
            page.append(f"<p>{html.escape(shown.caption)}</p>{_image(shown.gif, shown.caption, 'gif')}"
                        f"{_image(shown.snapshot, 'snapshot: ' + shown.caption)}")
    if reliability is not None:
        caption, path = reliability
        md += ["", "## Reliability (thesis 2.5)", "", caption, "", f"![reliability]({path.name})"]
        page.append(f"<h2>Reliability (thesis 2.5)</h2><p>{html.escape(caption)}</p>{_image(path, 'reliability')}")
    for chapter in chapters:
        found = chapter.tables
        md += ["", f"## {chapter.name}", "", f"{len(found.runs)} of {found.expected} runs on disk."]
        page.append(f"<h2>{chapter.name}</h2><p>{len(found.runs)} of {found.expected} runs on disk.</p>")
        for caption, frame in found.tables:
            md += ["", f"### {caption}", "", markdown(frame)]
            page.append(f"<h3>{html.escape(caption)}</h3>{_html_table(frame)}")
        if found.orderings is not None:
            md += ["", "### the thesis's orderings", "", markdown(found.orderings)]
            page.append(f"<h3>the thesis's orderings</h3>{_html_table(found.orderings)}")
        if chapter.plot is not None:
            md += ["", f"![{chapter.name}]({chapter.plot.name})"]
            page.append(_image(chapter.plot, chapter.name))
        for caption, path in chapter.figures:
            md += ["", f"### {caption}", "", f"![{caption}]({path.name})"]
            page.append(f"<h3>{html.escape(caption)}</h3>{_image(path, caption)}")
        md += ["", *found.notes]
        page.append("".join(f"<p>{html.escape(note)}</p>" for note in found.notes))
    md_path, html_path = folder / "report.md", folder / "report.html"
    md_path.write_text("\n".join(md) + "\n")
    html_path.write_text(_PAGE.format(body="\n".join(page)))
    return md_path, html_path


def _image(path: Path, alt: str, kind: str = "png") -> str:
    """An ``<img>`` holding ``path``'s bytes, so the page stands alone."""
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/{kind};base64,{data}">'


def _html_table(frame: pd.DataFrame) -> str:
    return frame.to_html(index=False, border=0, na_rep="-") if len(frame) else "<p>(none)</p>"


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>swarm_env: the thesis, reproduced</title>
<style>
body {{ font-family: sans-serif; margin: 2em; max-width: 80em; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.85em; }}
th, td {{ border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; }}
img {{ max-width: 100%; }}
</style></head>
<body>
{body}
</body></html>
"""
