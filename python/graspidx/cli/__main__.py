"""``python -m graspidx.cli``: the command line (as ``python -m graspidx``)."""

import sys

from . import main

sys.exit(main())
