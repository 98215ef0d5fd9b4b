"""``python -m sim.trackgen``: see ``sim.trackgen.cli``."""

from sim.trackgen.cli import main

raise SystemExit(main())
