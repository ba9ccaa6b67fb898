# SPDX-License-Identifier: Apache-2.0
"""The README's bus budget table against the code's (ComputeBusBudget through vsa_can_codec_tool)."""
import json
import re
import subprocess
from pathlib import Path

from vsa_host.paths import binary

ROOT = Path(__file__).resolve().parents[2]
TOOL = "hal/socketcan/vsa_can_codec_tool"


def budget(can_config, actuator_config, rate_hz):
    out = subprocess.run([str(binary(TOOL)), "budget", str(ROOT / can_config), str(ROOT / actuator_config),
                          str(rate_hz)], capture_output=True, text=True, check=True, timeout=60)
    return json.loads(out.stdout)


def test_the_readme_table_is_what_the_code_computes():
    text = (ROOT / "README.md").read_text()
    m = re.search(r"<!-- bus-budget: (\S+) (\S+) (\S+) -->\n(.*?)<!-- /bus-budget -->", text, re.S)
    assert m, "README.md has no bus-budget table"
    can_config, actuator_config, rate = m.group(1), m.group(2), float(m.group(3))
    got = budget(can_config, actuator_config, rate)
    rows = {}
    for line in m.group(4).splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 2 and cells[1].replace(".", "").isdigit():
            rows[cells[0].split(" ")[0]] = float(cells[1])
    assert set(rows) == set(got["frames_per_s"]) | {"total"}, rows
    for kind, value in got["frames_per_s"].items():
        assert rows[kind] == value, f"{kind}: README {rows[kind]}, code {value}"
    assert rows["total"] == got["total_frames_per_s"]
    assert got["load"] <= 0.5
    assert f"{100 * got['load']:.1f} %" in text
    assert f"{got['max_rate_hz_at_90']:.0f} Hz" in text
    assert got["max_rate_hz_at_90"] >= 1800


def test_the_host_roller_servo_does_not_fit_half_the_bus(tmp_path):
    actuator = (ROOT / "host_tools/config/default_actuator.yaml").read_text()
    host = tmp_path / "host_servo.yaml"
    host.write_text(re.sub(r"roller_servo: 2", "roller_servo: 1", actuator))
    got = budget("host_tools/config/can_bus.yaml", host, 1000)
    assert not got["motor2_position_mode"]
    assert abs(got["frames_per_cycle"] - 5.05) < 1e-9 and got["load"] > 0.5


def test_the_second_actuators_example_is_the_first_schedule_on_nodes_4_5_6():
    import yaml
    first = yaml.safe_load((ROOT / "host_tools/config/can_bus.yaml").read_text())
    second = yaml.safe_load((ROOT / "host_tools/config/can_bus_second_actuator.yaml").read_text())
    assert second["nodes"] == {"motor1_node_id": 4, "motor2_node_id": 5, "link_node_id": 6}
    assert {k: v for k, v in second.items() if k != "nodes"} == {k: v for k, v in first.items() if k != "nodes"}
