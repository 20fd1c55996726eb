"""``python -m footsee.cli``: the same as the ``footsee`` command."""

import sys

from . import main

sys.exit(main())
