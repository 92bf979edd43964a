"""``report.html`` in a real browser: headless Chromium, the network off, no console error, the
interactive view drawn (WebGL in 3-D), and a screenshot that is not blank.

Skipped, saying so, where no Chromium is installed (Debian: ``apt-get install
chromium-headless-shell``; ``.ci/run`` installs it). The screenshots are kept in the test's
temporary folder (``report-3d.png``, ``report-2d.png``) to be looked at.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from browser import Browser, find_chromium
from fluidnav.sim.result import EpisodeResult
from fluidnav.viz import report
from fluidnav.viz.style import MODE_COLORS, MOVING_COLOR
from viz_runs import scene_2d, scene_3d, synthetic, write_run_with_metrics

CHROMIUM = find_chromium()
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="no headless Chromium (apt-get install chromium-headless-shell)")
KEEP = os.environ.get("FLUIDNAV_KEEP_SCREENSHOTS")  # a folder to copy the screenshots into

# wait for plotly's first draw; then what a viewer sees of the interactive view
DRAWN = """
new Promise((resolve) => {
  const t0 = performance.now();
  const look = () => {
    const div = document.querySelector('.js-plotly-plot');
    const mark = div && div._fullLayout && div._fullLayout.scene ? 'canvas'
                                                                 : '.scatterlayer .trace';
    if (div && div._fullLayout && div.querySelector(mark)) {
      requestAnimationFrame(() => requestAnimationFrame(() => {
        const r = div.getBoundingClientRect();
        const canvases = [...div.querySelectorAll('canvas')];
        resolve({three: !!div._fullLayout.scene, traces: div.data.length,
                 drawn: div.querySelectorAll('.scatterlayer .trace').length,
                 canvases: canvases.map((c) => [c.width, c.height]),
                 rect: [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height],
                 text: document.body.innerText});
      }));
    } else if (performance.now() - t0 > 60000) {
      resolve(null);
    } else {
      setTimeout(look, 100);
    }
  };
  look();
})
"""


def _report(tmp_path: Path, run: EpisodeResult) -> Path:
    d = write_run_with_metrics(tmp_path / "run", run)
    return report.write_report(d, result=run)


def _look(tmp_path: Path, run: EpisodeResult, name: str) -> tuple[dict, Path, list[str]]:
    page = _report(tmp_path, run)
    assert CHROMIUM is not None
    with Browser(CHROMIUM) as browser:
        browser.open(page)
        seen = browser.evaluate(DRAWN, timeout=90.0)
        assert seen is not None, "plotly drew nothing in 60 s"
        x, y, w, h = seen["rect"]
        shot = browser.screenshot(tmp_path / name, clip={"x": x, "y": y, "width": w,
                                                        "height": h})
        problems = browser.problems()
        warnings = browser.problems(level="warning")
    if warnings:  # Chromium's own hints (plotly reads its text canvas back), shown, not failed
        print("\n".join(warnings))
    if KEEP:
        shutil.copy(shot, Path(KEEP) / name)
    return seen, shot, problems


def _pixels_of(png: Path, color: str, tol: float = 0.12) -> int:
    """How many pixels of the screenshot have about this colour (what plotly drew in it)."""
    from matplotlib.colors import to_rgb
    from matplotlib.image import imread

    img = imread(png)[..., :3]
    return int(np.sum(np.all(np.abs(img - np.asarray(to_rgb(color))) < tol, axis=-1)))


def test_the_3d_report_draws_in_a_browser_with_no_error(tmp_path: Path) -> None:
    run = synthetic(scene_3d())
    seen, shot, problems = _look(tmp_path, run, "report-3d.png")
    assert problems == []
    assert seen["three"] and seen["traces"] >= len(run.scenario.obstacles) + 2
    assert seen["canvases"] and all(w > 300 and h > 300 for w, h in seen["canvases"][:1])
    assert "WebGL" not in seen["text"]  # plotly's "WebGL is not supported" notice
    assert "Drag to turn" in seen["text"]
    # the path (track colour) and the moving obstacle's surface were rendered in WebGL
    assert _pixels_of(shot, MODE_COLORS["track"]) > 300
    assert _pixels_of(shot, MOVING_COLOR, tol=0.2) > 300


def test_the_2d_report_draws_in_a_browser_with_no_error(tmp_path: Path) -> None:
    run = synthetic(scene_2d())
    seen, shot, problems = _look(tmp_path, run, "report-2d.png")
    assert problems == []
    assert not seen["three"] and seen["traces"] >= len(run.scenario.obstacles) + 2
    assert seen["drawn"] >= len(run.scenario.obstacles) + 2
    assert "Drag to turn" not in seen["text"] and "Drag to zoom" in seen["text"]
    assert _pixels_of(shot, MODE_COLORS["track"]) > 300
