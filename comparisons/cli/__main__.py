"""``python -m comparisons.cli``: the same as the ``bearing-crosscheck`` command."""

import sys

from . import main

sys.exit(main())
