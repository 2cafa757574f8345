"""``python -m skeletal``: the command line."""

import sys

from skeletal.cli import main

sys.exit(main())
