"""Principal Motion Directions (seed 000): the acquisition protocol and synthetic sessions, the
fit of a hand's PMD basis from glove recordings, its analysis and report, teleoperation through
the m-PMD space and the posture spaces a planner searches.

In the data flow it sits after ``mapping`` (a basis is fitted from the direct mapping of glove
samples) and before ``sim`` and ``pipeline``, which consume bases and spaces; ``hands``,
``glove`` and ``mapping`` never import it.
"""
