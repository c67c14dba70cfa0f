"""``python -m graindem``: the same as the ``graindem`` command."""

import sys

from .cli import main

sys.exit(main())
