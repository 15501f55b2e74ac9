"""``python -m paminsa_pin``: the ``paminsa`` command (through its launcher, :mod:`paminsa_pin._launch`)."""

import sys

from ._launch import main

if __name__ == "__main__":
    sys.exit(main())
