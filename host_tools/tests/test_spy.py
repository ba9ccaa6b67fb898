# SPDX-License-Identifier: Apache-2.0
"""lcm-spy finds our types: by fingerprint in its own type database, and on screen under Xvfb
with a telemetry_t publisher in the same private namespace (a screenshot to look at)."""
from __future__ import annotations

import shutil

import pytest

from test_session_helpers import png_size, require_private_netns, run_tool
from vsa_host import spy


def prerequisites() -> None:
    require_private_netns()
    for tool, package in (("Xvfb", "xvfb"), ("import", "imagemagick"), ("java", "openjdk-17-jdk-headless")):
        if shutil.which(tool) is None:
            pytest.skip(f"{tool} is not installed (host_tools/vsa setup installs {package})")
    try:
        spy.types_jar()
    except spy.SpyError as e:
        pytest.skip(str(e))


def test_lcm_spy_decodes_our_types_under_xvfb(tmp_path):
    prerequisites()
    shot = tmp_path / "lcm-spy.png"
    done = run_tool("spy", "--selftest", "--screenshot", str(shot), timeout=180)
    assert done.returncode == 0, done.stdout + done.stderr
    for name in ("telemetry_t", "actuator_command_t", "event_t", "plant_state_t", "identity_t", "identity_request_t"):
        assert f"{name}: lcm-spy decodes it as vsa_lcm.{name}" in done.stdout
    assert "Found 9 LCM types" in done.stdout
    w, h = png_size(shot)
    assert (w, h) == (1440, 900) and shot.stat().st_size > 20_000


def test_spy_without_a_display_says_so(monkeypatch):
    prerequisites()
    env = {k: v for k, v in __import__("os").environ.items() if k != "DISPLAY"}
    done = run_tool("spy", "--no-netns", env=env)
    assert done.returncode == 2
    assert "DISPLAY is not set" in done.stderr and "--selftest" in done.stderr
