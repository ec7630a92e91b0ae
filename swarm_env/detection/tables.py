"""The exogenous detector's state tables: which column or row holds what.

The kernels of :mod:`~swarm_env.detection.distance`, :mod:`~swarm_env.detection.confirmation` and
:mod:`~swarm_env.detection.motion` and the detector's numpy methods index the same arrays, so the
layout is named once, here.
"""

NEVER = -(2**30)
"""The step of an event that has not happened (older than any real step)."""
VERDICT = DISAGREE, AGREE, CHECKED, DOUBTED, SUSPECT = tuple(range(5))
"""Columns of the per-pair verdict table, row ``observer * N + subject``: the current runs of
disagreements and agreements, the step of the last check and of the last disagreement, and
whether the observer suspects the subject."""
TOTALS = (
    PREDICTED_X, PREDICTED_Y, TURNED, COMMANDED, LAG, COMPASS_MOVED, COMPASS_JUMPED, OBSTACLE, GPS_X, GPS_Y
) = tuple(range(10))
"""Rows of the motion checks' running totals (the GPS rows hold the position itself)."""


