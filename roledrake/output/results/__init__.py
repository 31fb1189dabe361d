"""The figures of episodes and runs, their tables, summaries and files.

A run folder holds (see :data:`RUN_FILES`): ``episodes.csv``,
``last_episode.csv``, ``summary.json`` (strict JSON, null where a figure
is missing, with the run's provenance), ``scenario.yaml``, ``policy.npz``
(the learned Q-table, readable with plain numpy), ``series.csv.gz`` (every
episode's time series, when written), the figures, ``recording.html`` and
``evaluation.csv`` (from ``roledrake evaluate``), and ``manifest.json``
listing them with their sizes and SHA-256
(:class:`roledrake.output.io.ResultSet`).
:func:`load` reads one back, checking every file it reads.

Inside: :mod:`~roledrake.output.results.episode` (the figures and the summary),
:mod:`~roledrake.output.results.writing` (the files, as one set) and
:mod:`~roledrake.output.results.reading` (the files read back and checked).
"""

from roledrake.output.results.episode import (COLUMN_OF, EPISODE_COLUMNS,
                                              EPISODE_FIELDS, SUMMARY_FIELDS,
                                              EpisodeResult, RunResult, column,
                                              comparison_window, learning_summary,
                                              run_summary, summary_lines)
from roledrake.output.results.reading import (POLICY_KEYS, OldFormatError,
                                              SavedRun, load, policy_shape,
                                              read_summary)
from roledrake.output.results.writing import (RUN_FILES, SERIES_AUTO_LIMIT,
                                              all_series_csv, episodes_csv,
                                              policy_npz, series_csv, strict_json,
                                              write_results, write_run_set)

__all__ = [
    "COLUMN_OF", "EPISODE_COLUMNS", "EPISODE_FIELDS", "EpisodeResult",
    "OldFormatError", "POLICY_KEYS", "RUN_FILES", "RunResult",
    "SERIES_AUTO_LIMIT", "SUMMARY_FIELDS", "SavedRun", "all_series_csv",
    "column", "comparison_window", "episodes_csv", "learning_summary",
    "load", "policy_npz", "policy_shape", "read_summary", "run_summary",
    "series_csv", "strict_json", "summary_lines", "write_results",
    "write_run_set",
]
