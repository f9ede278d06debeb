"""``python -m vibrolib``: the same command line as ``vibrolib``."""

import sys

from .cli import main

sys.exit(main())
