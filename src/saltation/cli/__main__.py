"""``python -m saltation.cli``."""

import sys

from . import main

sys.exit(main())
