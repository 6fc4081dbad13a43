"""``python -m executive.cli``: the same as the ``handlebt`` command."""

import sys

from executive.cli.main import main

sys.exit(main())
