"""A screenshot of ``roledrake live`` in use: headless Chromium (the
Debian package) opens the session's Meshcat page, starts a trial with
Enter and holds the hand's speed at 0.4 m/s with the arrow key, then
photographs the page, its controls open, as the panel nears the opening.

Run: python scripts/screenshot_live.py OUT_FOLDER IMAGE.png
On a quiet machine: ``roledrake live`` refuses to start where the loop
runs below 0.9 of real time.
"""

import argparse
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

# Seconds into the trial at which the picture is taken (the panel then
# nears the opening).
AT = 4.0


def _url(process: subprocess.Popen) -> str:
    """The Meshcat URL the session prints; its further output is read
    (and dropped) in the background, so that it never blocks on a full
    pipe."""
    for line in process.stdout:
        if "Meshcat: " in line:
            threading.Thread(target=process.stdout.read, daemon=True
                             ).start()
            return line.split("Meshcat: ")[1].strip()
    raise SystemExit("roledrake live printed no Meshcat URL")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="the session's run folder")
    parser.add_argument("image", type=Path)
    args = parser.parse_args()
    process = subprocess.Popen(
        [sys.executable, "-m", "roledrake", "live", "--task", "one_dof",
         "--trials", "1", "--out", str(args.out)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        url = _url(process)
        with sync_playwright() as driver:
            browser = driver.chromium.launch(
                executable_path=shutil.which("chromium"),
                args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1200, "height": 800})
            page.goto(url)
            page.get_by_text("Open Controls").click()
            page.get_by_text("next trial (Enter)").wait_for(timeout=30000)
            page.wait_for_timeout(300)
            page.keyboard.press("Enter")
            for _ in range(4):              # 0.1 m/s per press
                page.keyboard.press("ArrowRight")
            time.sleep(AT)
            page.screenshot(path=str(args.image))
            browser.close()
    finally:
        process.kill()
        process.wait(timeout=10)
    print(f"wrote {args.image}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
