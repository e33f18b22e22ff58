"""``python -m comparisons.cli``: the same as the ``bearing-crosscheck`` command."""

from . import run

run()
