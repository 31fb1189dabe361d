"""How the room to win depends on the operator: the oracle on the 1-DOF
model at the nominal operator and with one operator parameter changed.

The precision-phase arm stiffness (``operator.stiffness_precision``, 800
N/m) is what makes the phases differ; it is run at 0.5x and 2x. The
insertion speed (``operator.insertion_speed``, 0.1 m/s, a modelling
choice without a measured source: docs/reference/operator.md) is run at 0.5x and 2x
as the unsourced parameter. Each oracle is the default one (training
seeds 0-2 x 2 installations, held-out seeds 100-107 x 2, nominal
operator otherwise) searched by coordinate descent from the best fixed
role, which on the nominal operator finds the exhaustive optimum when
run on the exhaustive table (printed first, from the result file of
``roledrake oracle`` if one is kept, else searched now). Nothing is
tuned: every setting is a fixed multiple of the default.

Run: python scripts/room_sensitivity.py [--workers 2] [--set FIELD=VALUE]
About 15 min on 2 idle cores when the nominal exhaustive search is kept.
"""

import argparse
import dataclasses
import time

from roledrake.experiments.oracle import (coordinate_on_table, run_oracle,
                                          schedule_text)
from roledrake.experiments.presets import ORACLE, OracleSearch
from roledrake.experiments.report import markdown_table
from roledrake.sweep import worker_pool

SETTINGS = (
    ("nominal", ()),
    ("stiffness_precision 400 N/m (0.5x)",
     ("operator.stiffness_precision=400.0",)),
    ("stiffness_precision 1600 N/m (2x)",
     ("operator.stiffness_precision=1600.0",)),
    ("insertion_speed 0.05 m/s (0.5x)", ("operator.insertion_speed=0.05",)),
    ("insertion_speed 0.2 m/s (2x)", ("operator.insertion_speed=0.2",)),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--set", dest="overrides", action="append",
                        default=[], metavar="FIELD=VALUE",
                        help="a scenario override for every search "
                             "(e.g. task.settle_time=0)")
    args = parser.parse_args()
    started = time.perf_counter()
    exhaustive = ORACLE["one_dof"]
    coordinate = dataclasses.replace(exhaustive,
                                     search=OracleSearch.COORDINATE.value)
    rows = []
    with worker_pool(args.workers) as pool:
        full = run_oracle("one_dof", exhaustive, pool, args.overrides)
        found = coordinate_on_table(full)
        print(f"nominal: exhaustive optimum {schedule_text(full.oracle)}; "
              f"coordinate descent on its table finds "
              f"{schedule_text(found)}"
              f" ({'the same' if found == full.oracle else 'another'})")
        for label, extra in SETTINGS:
            result = run_oracle("one_dof", coordinate, pool,
                                (*args.overrides, *extra))
            rows.append({
                "operator": label,
                "best fixed alpha_1": f"{result.best_fixed:g}",
                "oracle (transport, approach, insertion)":
                    schedule_text(result.oracle),
                "training OES oracle / best fixed":
                    f"{result.training_room:.3f}",
                "held-out OES best fixed": result.fixed.text(),
                "held-out OES oracle": result.scheduled.text(),
                "held-out oracle / best fixed": result.ratio.text(),
                "compute (s)": f"{result.compute_time:.0f}"})
    print(markdown_table(rows), end="")
    print(f"total {time.perf_counter() - started:.0f} s wall with "
          f"{args.workers} workers")


if __name__ == "__main__":
    main()
