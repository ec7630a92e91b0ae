"""``swarm-env reproduce``'s report: built from the results files alone, its numbers those of the runs, and
its HTML whole in a real browser (headless Chromium through Playwright)."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from swarm_env.errors import ConfigError
from swarm_env.train.cli import app
from swarm_env.train.experiment import ResultStore, run_experiment
from swarm_env.train.presets import PRESETS, THESIS_ORDERINGS
from swarm_env.train.reproduce import (
    QUICK_CAP_S,
    chapter_presets,
    claims,
    collect,
    film,
    reliability_figure,
    write_report,
)

CHROMIUM = "/usr/bin/chromium"


def tiny(name: str, cap: float, sizes: tuple[int, ...] | None = None, keep: tuple[str, ...] | None = None):
    """A chapter's preset cut down to two seeds, a time cap and, optionally, fewer sizes and conditions."""
    preset = PRESETS[name]
    conditions = {c: {**o, "max_time": cap} for c, o in preset.conditions.items() if keep is None or c in keep}
    sizes_of = {c: s for c, s in preset.condition_sizes.items() if c in conditions}
    return dataclasses.replace(preset, seeds=(0, 1), sizes=sizes or preset.sizes, conditions=conditions,
                               condition_sizes=sizes_of)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    presets = {"chapter4": tiny("chapter4", 120.0, sizes=(6, 10)),
               "chapter5": tiny("chapter5", 120.0, keep=("no_faults", "shut_down", "pushed_aside")),
               "chapter5_detent": tiny("chapter5_detent", 120.0)}
    for preset in presets.values():
        run_experiment(preset, out, workers=1, progress=False)
    chapters = collect(presets, out)
    md_path, html_path = write_report(chapters, out, film(presets, out), reliability_figure(out))
    return out, presets, chapters, md_path, html_path


def test_the_report_numbers_are_those_of_the_runs(report):
    out, _, chapters, md_path, _ = report
    text = md_path.read_text()
    runs = ResultStore(out / "chapter4").runs()
    for n in (6, 10):
        median = round(float(runs[runs["n_robots"] == n]["time_s"].median()), 1)
        assert f"| {n} | " in text and f"| {median} |" in text, (n, median)
    table = claims(chapters)
    assert list(table["claim"]) == [claim.claim for claim in THESIS_ORDERINGS["chapter5"]]
    assert set(table["verdict"]) <= {"reproduced", "not reproduced", "inconclusive"}
    for _, row in table.iterrows():
        assert f"| {row['claim']} | {row['verdict']} |" in text
    assert (out / "report" / "chapter4.png").is_file() and (out / "report" / "chapter5.png").is_file()


def test_the_claims_give_each_variant_s_verdict_from_its_own_runs(report):
    """The variant's rerun of a claim stands beside the claim, its ratio that of the variant's runs."""
    out, _, chapters, md_path, _ = report
    table = claims(chapters).set_index("claim")
    assert list(table.index) == [claim.claim for claim in THESIS_ORDERINGS["chapter5"]], "no variant row"
    healthy = ResultStore(out / "chapter5").runs()
    healthy = healthy[(healthy["condition"] == "no_faults") & (healthy["n_robots"] == 10)]["time_s"]
    detent = ResultStore(out / "chapter5_detent").runs()["time_s"]
    ratio = round(float(detent.mean() / healthy.mean()), 2)
    assert table.loc["3 shut-down faults slow the task (5.2)", "under variants"].startswith("detent: "), table
    assert f"({ratio}, p " in table.loc["3 shut-down faults slow the task (5.2)", "under variants"]
    assert "detent: " in md_path.read_text()


def test_reproduce_takes_only_variants_of_chapter_presets():
    assert set(chapter_presets(variants=("chapter7_detected",))) == {
        "chapter4", "chapter5", "chapter6", "chapter7", "chapter8", "chapter7_detected"
    }
    with pytest.raises(ConfigError, match="variants"):
        chapter_presets(variants=("detection_witness",))
    with pytest.raises(ConfigError, match="variants"):
        chapter_presets(variants=("chapter7",))


def test_the_report_s_lines_and_latencies_are_those_of_the_runs(report):
    import numpy as np

    out, _, chapters, md_path, _ = report
    text = md_path.read_text()
    runs = ResultStore(out / "chapter4").runs()
    done = runs[(runs["n_robots"] == 10) & runs["completed"]]
    if len(done) >= 3:
        r = np.corrcoef(done["time_s"], done["distance_per_robot_m"])[0, 1]
        assert f"| {round(r**2, 3)} |" in text, "Figure 4.4's time-distance R^2"
    chapter5 = next(c for c in chapters if c.name == "chapter5")
    assert [caption for caption, _ in chapter5.figures] == ["detection latency"]
    assert all(path.is_file() for _, path in chapter5.figures)
    assert "## The scenarios" in text and "## Reliability (thesis 2.5)" in text
    assert (out / "report" / "chapter5_pushed_aside.gif").is_file()


def test_the_html_report_opens_whole_in_a_browser(report):
    _, _, chapters, _, html_path = report
    if not (os.path.exists(CHROMIUM) and _has_playwright()):
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the browser test: install Debian's chromium ({CHROMIUM}) and playwright")
        pytest.skip("needs Debian's chromium and the playwright package")
    from playwright.sync_api import sync_playwright

    expected_tables = 1 + sum(len(c.tables.tables) + (c.tables.orderings is not None) for c in chapters)
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page()
        page.goto(html_path.resolve().as_uri())
        images = page.eval_on_selector_all("img", "els => els.map(e => e.complete && e.naturalWidth)")
        tables = page.eval_on_selector_all("table", "els => els.length")
        headings = page.eval_on_selector_all("h2", "els => els.map(e => e.textContent)")
        browser.close()
    figures = sum((c.plot is not None) + len(c.figures) for c in chapters)
    assert len(images) == figures + 2 + 1, "box plots, latencies, a film and its snapshot, the reliability curve"
    assert all(width > 0 for width in images)
    assert tables == expected_tables
    assert headings == ["Claims", "The scenarios", "Reliability (thesis 2.5)", "chapter4", "chapter5",
                        "chapter5_detent"]


def _has_playwright() -> bool:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return False
    return True


def test_reproduce_without_results_names_the_command_and_quick_caps_every_run(tmp_path: Path):
    quick = chapter_presets(quick=True)
    assert all(p.seeds == (0, 1) for p in quick.values())
    assert all(o["max_time"] <= QUICK_CAP_S for p in quick.values() for o in p.conditions.values())
    assert chapter_presets(seeds=3)["chapter7"].seeds == (0, 1, 2)
    with pytest.raises(Exception, match="swarm-env experiment chapter4"):
        collect(chapter_presets(), tmp_path)
    bad = CliRunner().invoke(app, ["reproduce", "--seeds", "0", "--out", str(tmp_path)])
    assert bad.exit_code != 0 and "seeds" in bad.output
