"""``python -m pmctl``: the same command line as the ``pmctl`` console script."""

import sys

from pmctl.cli import main

if __name__ == "__main__":
    sys.exit(main())
