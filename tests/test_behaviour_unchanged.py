"""The previous readings still come out bit for bit: for seed 0 the
``episodes.csv`` of a 3-episode 1-DOF run and a 2-episode arm run, with
every previous reading selected
(``roledrake.experiments.readings.PREVIOUS_READINGS``:
the true force unfiltered, sum-form metrics, distance from the start and
the old fuzzy ranges; white operator noise per tick, no impedance
adaptation, a fixed pace), match the files in ``tests/data/before_move/``
(made with ``roledrake run --task TASK --episodes N --seed 0 --no-record
--quiet`` and every previous reading as a ``--set``) byte for byte in every
column those files have; columns added since (the integral metrics, the
oscillation index) are left out.

The files were written before issue 10 and regenerated once, when the
operator's planner moved to the learning period (issue 12): a new movement
then starts at the next planning instant, up to 10 ms later, with the aim
sample of that instant. Under the previous readings that changed THF by
-0.0004 %, -1.1 % and -1.7 % (1-DOF episodes 1-3; completion 5.235 s
unchanged, 7.164 -> 6.892 s, 7.229 -> 6.902 s) and by +0.3 % and +2.1 %
(arm, 7.333 -> 7.352 s, 6.903 -> 7.200 s): a different draw of the
operator's aim scatter, inside the episode-to-episode spread; the per-tick
arithmetic of the white-noise operator is unchanged."""

import csv
import io
import subprocess
import sys
from pathlib import Path

import pytest

from roledrake.config import dump_scenario, load_scenario
from roledrake.experiments.readings import (PREVIOUS_READINGS,
                                           PREVIOUS_READINGS_FILE)
from roledrake.output.results import EPISODE_COLUMNS, column

BEFORE = Path(__file__).parent / "data" / "before_move"


def _columns(text: str, names) -> str:
    """The CSV ``text`` cut to the columns ``names`` of the stored files,
    written as the runner writes it. The stored files name the columns by
    the EpisodeResult fields (``thf``, the sum over ticks, and
    ``completion_time``); episodes.csv now names them with their units
    (``thf_tick_sum``, ``completion_time_s``: ``column``), the numbers
    unchanged."""
    rows = list(csv.DictReader(io.StringIO(text)))
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        writer.writerow([row[column(name)] for name in names])
    return stream.getvalue()


def test_the_stored_columns_are_found_under_their_new_names():
    names = (BEFORE / "one_dof_3_episodes.csv").read_text().splitlines()[0]
    renamed = {name: column(name) for name in names.split(",")}
    assert renamed["thf"] == "thf_tick_sum"
    assert renamed["completion_time"] == "completion_time_s"
    assert set(renamed.values()) <= set(EPISODE_COLUMNS)


@pytest.mark.parametrize("task", ["one_dof", "arm"])
def test_the_overlay_file_and_its_overrides_are_one_scenario(task):
    from_file = load_scenario(PREVIOUS_READINGS_FILE, task=task)
    assert dump_scenario(from_file) == dump_scenario(
        load_scenario(task=task, overrides=PREVIOUS_READINGS))
    assert dump_scenario(from_file) != dump_scenario(load_scenario(task=task))


@pytest.mark.slow
@pytest.mark.parametrize("task, episodes, before", [
    ("one_dof", 3, "one_dof_3_episodes.csv"),
    ("arm", 2, "arm_2_episodes.csv"),
])
def test_previous_readings_write_the_old_episodes_csv(
        tmp_path, task, episodes, before):
    subprocess.run(
        [sys.executable, "-m", "roledrake", "run", "--task", task,
         "--config", str(PREVIOUS_READINGS_FILE),
         "--episodes", str(episodes), "--seed", "0", "--no-record",
         "--quiet", "--out", str(tmp_path)],
        check=True, capture_output=True)
    old = (BEFORE / before).read_text()
    names = old.splitlines()[0].split(",")
    new = (tmp_path / "episodes.csv").read_text()
    assert _columns(new, names).encode() == old.encode()
