"""``python -m roledrake``: the ``roledrake`` program."""

import sys

from roledrake.app.program import entry_point

sys.exit(entry_point())
