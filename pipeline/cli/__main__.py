"""``python -m pipeline.cli``: the same entry point as ``rollcomp``."""
import sys

from .main import main

sys.exit(main())
