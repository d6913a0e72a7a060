#!/usr/bin/env python3
"""Planning demo: the ext-ZMP preview-control PG for stepping in place with hand wrenches, plotted to a PNG.

    python scripts/plan_pg.py [SCENARIO] [--out DIR] [--set key=value ...]

Same as ``lomanip plan``; default scenario diagrams/plan_demo.yaml.
"""

import sys

from lomanip.cli import main

if __name__ == "__main__":
    sys.exit(main(["plan", *sys.argv[1:]]))
