"""``python -m handlebt.executive.cli``: the same as the ``handlebt`` command."""

import sys

from handlebt.executive.cli.main import main

sys.exit(main())
