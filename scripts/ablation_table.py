"""Writes the table "The paper's method, ablated" of docs/guide/allocators.md
from a default bench's output (``roledrake bench --out DIR``: its
runs.csv and leaderboard.csv; see roledrake/experiments/ablation.py).

Run: python scripts/ablation_table.py BENCH_OUT_DIR [--docs docs/guide/allocators.md]
     (--print: print the table instead of rewriting the section)
"""

import argparse
import sys
from pathlib import Path

from roledrake.experiments.ablation import ablation_table, replace_section


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bench", type=Path, help="a bench's --out folder")
    parser.add_argument("--docs", type=Path,
                        default=Path(__file__).resolve().parent.parent
                        / "docs" / "guide" / "allocators.md")
    parser.add_argument("--print", dest="only_print", action="store_true")
    args = parser.parse_args(argv)
    try:
        table = ablation_table(
            (args.bench / "runs.csv").read_text(encoding="utf-8"),
            (args.bench / "leaderboard.csv").read_text(encoding="utf-8"))
        if args.only_print:
            print(table, end="")
            return 0
        text = replace_section(args.docs.read_text(encoding="utf-8"), table)
    except (OSError, ValueError) as error:
        print(f"ablation_table: {error}", file=sys.stderr)
        return 2
    args.docs.write_text(text, encoding="utf-8")
    print(f"wrote the ablation table to {args.docs}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
