"""`python -m dem.scenes.conveyor SCENE`: the same entry point as `rollcomp conveyor SCENE`.

A launcher only (top-floor code kept here for `python -m`); the stage itself imports nothing of the CLI.
"""
import sys

from pipeline.cli import main

if __name__ == "__main__":
    sys.exit(main(["conveyor", *sys.argv[1:]]))
