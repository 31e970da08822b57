"""``python -m wbj.experiments.realrobot``: the same as ``python -m wbj realrobot``."""

from wbj.experiments.realrobot.cli import main

raise SystemExit(main())
