"""``python -m microscope_support``: the command line (see :mod:`microscope_support.cli`)."""

import sys

from microscope_support.cli import main

sys.exit(main())
