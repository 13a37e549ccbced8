"""Run the command line with ``python -m graspsim``."""

from graspsim.cli import main

raise SystemExit(main())
