"""`python -m photomoments`: the photomoments command (app.cli)."""

import sys

from .app.cli import main

sys.exit(main())
