"""Prints the validation table of docs/reference/validation.md (1-DOF task, seed 0).

    python scripts/validation.py            # every row (about 10 min)
    python scripts/validation.py --row ii   # one row
"""

import argparse

from roledrake.experiments import findings

ROWS = {
    "i": findings.row_variable_damping,
    "i-paced": lambda: findings.row_variable_damping(
        ["operator.pace_adaptation=true"]),
    "ii": findings.row_oscillation_onset,
    "iii": findings.row_minimum_jerk,
    "iv": findings.row_force_direction,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--row", choices=sorted(ROWS),
                        help="run one row only")
    args = parser.parse_args()
    rows = ([ROWS[args.row]()] if args.row
            else findings.validation_table())
    print(findings.markdown(rows))
    for row in rows:
        print(f"\n{row.finding}:\n  {row.numbers}")


if __name__ == "__main__":
    main()
