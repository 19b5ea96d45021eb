"""The movie's window: around the body over every frame, none without a body."""

import numpy as np

from sphflow.analysis.movie import body_window


def test_the_window_follows_the_body_over_every_frame_and_a_tank_has_none():
    kind = np.array([0, 0, 2, 2])
    x = np.array([[0.0, 2.0, 0.9, 1.1], [0.0, 2.0, 0.9, 1.1]])
    y = np.array([[0.5, 0.5, 1.2, 1.3], [0.5, 0.5, 0.9, 1.0]])  # the body sinks to 0.9
    attrs = {"breadth": 0.2, "water_depth": 1.0}
    x0, x1, y0, y1 = body_window(x, y, kind, attrs)
    assert np.isclose(x0, 1.0 - 0.16) and np.isclose(x1, 1.0 + 0.16)
    assert np.isclose(y0, 0.9 - 0.09) and np.isclose(y1, 1.3 + 0.06)
    assert body_window(x, y, np.zeros(4, int), attrs) is None
