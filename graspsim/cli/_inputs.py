"""Arguments shared by the commands that read glove recordings."""

from __future__ import annotations

import argparse

from graspsim.glove.layouts import OUT_OF_RANGE_FLAG


def add_range_arg(parser: argparse.ArgumentParser) -> None:
    """Add ``--allow-out-of-range``: read raw values outside the layout's range anyway."""
    parser.add_argument(OUT_OF_RANGE_FLAG, action="store_true",
                        help="read raw values outside the layout's range (CyberGlove 0..255) "
                             "instead of refusing the file")
