"""Screenshots of a recording.html at given animation times, in headless
Chromium (the Debian package, as tests/test_recording.py uses), offline.

Run: python scripts/screenshot_recording.py RECORDING.html OUT_PREFIX
                                            [TIME_S ...]
writes OUT_PREFIX_<time>s.png for each time (default 1, 4 and the end).
"""

import argparse
import shutil
from pathlib import Path

from playwright.sync_api import sync_playwright


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html", type=Path)
    parser.add_argument("prefix")
    parser.add_argument("times", type=float, nargs="*")
    args = parser.parse_args()
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=shutil.which("chromium"),
            args=["--no-sandbox", "--disable-background-networking",
                  "--no-first-run", "--use-angle=swiftshader",
                  "--enable-unsafe-swiftshader"])
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.route("**/*", lambda route: route.continue_()
                   if route.request.url.startswith("file://")
                   else route.abort())
        page.goto(args.html.resolve().as_uri())
        page.wait_for_function("typeof viewer !== 'undefined' && "
                               "viewer.animator.actions.length > 0",
                               timeout=120000)
        duration = page.evaluate("viewer.animator.duration")
        for time in args.times or (1.0, 4.0, duration):
            time = min(time, duration)
            page.evaluate(f"viewer.animator.pause(); "
                          f"viewer.animator.seek({time})")
            page.wait_for_timeout(800)
            out = f"{args.prefix}_{time:.1f}s.png"
            page.screenshot(path=out)
            print(out)
        browser.close()


if __name__ == "__main__":
    main()
