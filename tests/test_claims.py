"""The claims table's width-trend verdict: a weighted slope with an honest error."""
import numpy as np
import pytest

from chuteflow.figures import width_slope


def test_width_slope_recovers_a_line_and_its_error():
    w = np.array([10.0, 16.0, 28.0, 44.0])
    se = np.array([0.2, 0.2, 0.2, 0.2])
    slope, slope_se = width_slope(w, 3.0 + 0.1 * w, se)
    assert slope == pytest.approx(0.1, abs=1e-9)
    # exact data: the error is the errors' own, sigma / sqrt(sum (w - mean w)^2)
    assert slope_se == pytest.approx(0.2 / np.sqrt(np.sum((w - w.mean()) ** 2)), rel=1e-6)


def test_width_slope_error_grows_with_scatter_beyond_the_errors():
    w = np.array([10.0, 16.0, 28.0, 44.0])
    se = np.full(4, 0.1)
    _, tight = width_slope(w, np.array([5.0, 5.0, 5.0, 5.0]), se)
    s, loose = width_slope(w, np.array([5.0, 6.0, 4.0, 5.5]), se)
    assert loose > 3 * tight
    assert abs(s) < 2 * loose
