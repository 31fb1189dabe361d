"""Regenerates every figure and generated table that docs/ shows, and
writes docs/images/manifest.json: each figure (its path in docs/) with
the command that made it and the roledrake commit it was made at.

Each entry below runs roledrake's own commands (or a script of scripts/):
the run figures are copied from a fresh temporary folder into
docs/images/, a bench writes its board and figures into its own folder
(docs/bench_results*/), and a table is rewritten in its page between its
markers by the command named. The quick entries (about 3 min on 2 cores)
are the ones tests/test_figures.py regenerates and compares with the committed
figures; the rest run the benches (the default one about 25 min on 2
idle cores), the learning curves and the reproduction (about 40 min).

Run: python scripts/regenerate_figures.py [--quick] [--only NAME ...]
                                          [--docs DIR] [--workers N]
``--record NAME --made-at COMMIT`` lists in the manifest the figures of
entry NAME that its command made outside this script (at COMMIT).
"""

import argparse
import dataclasses
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Dict, List, Sequence, Tuple

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
MANIFEST = Path("images") / "manifest.json"
# The page whose claims table the reproduction rewrites.
REPRODUCTION_PAGE = DOCS / "report.md"
ROLEDRAKE = (sys.executable, "-m", "roledrake")


@dataclasses.dataclass
class Entry:
    """One generator: ``run(tmp, docs, workers)`` makes ``figures``
    (paths in ``docs``, or glob patterns: the bench draws no figure of a
    column that is 0 throughout) with the shell ``command`` shown in the
    manifest; ``quick`` ones take seconds to a minute or two."""

    name: str
    command: str
    figures: Tuple[str, ...]
    run: Callable[[Path, Path, int], None]
    quick: bool = False
    needs: str = ""   # a module that must be importable, else skipped


def _call(*args: str) -> None:
    """Runs a command from the repository's root; stops on failure."""
    print("  $", " ".join(str(a) for a in args), flush=True)
    subprocess.run(args, cwd=ROOT, check=True,
                   env=dict(os.environ, PYTHONPATH=str(ROOT)))


def _copy(folder: Path, docs: Path, pairs: Sequence[Tuple[str, str]]):
    """Copies each (file of ``folder``, name in docs/images) pair."""
    (docs / "images").mkdir(parents=True, exist_ok=True)
    for source, target in pairs:
        shutil.copyfile(folder / source, docs / "images" / target)


def _one_dof_run(tmp: Path, docs: Path, workers: int) -> None:
    _call(*ROLEDRAKE, "run", "--task", "one_dof", "--reference-episodes",
          "2", "--no-record", "--quiet", "--out", str(tmp))
    _copy(tmp, docs, (("learning_curve.png", "learning_curve_one_dof.png"),
                        ("last_episode.png", "last_episode_one_dof.png")))


def _recording(tmp: Path, docs: Path, workers: int) -> None:
    _call(*ROLEDRAKE, "run", "--episodes", "1", "--quiet", "--out",
          str(tmp))
    _call(sys.executable, "scripts/screenshot_recording.py",
          str(tmp / "recording.html"), str(docs / "images" / "recording"),
          "2.0",
          "6.5")


def _live(tmp: Path, docs: Path, workers: int) -> None:
    _call(sys.executable, "scripts/screenshot_live.py", str(tmp / "live"),
          str(docs / "images" / "live.png"))


def _bench(tmp: Path, docs: Path, workers: int) -> None:
    _call(*ROLEDRAKE, "bench", "--workers", str(workers), "--out",
          str(docs / "bench_results"))
    _call(sys.executable, "scripts/ablation_table.py",
          str(docs / "bench_results"))


def _arm_bench(tmp: Path, docs: Path, workers: int) -> None:
    _call(*ROLEDRAKE, "bench", "--preset", "arm", "--workers", str(workers),
          "--out", str(docs / "bench_results_arm"))


def _learning_curves(tmp: Path, docs: Path, workers: int) -> None:
    _call(sys.executable, "scripts/learning_curves.py", "--workers",
          str(workers), "--figure",
          str(docs / "images" / "learning_curves.png"))


def _reproduction(tmp: Path, docs: Path, workers: int) -> None:
    _call(sys.executable, "scripts/reproduce.py", "--workers", str(workers),
          "--out", str(tmp / "reproduction"), "--update",
          str(REPRODUCTION_PAGE))


ENTRIES = (
    Entry("one_dof_run",
          "roledrake run --task one_dof --reference-episodes 2",
          ("images/learning_curve_one_dof.png",
           "images/last_episode_one_dof.png"),
          _one_dof_run, quick=True),
    Entry("recording", "roledrake run --episodes 1, then "
          "scripts/screenshot_recording.py recording.html at 2.0 and 6.5 s",
          ("images/recording_2.0s.png", "images/recording_6.5s.png"),
          _recording, quick=True, needs="playwright"),
    Entry("live", "scripts/screenshot_live.py (roledrake live --task "
          "one_dof, driven by the keyboard in headless Chromium)",
          ("images/live.png",), _live, quick=True, needs="playwright"),
    Entry("bench", "roledrake bench --out docs/bench_results; "
          "scripts/ablation_table.py docs/bench_results (the table of "
          "docs/guide/allocators.md)", ("bench_results/bench_*.png",),
          _bench),
    Entry("arm_bench", "roledrake bench --preset arm --out "
          "docs/bench_results_arm", ("bench_results_arm/bench_*.png",),
          _arm_bench),
    Entry("learning_curves", "scripts/learning_curves.py",
          ("images/learning_curves.png",), _learning_curves),
    Entry("reproduction", "scripts/reproduce.py --update (the claims "
          "table of the reproduction page)", (), _reproduction),
)


def commit() -> str:
    """The checkout's commit (with "+changes" if its files differ)."""
    def git(*args):
        return subprocess.run(("git", *args), cwd=ROOT, text=True,
                              capture_output=True).stdout.strip()
    head = git("rev-parse", "HEAD") or "unknown"
    return head + ("+changes" if git("status", "--porcelain",
                                     "roledrake") else "")


def read_manifest(docs: Path) -> Dict[str, Dict[str, str]]:
    path = docs / MANIFEST
    return json.loads(path.read_text()) if path.is_file() else {}


def regenerate(entries: Sequence[Entry], docs: Path, workers: int
               ) -> List[str]:
    """Runs ``entries`` into ``docs`` and updates its manifest; the names
    of the entries skipped (a missing module)."""
    manifest, skipped = read_manifest(docs), []
    for entry in entries:
        if entry.needs and importlib.util.find_spec(entry.needs) is None:
            print(f"{entry.name}: skipped ({entry.needs} is not "
                  f"installed)")
            skipped.append(entry.name)
            continue
        print(f"{entry.name}: {entry.command}", flush=True)
        started = time.perf_counter()
        before = {path: path.stat().st_mtime_ns
                  for path in docs.glob("**/*.png")}
        with tempfile.TemporaryDirectory() as tmp:
            entry.run(Path(tmp), docs, workers)
        made = commit()
        for pattern in entry.figures:
            # Only the figures this run wrote (not an older one left over).
            found = sorted(path for path in docs.glob(pattern)
                           if path.stat().st_mtime_ns != before.get(path))
            if not found:
                raise SystemExit(f"{entry.name}: {pattern} was not made")
            _list(manifest, docs, found, entry, made)
        print(f"  {time.perf_counter() - started:.0f} s", flush=True)
        write_manifest(docs, manifest)
    return skipped


def _list(manifest: Dict[str, Dict[str, str]], docs: Path,
          figures: Sequence[Path], entry: Entry, made: str) -> None:
    """Lists ``figures`` (files in ``docs``) in ``manifest`` as made by
    ``entry`` at commit ``made``."""
    for figure in figures:
        manifest[figure.relative_to(docs).as_posix()] = {
            "command": entry.command, "made_at": made}


def write_manifest(docs: Path, manifest: Dict[str, Dict[str, str]]):
    """Writes ``manifest``, without the figures that are gone."""
    manifest = {name: made for name, made in manifest.items()
                if (docs / name).is_file()}
    (docs / MANIFEST).parent.mkdir(parents=True, exist_ok=True)
    (docs / MANIFEST).write_text(json.dumps(manifest, indent=1,
                                            sort_keys=True) + "\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="only the entries that take a minute or two")
    parser.add_argument("--only", nargs="+", metavar="NAME",
                        choices=[entry.name for entry in ENTRIES])
    parser.add_argument("--docs", type=Path, default=DOCS)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--record", metavar="NAME",
                        choices=[entry.name for entry in ENTRIES])
    parser.add_argument("--made-at", metavar="COMMIT")
    args = parser.parse_args()
    if args.record:
        entry = next(e for e in ENTRIES if e.name == args.record)
        manifest = read_manifest(args.docs)
        for pattern in entry.figures:
            _list(manifest, args.docs, sorted(args.docs.glob(pattern)),
                  entry, args.made_at or commit())
        write_manifest(args.docs, manifest)
        return 0
    entries = [entry for entry in ENTRIES
               if (not args.quick or entry.quick)
               and (not args.only or entry.name in args.only)]
    regenerate(entries, args.docs.resolve(), args.workers)
    return 0


if __name__ == "__main__":
    sys.exit(main())
