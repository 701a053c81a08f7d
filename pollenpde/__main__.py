"""Run the ``pollenpde`` command as ``python -m pollenpde``."""

import sys

from .cli import main

sys.exit(main())
