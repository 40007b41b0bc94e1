"""``python -m manip.cli``: the ``manip`` command line."""

import sys

from .main import main

sys.exit(main())
