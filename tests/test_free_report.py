"""Free joints report what they did: realised amplitudes in the summary, titles that say which
joint is free, and the exported load of a free joint the one the coupled solver integrated
(issue 20, item 5)."""

from __future__ import annotations

import numpy as np
import pytest

from caudal.config.parse import case_from_dict
from caudal.drive.harmonics import cycle_window
from caudal.plots.common import case_title

SPRING_ONLY_YAW = {"motion": {"h0": 0.075, "frequency": 0.8},
                   "joints": {"yaw": {"mode": "free", "parallel_stiffness": 2.0}}}


@pytest.fixture(scope="module")
def free_yaw():  # the default numerics: 6 cycles of 256 steps
    from caudal.simulation import simulate

    return simulate(case_from_dict(SPRING_ONLY_YAW))


def test_water_does_no_work_on_a_spring_only_joint(free_yaw) -> None:
    columns = free_yaw.timeseries()
    t, moment, rate = (columns[n][0] for n in ("t", "M", "thetadot"))
    theta, m_a = columns["theta"][0], columns["M_a"][0]
    win = cycle_window(t, free_yaw.case.motion.period, 2)
    power = moment * rate
    work, absolute = win.mean(power), win.mean(np.abs(power))
    # zero in a periodic state; the chaotic far wake keeps cycles from repeating exactly, and
    # the undamped joint trades energy with it from cycle to cycle: on the compiled march the
    # water's work per cycle is +0.37, +0.37, -1.93, +2.05, +0.09 % of the absolute over cycles
    # 2-6 (1.06 % over the last two), and the forward speed changed by 1e-15 to 1e-14 relative
    # (13 runs per march) gives 0.02-0.47 % (Python march) and 0.02-0.41 % (compiled) over the
    # last two; a wrong sign or a lost term gives ~100 %
    assert abs(work) < 0.015 * absolute
    # the drive's load is the parallel spring's, -k theta, to the solver's residual
    scale = float(np.max(np.abs(m_a)))
    assert float(np.max(np.abs((m_a + 2.0 * theta)[win.index]))) < 1e-5 * scale


def test_free_joint_summary_gives_realised_amplitudes(free_yaw) -> None:
    summary = free_yaw.summary()
    realised = summary["realised"]["theta_amplitude_deg"]
    assert realised > 1.0
    assert summary["theta0_deg"] == pytest.approx(realised, rel=1e-12)
    assert summary["h0"] == pytest.approx(0.075)


def test_titles_say_which_joint_is_free(free_yaw) -> None:
    title = case_title(free_yaw.case)
    assert "yaw free" in title and "theta0 = 0 deg" not in title


def test_map_title_says_which_joint_is_free() -> None:
    from caudal.plots.maps import _fixed_text

    class Table:
        attrs = {"fixed_case_toml": '[motion]\nh0 = 0.075\n[joints.yaw]\nmode = "free"\n'
                                    "parallel_stiffness = 2.0\n"}

    assert "yaw free" in _fixed_text(Table(), set())
