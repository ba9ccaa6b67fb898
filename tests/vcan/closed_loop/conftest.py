# SPDX-License-Identifier: Apache-2.0
"""Fixtures of the vcan closed-loop tier: the real firmware (vsa_firmware --hal can) against the
plant as three ODrive nodes (vsa_can_drives --lockstep) on vcan0, commands and telemetry over LCM,
all inside a private network namespace (private_can.sh, run through host_tools/vm/vcan-run).

Each session's logs go to $VSA_VCAN_OUT/<test> (a --share-rw folder of the VM; default: pytest's
temporary folder). Waits are bounded and event-driven (LCM, the drives' answers, CAN frames);
the test harness (fault injection, a killed firmware, heartbeats) is harness.py.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from vsa_host import can_demo, lcm_util


@pytest.fixture(scope="session", autouse=True)
def private_can_namespace():
    if not can_demo.in_private_can_netns():
        pytest.exit("the vcan closed-loop tier runs in a private network namespace with its own vcan0: "
                    "host_tools/vm/vcan-run -- tests/vcan/closed_loop/private_can.sh python -m pytest ...",
                    returncode=2)
    lcm_util.types()  # fails early, naming the build, if the LCM types are not generated


@pytest.fixture()
def out_dir(request, tmp_path) -> Path:
    """Where this test's session writes its logs."""
    base = os.environ.get("VSA_VCAN_OUT")
    if not base:
        return tmp_path
    path = Path(base) / re.sub(r"[^A-Za-z0-9_.-]", "_", request.node.name)
    path.mkdir(parents=True, exist_ok=True)
    return path
