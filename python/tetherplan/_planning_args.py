"""The command-line options of planning that ``plan`` and ``fly`` share: --threads, --checker."""

from __future__ import annotations

import argparse

from .lowlevel import CHECKERS


def add_planning_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--threads", type=int, default=0, metavar="N",
                        help="planners raced, planner i seeded with seed + i; the path is the "
                             "one found with the fewest collision checks (lowest i on a tie), "
                             "so it does not depend on timing unless the time limit ends the "
                             "would-be winner. 0 (default): one per core; 1: the seed alone, "
                             "as the library's default and before --threads existed")
    parser.add_argument("--checker", choices=tuple(CHECKERS),
                        help="narrowphase of the collision check, overriding the scenario's "
                             "'checker' key: sat (the default) or fcl (FCL/libccd, the "
                             "reference)")
