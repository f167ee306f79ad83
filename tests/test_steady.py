"""The steady-state monitor on synthetic window sequences (no DEM)."""
import math

import pytest
from chuteflow.simulate import SteadyMonitor, WindowStats

P = {"min_travel": 20.0, "steady_flux_tol": 0.02, "steady_profile_tol": 0.08,
     "steady_loss_tol": 0.1, "measure_windows": 3, "jam_top_speed": 0.1, "jam_windows": 3}


def feed(monitor, windows, width=10.0):
    out = []
    for i, w in enumerate(windows):
        flux, change, *rest = w
        flux_all = rest[0] if len(rest) > 0 else flux
        top = rest[1] if len(rest) > 1 else 1.0
        balanced = rest[2] if len(rest) > 2 else True
        out.append(monitor.window(WindowStats(i * width, (i + 1) * width, flux, change,
                                              flux_all, top, balanced)))
    return out


def test_onset_needs_min_travel_flux_and_profile_agreement():
    m = SteadyMonitor(P, closed=True)
    v = feed(m, [(1.0, math.inf), (1.0, 0.01), (1.0, 0.2), (1.0, 0.01), (1.0, 0.01), (1.0, 0.01)])
    # windows 0, 1 start before 20 d; window 2's profile moved; onset at window 3 (30 d)
    assert [x.measuring for x in v] == [False, False, False, True, True, True]
    assert m.onset == 30.0 and v[-1].done and not v[-2].done
    assert m.flags == [0, 0, 0, 1, 1, 1]


def test_onset_uses_the_flux_of_two_windows():
    m = SteadyMonitor(P, closed=True)
    # 0.95 fails with its predecessor (0.975); 1.03 alone fails the 2% test, its mean
    # with 0.95 passes
    v = feed(m, [(1.0, 1.0), (1.0, 0.01), (0.95, 0.01), (1.03, 0.01)])
    assert [x.measuring for x in v] == [False, False, False, True]


def test_a_bad_window_withdraws_steady_state_and_unflags_the_measured_ones():
    m = SteadyMonitor(P, closed=True)
    v = feed(m, [(1.0, 1.0), (1.0, 0.01), (1.0, 0.01), (1.0, 0.01), (0.8, 0.01),
                 (1.0, 0.01), (1.0, 0.01), (1.0, 0.01), (1.0, 0.01)])
    assert v[4].lost and not v[4].measuring
    assert m.n_resets == 1
    # the two windows measured before the loss no longer count; onset again at window 6
    assert m.flags == [0, 0, 0, 0, 0, 0, 1, 1, 1]
    assert m.onset == 60.0 and v[-1].done


def test_a_closed_column_that_stops_following_the_plate_is_not_steady():
    closed, free = SteadyMonitor(P, closed=True), SteadyMonitor(P, closed=False)
    seq = [(1.0, 1.0, 0.8), (1.0, 0.01, 0.8), (1.0, 0.01, 0.8), (1.0, 0.01, 0.8)]
    assert not any(x.measuring for x in feed(closed, seq))
    assert feed(free, seq)[-1].measuring  # a free surface may still be dilating


def test_done_wins_over_a_jam_in_the_same_window():
    m = SteadyMonitor(P, closed=True)
    v = feed(m, [(1.0, 1.0, 1.0, 1.0)] * 2 + [(1.0, 0.01, 1.0, 0.05)] * 3)
    assert v[-1].done and not v[-1].jammed


def test_a_standing_column_top_is_a_jam_after_its_windows():
    m = SteadyMonitor({**P, "measure_windows": 10}, closed=True)
    seq = [(1.0, 1.0, 1.0, 1.0)] * 2 + [(1.0, 0.01, 1.0, 0.05)] * 3
    v = feed(m, seq)
    assert [x.jammed for x in v] == [False, False, False, False, True]
    # slow windows before min_travel do not count; a moving top resets the count
    m2 = SteadyMonitor({**P, "jam_windows": 2, "measure_windows": 10}, closed=True)
    v2 = feed(m2, [(1.0, 1.0, 1.0, 0.0), (1.0, 0.5, 1.0, 0.05), (1.0, 0.5, 1.0, 0.5),
                   (1.0, 0.5, 1.0, 0.05), (1.0, 0.5, 1.0, 0.05)])
    assert [x.jammed for x in v2] == [False, False, False, False, True]


def test_an_unbalanced_lid_delays_onset():
    m = SteadyMonitor(P, closed=True)
    v = feed(m, [(1.0, 1.0), (1.0, 0.01), (1.0, 0.01, 1.0, 1.0, False), (1.0, 0.01)])
    assert [x.measuring for x in v] == [False, False, False, True]


@pytest.mark.parametrize("key", ["jam_windows", "measure_windows"])
def test_thresholds_come_from_the_config(key):
    m = SteadyMonitor({**P, key: 7}, closed=True)
    assert (m.jam_windows if key == "jam_windows" else m.measure_windows) == 7
