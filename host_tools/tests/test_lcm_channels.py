# SPDX-License-Identifier: Apache-2.0
"""Channel names of named actuators: one rule (lcm_util.channel, as vsa::ChannelName), the name's
rule (as the config reader's), and the regex vsa record uses for one actuator."""
from __future__ import annotations

import re

import pytest

from test_session_helpers import run_tool
from vsa_host import lcm_util


def test_an_unnamed_actuator_keeps_todays_channels():
    assert lcm_util.channel(lcm_util.TELEMETRY) == "VSA_TELEMETRY"
    assert lcm_util.channel(lcm_util.IDENTITY, "") == "VSA_IDENTITY"


def test_a_named_actuators_channels_are_prefixed():
    assert lcm_util.channel(lcm_util.TELEMETRY, "knee") == "knee/VSA_TELEMETRY"
    assert lcm_util.channel(lcm_util.PLANT_STATE, "left_hip-2") == "left_hip-2/VSA_PLANT_STATE"
    assert lcm_util.split_channel("knee/VSA_EVENTS") == ("knee", "VSA_EVENTS")
    assert lcm_util.channel_type("knee/VSA_IDENTITY") == "identity_t"
    assert lcm_util.channel_type("VSA_COMMAND") == "actuator_command_t"


@pytest.mark.parametrize("bad", ["Knee", "2knee", "knee/x", "kn ee", "a" * 33, "-knee", "kné"])
def test_a_bad_name_is_refused_with_the_rule(bad):
    with pytest.raises(lcm_util.LcmUtilError, match="1..32 characters of a-z, 0-9, '_' and '-', starting with a"):
        lcm_util.channel(lcm_util.TELEMETRY, bad)


def test_the_record_regex_takes_exactly_one_actuators_channels():
    knee = re.compile(lcm_util.actuator_channels_regex("knee"))
    for c in lcm_util.CHANNELS:
        assert knee.fullmatch(f"knee/{c}")
        assert not knee.fullmatch(f"hip/{c}") and not knee.fullmatch(c) and not knee.fullmatch(f"kneeX/{c}")
    assert not knee.fullmatch("knee/VSA_TELEMETRYX")
    unnamed = re.compile(lcm_util.actuator_channels_regex(""))
    assert unnamed.fullmatch("VSA_TELEMETRY") and not unnamed.fullmatch("knee/VSA_TELEMETRY")
    # A '-' or '_' in the name is matched literally (escaped), never as a regex range.
    assert re.compile(lcm_util.actuator_channels_regex("a-b")).fullmatch("a-b/VSA_EVENTS")


def test_record_refuses_channels_with_actuator():
    done = run_tool("record", "--actuator", "knee", "--channels", ".*", "--no-netns")
    assert done.returncode == 2 and "exclude each other" in done.stderr
    done = run_tool("record", "--actuator", "Knee", "--no-netns")
    assert done.returncode == 2 and "starting with a letter" in done.stderr


def test_plot_takes_a_named_actuators_telemetry_from_a_log(tmp_path, capsys):
    import lcm

    from vsa_host import plot

    T = lcm_util.types()
    log_path = tmp_path / "knee.lcmlog"
    log = lcm.EventLog(str(log_path), "w", overwrite=True)
    for i in range(50):
        m = T.telemetry_t()
        m.utime, m.cycle, m.enabled, m.q_l_rad, m.k_Nm_per_rad = i * 10000, i * 10, True, 0.01 * i, 80.0
        m.k_lo_Nm_per_rad, m.k_hi_Nm_per_rad, m.period_s, m.read_s, m.compute_s = 21.6, 1066.0, 1e-3, 5e-5, 1e-5
        log.write_event(m.utime, lcm_util.channel(lcm_util.TELEMETRY, "knee"), m.encode())
    log.close()
    assert plot.main([str(log_path), "--out", str(tmp_path / "plots")]) == 2
    assert "has no VSA_TELEMETRY messages (channels: knee/VSA_TELEMETRY)" in capsys.readouterr().err
    assert plot.main([str(log_path), "--out", str(tmp_path / "plots"), "--actuator", "knee"]) == 0
    assert (tmp_path / "plots" / "positions.png").stat().st_size > 10_000
