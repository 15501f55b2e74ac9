"""``python -m paminsa_pin``: the ``paminsa`` command (through its launcher, :mod:`paminsa_pin._launch`)."""

import sys

try:  # a Ctrl-C before the launcher's handling is in place is an interrupt as well
    from ._launch import main
except KeyboardInterrupt:
    print("paminsa: interrupted", file=sys.stderr, flush=True)
    raise SystemExit(130) from None

if __name__ == "__main__":
    sys.exit(main())
