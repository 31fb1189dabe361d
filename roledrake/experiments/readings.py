"""The readings roledrake made before its current defaults:
``previous_readings.yaml`` beside this module, a partial scenario that
``roledrake run --config`` reads as it is, and :data:`PREVIOUS_READINGS`,
the same as ``--set`` overrides (``field.sub=value``) for composing with
other overrides. ``tests/test_behaviour_unchanged.py`` regenerates the
earlier bench's results with them.
"""

from pathlib import Path

import yaml

from roledrake.config.load import override_items

#: The overlay file.
PREVIOUS_READINGS_FILE = Path(__file__).with_name("previous_readings.yaml")
PREVIOUS_READINGS = tuple(
    f"{field}={text}" for field, text in
    override_items(yaml.safe_load(PREVIOUS_READINGS_FILE.read_text())))
