"""``python -m fuzzyrl``: the command line (see :mod:`fuzzyrl.cli`)."""

from fuzzyrl.cli import main

raise SystemExit(main())
