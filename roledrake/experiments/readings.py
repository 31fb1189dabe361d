"""The readings roledrake made before its current defaults:
``previous_readings.yaml`` beside this module, a partial scenario that
``roledrake run --config`` reads as it is, and :data:`PREVIOUS_READINGS`,
the same as ``--set`` overrides (``field.sub=value``) for composing with
other overrides. ``tests/test_behaviour_unchanged.py`` regenerates the
earlier bench's results with them.
"""

import json
from pathlib import Path
from typing import Tuple

import yaml

#: The overlay file.
PREVIOUS_READINGS_FILE = Path(__file__).with_name("previous_readings.yaml")


def overlay_overrides(path: Path) -> Tuple[str, ...]:
    """The leaves of the partial scenario at ``path`` as overrides, in the
    file's order."""
    def leaves(data, prefix=""):
        for key, value in data.items():
            if isinstance(value, dict):
                yield from leaves(value, f"{prefix}{key}.")
            else:
                text = value if isinstance(value, str) else json.dumps(value)
                yield f"{prefix}{key}={text}"
    return tuple(leaves(yaml.safe_load(path.read_text())))


PREVIOUS_READINGS = overlay_overrides(PREVIOUS_READINGS_FILE)
