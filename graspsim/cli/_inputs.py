"""Arguments shared by the commands that read glove recordings or run glove sessions."""

from __future__ import annotations

import argparse

from graspsim.glove.layouts import OUT_OF_RANGE_FLAG


def add_range_arg(parser: argparse.ArgumentParser) -> None:
    """Add ``--allow-out-of-range``: read raw values outside the layout's range anyway."""
    parser.add_argument(OUT_OF_RANGE_FLAG, action="store_true",
                        help="read raw values outside the layout's range (CyberGlove 0..255) "
                             "instead of refusing the file")


def add_grasp_args(parser: argparse.ArgumentParser) -> None:
    """Add ``--grasp`` (where a session's trials take their grasp) and ``--refine-budget``."""
    from graspsim.cli._numbers import positive_int
    from graspsim.pipeline.session import GRASP_SOURCES

    parser.add_argument("--grasp", choices=GRASP_SOURCES, default="glove",
                        help="where each trial's grasp comes from: glove (default: the glove's "
                             "mapped grasp, tried as it is and refined by a short planner "
                             "search around it; both verdicts are reported), rule (the rule "
                             "plan of the type), library (the hand's shipped plan when there "
                             "is one), search (a full planner search per case)")
    parser.add_argument("--refine-budget", type=positive_int, default=96,
                        help="stage-1 candidates of the glove grasp's refining search "
                             "(default 96: about a second per hand here)")
