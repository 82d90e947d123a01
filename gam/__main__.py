"""``python -m gam``: the ``gam`` command."""

import sys

from .cli import main

sys.exit(main())
