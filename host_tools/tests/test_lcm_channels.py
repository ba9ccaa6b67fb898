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
