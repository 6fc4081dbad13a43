"""``python -m handlebt.executive.cli``: the same as the ``handlebt`` command."""

import sys

from handlebt.executive.cli.main import main

if __name__ == "__main__":  # importing it (a docs tool, say) runs nothing
    sys.exit(main())
