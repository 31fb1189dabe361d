"""The self-contained HTML recording of an episode (``recording.html``).

Meshcat's scene and animation (recorded by
:class:`roledrake.output.visualization.RunVisualizer`, replayed in a loop)
with an HTML overlay: a readout of time, alpha_1 and |f_h| taken from the recorded
samples at the animation's own time on every frame, so that it is right
while playing, looping, after a seek or a drag of Meshcat's time slider;
and a legend naming each colour of the scene
(:data:`roledrake.output.visualization.LEGEND`).
"""

from __future__ import annotations

import html
import json
from pathlib import Path

from pydrake.geometry import Meshcat, Rgba

from roledrake.output.io import atomic_write_text
from roledrake.output.visualization import LEGEND


def css_colour(colour: Rgba) -> str:
    """``colour`` as CSS hex, #rrggbb, truncated as Meshcat's scene has it
    (its alpha dropped)."""
    return "#" + "".join(f"{int(255 * v):02x}"
                         for v in (colour.r(), colour.g(), colour.b()))


_STYLE = """
<style>
#roledrake-overlay { position:absolute; top:10px; left:10px; z-index:10;
  max-width:30em; padding:8px 12px; background:rgba(255,255,255,0.88);
  border-radius:6px; font:14px/1.45 sans-serif; color:#222;
  pointer-events:none }
#roledrake-readout { font-weight:bold; font-size:15px;
  font-variant-numeric:tabular-nums; white-space:pre }
.roledrake-key { display:inline-block; width:1.3em; text-align:center;
  font-size:16px }
#roledrake-hint { color:#555; font-size:12px; margin-top:2px }
</style>
"""

# The readout follows the animation's time: the largest time of its
# actions (Meshcat's seek moves the actions, not animator.time), and shows
# the last sample at or before it (Meshcat interpolates the scene between
# two samples). window.roledrakeOverlay.readout(t) is
# the text at time t (s), for tests.
_SCRIPT = """
<script>
(function () {
  const samples = SAMPLES;  // [time s, alpha_1, |f_h| N]
  const readout = document.getElementById("roledrake-readout");
  function clock() {
    return viewer.animator.actions.reduce(
      (latest, action) => Math.max(latest, action.time), 0);
  }
  function text(t) {
    let low = 0, high = samples.length - 1;
    while (low < high) {
      const middle = (low + high + 1) >> 1;
      if (samples[middle][0] <= t + 1e-6) { low = middle; }
      else { high = middle - 1; }
    }
    const [, alpha, force] = samples[low];
    return "t = " + t.toFixed(2) + " s   \\u03b1\\u2081 = " +
      alpha.toFixed(2) + "   |f_h| = " + force.toFixed(1) + " N";
  }
  function show() {
    if (typeof viewer !== "undefined" && viewer.animator &&
        viewer.animator.actions.length && samples.length) {
      readout.textContent = text(clock());
    }
    window.requestAnimationFrame(show);
  }
  window.roledrakeOverlay = {clock: clock, readout: text};
  window.requestAnimationFrame(show);
})();
</script>
"""


def legend_html() -> str:
    """The legend's lines: a swatch of each colour (its CSS hex in
    ``data-colour``) and what it means."""
    return "\n".join(
        f'  <div><span class="roledrake-key" data-colour="{css_colour(c)}" '
        f'style="color:{css_colour(c)}">{mark}</span> '
        f"{html.escape(label)}</div>"
        for c, mark, label in LEGEND)


def overlay_html(samples) -> str:
    """The overlay's HTML for ``samples`` of (time s, alpha_1, |f_h| N)."""
    data = json.dumps([[round(t, 4), round(a, 4), round(f, 2)]
                       for t, a, f in samples])
    return (_STYLE
            + '<div id="roledrake-overlay">\n'
            + '  <div id="roledrake-readout">t = 0.00 s</div>\n'
            + '  <div id="roledrake-legend">\n' + legend_html()
            + "\n  </div>\n"
            + '  <div id="roledrake-hint">Replays in a loop. Open Controls'
            + " &rsaquo; Animations: pause, reset, time slider.</div>\n"
            + "</div>\n"
            + _SCRIPT.replace("SAMPLES", data))


def save_recording(meshcat: Meshcat, path: Path, samples=()) -> Path:
    """Writes Meshcat's scene and published animation as one HTML file,
    with the overlay (readout and legend) when ``samples``
    (:attr:`roledrake.output.visualization.RoleVisualizer.samples`) are given.

    The file is written to a temporary name and renamed, so an existing
    file at ``path`` is replaced whole or not at all.
    """
    path = Path(path)
    page = meshcat.StaticHtml()
    if samples:
        end = page.rindex("</body>")
        page = page[:end] + overlay_html(samples) + page[end:]
    atomic_write_text(path, page)
    return path
