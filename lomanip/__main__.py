"""``python -m lomanip``: the ``lomanip`` command (lomanip.entry)."""

import sys

from lomanip.entry import main

sys.exit(main())
