"""README.md renders in a CommonMark parser (markdown-it-py) as written:
every fence that opens closes, no fence's info string holds prose, and no
code block swallows a paragraph of prose."""

import re
from pathlib import Path

import pytest
from markdown_it import MarkdownIt

README = Path(__file__).parents[1] / "README.md"
# A line of prose: at least six words of letters (punctuation at their
# edges, as in a sentence), nearly nothing else, and none of the symbols
# code and shell lines are made of; a line that starts with a path (a
# listing of files with a note on each) is no prose.
_WORD = re.compile(r"^[A-Za-z][a-z'’]*(?:-[a-z]+)*$")
_CODE = re.compile(r"[=<>{}\[\]\\|_@$~*+]|\(\)|\w\(|::")
_COMMENT = ("#", "//", "--", ">>>")


def _prose_lines(code: str):
    found = []
    for line in code.splitlines():
        text = line.strip()
        if text.startswith("```"):
            found.append(line)          # a fence that did not close
            continue
        if (not text or text.startswith(_COMMENT) or _CODE.search(text)
                or "/" in text.split()[0]):   # a path with its note
            continue
        tokens = [token.strip(".,;:!?\"'`()") for token in text.split()]
        words = sum(bool(_WORD.match(token)) for token in tokens)
        if words >= 6 and words >= 0.8 * len(tokens):
            found.append(line)
    return found


def _fences(text: str):
    return [token for token in MarkdownIt("commonmark").parse(text)
            if token.type == "fence"]


def _problems(text: str):
    problems = []
    for token in _fences(text):
        line = token.map[0] + 1
        if len(token.info.split()) > 1:
            problems.append(f"line {line}: fence info string "
                            f"{token.info!r} holds prose")
        problems += [f"line {line}: prose in a code block: {prose!r}"
                     for prose in _prose_lines(token.content)]
        # A fence left open runs to the end of the document.
        if token.map[1] >= len(text.splitlines()) and not text.rstrip(
                ).endswith(token.markup):
            problems.append(f"line {line}: fence never closed")
    return problems


def test_the_readme_has_no_code_block_swallowing_prose():
    assert _fences(README.read_text()), "README.md has no code block"
    assert _problems(README.read_text()) == []


@pytest.mark.parametrize("broken", [
    # The defect once in the README: a closing fence with prose after it
    # is no closing fence, and the block runs on.
    "```python\nrun = load('x')\n``` Each\nepisode's status says how it "
    "ended.\n\n```bash\nls\n```\n",
    "```bash\nroledrake run\n\nThe arm model ships in the package and the "
    "viewer shows it.\n```\n",
    "Text.\n\n```bash\nroledrake run\n",
    "```text\nroledrake/cli.py  the command\nThe results of a run are "
    "written to the folder it names.\n```\n",
])
def test_a_fence_swallowing_prose_is_caught(broken):
    assert _problems(broken)


def test_code_with_comments_and_calls_is_not_prose():
    fine = ("```python\nfrom roledrake.output.results import load\n\n"
            "run = load(\"roledrake-results\")\n"
            "# The learned policy, frozen, on new seeds.\n```\n\n"
            "```bash\nroledrake run --task one_dof --episodes 3\n```\n")
    assert _problems(fine) == []
