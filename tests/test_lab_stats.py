"""chuteflow.lab.stats: a difference over errors from few seeds read at its real weight."""
import math

import pytest
from chuteflow.lab.stats import normal_equivalent, welch_dof
from scipy import stats


def test_known_errors_have_infinite_dof_and_leave_z_unchanged():
    assert welch_dof(1.0, math.inf, 2.0, math.inf) == math.inf
    assert normal_equivalent(2.5, math.inf) == 2.5


def test_welch_dof_of_two_equal_variances_is_their_pooled_dof():
    assert welch_dof(1.0, 3, 1.0, 3) == pytest.approx(6.0)
    # one side known: the other side's dof
    assert welch_dof(1.0, 3, 1.0, math.inf) == pytest.approx(12.0)
    assert welch_dof(1.0, 3, 0.0, math.inf) == pytest.approx(3.0)


def test_a_t_at_few_dof_is_a_smaller_normal_z_with_the_same_tail():
    t975 = stats.t.isf(0.025, 1)            # 12.7: two-sided 5% at one dof
    assert normal_equivalent(t975, 1) == pytest.approx(1.95996, abs=1e-4)
    assert normal_equivalent(-t975, 1) == pytest.approx(-1.95996, abs=1e-4)
    assert abs(normal_equivalent(3.0, 3)) < 3.0
    assert math.isnan(normal_equivalent(math.nan, 3))
