"""``python -m handlebt``: the ``handlebt`` command, for an environment whose scripts are not on PATH."""

import sys

from handlebt.executive.cli.main import main

if __name__ == "__main__":  # importing it (a docs tool, say) runs nothing
    sys.exit(main())
