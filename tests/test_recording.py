"""The recorded HTML opens in a real browser, offline, with an animation
that loops, an overlay that is right at every time and a legend of every
colour; the force arrow's length follows its stated scale."""

import os
import re
import shutil

import numpy as np
import pytest

from roledrake.config import load_scenario
from roledrake.output.recording import css_colour, save_recording
from roledrake.runner import EpisodeRunner
from roledrake.output.visualization import (ARROW_FLOOR, ARROW_HEAD, ARROW_MAX,
                                            ARROW_MIN, ARROW_SCALE, LEGEND,
                                            arrow_length, start_meshcat)

CHROMIUM = shutil.which("chromium")
# Outside CI a machine without Chromium skips the browser test; in CI
# (.ci/run installs it) a missing browser is a failure.
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("CI"),
    reason="Debian package chromium missing")

SCENE_QUERY = """() => {
  const names = [], colours = [];
  const walk = (node, prefix) => {
    for (const [name, child] of Object.entries(node.children || {})) {
      const path = prefix + '/' + name;
      names.push(path);
      child.object.traverse(o => {
        if (o.isMesh && o.material && o.material.color && o.visible) {
          colours.push(['#' + o.material.color.getHexString(), path]);
        }
      });
      walk(child, path);
    }
  };
  walk(viewer.scene_tree, '');
  return {names: names, colours: colours,
          actions: viewer.animator.actions.length,
          durations: viewer.animator.actions.map(a => a._clip.duration),
          legend: Array.from(document.querySelectorAll(
            '#roledrake-legend > div')).map(line => [
              line.querySelector('.roledrake-key').dataset.colour,
              line.textContent.trim()])};
}"""

# After a seek: the overlay's text, and the arrow tip's height above the
# floor (m) and distance from the arrow's tail (m), in Drake's z-up frame.
AT_SEEK = """() => {
  const tree = viewer.scene_tree.find(['roledrake', 'force']);
  const tip = tree.find(['tip']).object, tail = tree.object;
  const scene = viewer.scene_tree.object;
  const world = o => scene.worldToLocal(o.getWorldPosition(
    new tail.position.constructor()));
  return {text: document.getElementById('roledrake-readout').textContent,
          tip_height: world(tip).z,
          length: world(tip).distanceTo(world(tail))};
}"""
READOUT = re.compile(r"t = (\S+) s\s+\u03b1\u2081 = (\S+)\s+\|f_h\| = (\S+) N")


def test_arrow_length_follows_its_scale_within_bounds():
    assert arrow_length([0.0, 20.0, 0.0], 0.85) == pytest.approx(
        20.0 * ARROW_SCALE)
    assert arrow_length([1.0, 0.0, 0.0], 0.85) == ARROW_MIN
    assert arrow_length([0.0, 0.0, 500.0], 0.85) == ARROW_MAX
    # Straight down from 0.5 m: it stops ARROW_FLOOR above the floor.
    assert arrow_length([0.0, 0.0, -40.0], 0.5) == pytest.approx(
        0.5 - ARROW_FLOOR)
    assert arrow_length([0.0, 0.0, -40.0], 0.01) == ARROW_HEAD


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    scenario = load_scenario(overrides=["episodes=1", "task.time_limit=1.0"])
    meshcat = start_meshcat()
    runner = EpisodeRunner(scenario, meshcat)
    runner.run()
    samples = list(runner.system.visualizer.roles.samples)
    folder = tmp_path_factory.mktemp("html")
    return save_recording(meshcat, folder / "run.html", samples), samples


def _expected(samples, t):
    """(alpha_1, |f_h| N) of the last sample at or before ``t`` (s)."""
    times = np.array([s[0] for s in samples])
    index = max(int(np.searchsorted(times, t + 1e-6, side="right")) - 1, 0)
    return samples[index][1], samples[index][2]


@pytest.mark.slow
@needs_chromium
def test_html_loops_and_its_overlay_and_legend_are_right(recording):
    sync_api = pytest.importorskip("playwright.sync_api")
    html, samples = recording
    blocked = []

    def only_local_file(route):
        if route.request.url.startswith("file://"):
            route.continue_()
        else:
            blocked.append(route.request.url)
            route.abort()

    seeks = (0.1, 0.37, 0.5, 0.8125, 0.93)
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--use-angle=swiftshader",
                  "--enable-unsafe-swiftshader",
                  "--disable-background-networking",
                  "--disable-component-update", "--no-first-run"])
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.route("**/*", only_local_file)
            page.goto(html.as_uri())
            page.wait_for_function(
                "typeof viewer !== 'undefined' && viewer.animator && "
                "viewer.animator.actions.length > 0 && "
                "window.roledrakeOverlay", timeout=60000)
            scene = page.evaluate(SCENE_QUERY)
            # Scripted seeks (Meshcat's seek alone, as its time slider
            # does): the overlay follows.
            at = {}
            for t in seeks:
                page.evaluate(f"viewer.animator.pause(); "
                              f"viewer.animator.seek({t})")
                page.wait_for_function(
                    "document.getElementById('roledrake-readout')"
                    f".textContent.startsWith('t = {t:.2f} s')",
                    timeout=10000)
                at[t] = page.evaluate(AT_SEEK)
            page.screenshot(path=str(html.with_suffix(".png")))
            # Played from near its end, it comes round to the start again.
            duration = max(scene["durations"])
            page.evaluate(f"viewer.animator.play(); "
                          f"viewer.animator.seek({duration - 0.1})")
            page.wait_for_function(
                f"roledrakeOverlay.clock() < {duration - 0.4} && "
                "viewer.animator.playing", timeout=20000)
            page.wait_for_function(
                "parseFloat(document.getElementById('roledrake-readout')"
                f".textContent.slice(4)) < {duration - 0.3}", timeout=10000)
        finally:
            browser.close()
    names = set(scene["names"])
    for path in ("/drake/visualizer/roledrake_arm", "/drake/visualizer/panel",
                 "/roledrake/opening", "/roledrake/low_area",
                 "/roledrake/force/tip/head", "/roledrake/force/shaft",
                 "/roledrake/human/left_forearm", "/roledrake/alpha/human"):
        assert any(name.startswith(path) for name in names), path
    assert scene["actions"] >= 4       # arm links, panel, force, alpha bar
    # One clock: every action loops over the same duration (s).
    assert max(scene["durations"]) - min(scene["durations"]) < 1e-9
    assert max(scene["durations"]) > 0.5
    assert blocked == []               # self-contained: it asked for nothing
    for t, seen in at.items():
        match = READOUT.fullmatch(seen["text"].strip())
        assert match, seen["text"]
        alpha, force = _expected(samples, t)
        assert float(match[1]) == pytest.approx(t, abs=0.005)
        assert float(match[2]) == pytest.approx(alpha, abs=0.0051)
        assert float(match[3]) == pytest.approx(force, abs=0.051)
        assert ARROW_MIN - 1e-3 <= seen["length"] <= ARROW_MAX + 1e-3
        assert seen["tip_height"] > 0.0
    # The legend: one line per colour, each with a label; every colour
    # roledrake draws is in it, and each of its colours is in the scene.
    legend = dict(scene["legend"])
    assert len(legend) == len(LEGEND) and all(legend.values())
    assert list(legend) == [css_colour(c) for c, _, _ in LEGEND]
    for colour, path in scene["colours"]:
        if path.startswith("/roledrake"):
            assert colour in legend, (colour, path)
    assert set(legend) <= {colour for colour, _ in scene["colours"]}
