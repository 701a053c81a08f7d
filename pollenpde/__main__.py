"""Run the ``pollenpde`` command as ``python -m pollenpde``."""

import sys

from .app.cli import main

sys.exit(main())
