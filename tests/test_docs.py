"""The documentation is a manual, not a diary: README.md and every page
under docs/ (CHANGELOG.md holds the history) name no issue, no commit and
no machine path, tell no run-by-run story, stay within their size, link
only to files that exist, and are all reachable from the README.

Pages written by commands (``roledrake bench --out docs/bench_results*``)
are not hand-written: they are neither scanned nor counted, but a link to
them must still resolve."""

import re
from pathlib import Path

import pytest
from markdown_it import MarkdownIt

from test_readme import _problems

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
# Folders whose Markdown a command writes (the bench's boards).
GENERATED = ("bench_results",)
README_LINES = 120
DOCS_LINES = 2500


def _generated(path: Path) -> bool:
    return any(part.startswith(GENERATED)
               for part in path.relative_to(DOCS).parts[:-1])


def doc_pages():
    return sorted(path for path in DOCS.rglob("*.md")
                  if not _generated(path))


def pages():
    return [README, *doc_pages()]


def _name(path: Path) -> str:
    return str(path.relative_to(ROOT))


# What a manual does not hold. Each pattern is searched line by line.
ISSUE = re.compile(r"\bissues?\s*#?\d+|(?<![\w&/#])#\d{1,5}\b(?![\w-])",
                   re.I)
# A commit hash: 7 to 40 lowercase hex characters with at least one digit
# and one letter, as a word of its own (not 0x..., not inside a longer
# hex string such as a SHA-256 digest).
COMMIT = re.compile(r"(?<![\w.-])(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])"
                    r"[0-9a-f]{7,40}(?![\w-])")
MACHINE_PATH = re.compile(r"/work/|/tmp/|/home/|/root/|[A-Za-z]:\\\\|"
                          r"[A-Za-z]:\\(?=\w)")
DIARY = re.compile(r"previous run|the earlier run|before issue|"
                   r"this session|last session", re.I)
CHECKS = {"an issue reference": ISSUE, "a commit hash": COMMIT,
          "a machine path": MACHINE_PATH, "run-diary prose": DIARY}


def findings(text: str):
    """(line number, what, match) for every line that breaks a rule."""
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        for what, pattern in CHECKS.items():
            found += [(number, what, match.group(0))
                      for match in pattern.finditer(line)]
    return found


@pytest.mark.parametrize("page", pages(), ids=_name)
def test_no_history_outside_the_changelog(page):
    found = findings(page.read_text(encoding="utf-8"))
    assert found == [], "\n".join(
        f"{_name(page)}:{line}: {what}: {text!r}"
        for line, what, text in found)


@pytest.mark.parametrize("line, what", [
    ("as issue 10 asked", "an issue reference"),
    ("fixed in #26", "an issue reference"),
    ("Issues 3 and 4", "an issue reference"),
    ("measured on e42f8e3", "a commit hash"),
    ("at 90e3e5c, quiet machine", "a commit hash"),
    ("roledrake 0.1.0 from /work/main/roledrake", "a machine path"),
    ("--out /tmp/after", "a machine path"),
    ("C:\\Users\\me", "a machine path"),
    ("The previous run of this page", "run-diary prose"),
    ("not checked in this session", "run-diary prose"),
    ("as before issue 12", "run-diary prose"),
])
def test_each_kind_of_history_is_caught(line, what):
    assert what in [kind for _, kind, _ in findings(line)]


@pytest.mark.parametrize("line", [
    "colour #808080 and #ff8800",
    "SHA-256 " + "3f" * 32,
    "0x1f2e3d4c5b",
    "a 1e308 kg panel, 2.5e-11 relative",
    "`fig08_oes.png`, bench_thf_N_s.png, step 1 of 2",
    "~/.cache/roledrake/oracle/",
    "OES 1.76e+04 [1.2e+04, 2.59e+04]",
    "ends the session; the decade 1990s",
])
def test_ordinary_text_is_not_history(line):
    assert findings(line) == []


def _count(paths):
    return sum(len(path.read_text(encoding="utf-8").splitlines())
               for path in paths)


def test_the_readme_is_at_most_120_lines():
    lines = _count([README])
    assert lines <= README_LINES, (
        f"README.md has {lines} lines, more than {README_LINES}")


def test_the_docs_are_at_most_2500_lines_in_all():
    counts = {_name(path): _count([path]) for path in doc_pages()}
    total = sum(counts.values())
    assert total <= DOCS_LINES, (
        f"docs/**/*.md has {total} lines in all, more than {DOCS_LINES}: "
        + ", ".join(f"{name} {n}" for name, n in counts.items()))


def links(text: str):
    """Every link and image target of a Markdown text."""
    targets = []

    def walk(tokens):
        for token in tokens:
            if token.type == "link_open":
                targets.append(token.attrGet("href"))
            elif token.type == "image":
                targets.append(token.attrGet("src"))
            if token.children:
                walk(token.children)

    walk(MarkdownIt("commonmark").parse(text))
    return targets


def _relative(target: str) -> bool:
    return not (re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I)
                or target.startswith(("#", "/")))


@pytest.mark.parametrize("page", pages(), ids=_name)
def test_every_relative_link_resolves(page):
    broken = []
    for target in links(page.read_text(encoding="utf-8")):
        if not _relative(target):
            continue
        path = target.split("#", 1)[0]
        if path and not (page.parent / path).exists():
            broken.append(target)
    assert broken == [], f"{_name(page)}: links to missing files: {broken}"


def test_the_readme_links_every_page():
    linked = {(ROOT / target.split("#", 1)[0]).resolve()
              for target in links(README.read_text(encoding="utf-8"))
              if _relative(target)}
    missing = [_name(path) for path in doc_pages()
               if path.resolve() not in linked]
    assert missing == [], f"README.md links none of: {missing}"


@pytest.mark.parametrize("page", doc_pages(), ids=_name)
def test_no_code_block_swallows_prose(page):
    assert _problems(page.read_text(encoding="utf-8")) == []


def test_a_broken_link_and_a_generated_page_are_told_apart():
    text = "[board](bench_results/leaderboard.md) [gone](nowhere.md)"
    assert links(text) == ["bench_results/leaderboard.md", "nowhere.md"]
    assert _generated(DOCS / "bench_results_arm" / "leaderboard.md")
    assert not _generated(DOCS / "guide" / "bench.md")
