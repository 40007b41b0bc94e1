"""``python -m manip.cli``: the ``manip`` command line."""

import sys

from .app import main

sys.exit(main())
