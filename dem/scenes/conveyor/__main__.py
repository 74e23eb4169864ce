"""``python -m dem.scenes.conveyor SCENE --fill F --omega-rpm W --out DIR`` (see :func:`cli.main`)."""
import sys

from .cli import main

sys.exit(main())
