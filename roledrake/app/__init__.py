"""The application: the ``roledrake`` program, its commands and the
library's use cases (:func:`roledrake.run`, evaluation, the live mode)."""
