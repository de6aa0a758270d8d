"""``python -m robid``: the robid command line."""

import sys

from .cli import main

sys.exit(main())
