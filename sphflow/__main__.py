"""``python -m sphflow ...``: the ``sphflow`` command."""

import sys

from .cli import main

sys.exit(main())
