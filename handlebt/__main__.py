"""``python -m handlebt``: the ``handlebt`` command, for an environment whose scripts are not on PATH."""

import sys

from handlebt.executive.cli.main import main

sys.exit(main())
