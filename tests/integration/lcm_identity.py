#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The identity message and named actuators, with the real vsa_firmware and vsa_sim_plant over
LCM in a private network namespace (the harness of lcm_scenarios.py).

    identity      one unnamed actuator: a request on VSA_IDENTITY_REQUEST is answered on
                  VSA_IDENTITY; every field checked against what the build and the files say
    two_named     two firmware + plant pairs on one LCM network, configs named `knee` and `hip`:
                  each identity names its actuator, a command to one moves it and not the other,
                  and nothing is published on the unprefixed channels
    named_session a vsa_host session of a named config: its script (--replay) and link prefixed

    tests/integration/lcm_identity.py --scenario identity   (ctest -R lcm_identity)
"""
from __future__ import annotations

import hashlib
import re
import subprocess
import sys
import time
from pathlib import Path

import lcm_scenarios as base
from lcm_scenarios import CONFIG, FIRMWARE, PLANT, Rig, check, no_bring_up_pair
from vsa_host import lcm_util
from vsa_host.paths import BUILD, ROOT

BUILD_INFO = BUILD / "build_info" / "vsa" / "app" / "build_info.h"


def built_version() -> tuple[str, str]:
    """(version, commit) the build recorded (vsa/app/build_info.h)."""
    text = BUILD_INFO.read_text()
    version = re.search(r'kVersion\[\] = "([^"]*)"', text).group(1)
    commit = re.search(r'kGitCommit\[\] = "([^"]*)"', text).group(1)
    return version, commit


def git(*args: str) -> str | None:
    done = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else None


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def named_config(workdir: Path, name: str, ready: bool = False) -> Path:
    """The shipped actuator config named `name`; ready: one that needs no bring-up (with
    no_bring_up_pair's plant)."""
    path = workdir / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    config = no_bring_up_pair(workdir)[0] if ready else CONFIG
    path.write_text(f"name: {name}\n" + config.read_text())
    return path


def request_identity(rig: Rig, actuator: str, timeout_s: float = 5.0):
    """Publishes a request and returns the first identity that arrives after it."""
    channel = lcm_util.channel(lcm_util.IDENTITY, actuator)
    before = len(rig.rec.messages[channel])
    request = base.T.identity_request_t()
    request.utime = int(time.time() * 1e6)
    rig.lc.publish(lcm_util.channel(lcm_util.IDENTITY_REQUEST, actuator), request.encode())
    rig.wait(lambda: len(rig.rec.messages[channel]) > before, timeout_s, f"an identity on {channel}")
    return rig.rec.messages[channel][-1]


def show(identity) -> str:
    return "\n".join(f"  {name}: {getattr(identity, name)!r}" for name in identity.__slots__)


def scenario_identity(workdir: Path) -> None:
    rig = Rig(workdir)
    rig.rec.close()
    rig.rec = lcm_util.Recorder(rig.lc, [lcm_util.TELEMETRY, lcm_util.EVENTS, lcm_util.IDENTITY])
    try:
        rig.start_plant("lockstep")
        rig.start_firmware("--lockstep")
        rig.wait_for_telemetry()
        rig.bring_up()
        rig.wait_cycle(200)
        i = request_identity(rig, "")
        print("identity received on VSA_IDENTITY:\n" + show(i))
        version, commit = built_version()
        check(i.version == version, f"version {i.version!r}, the build recorded {version!r}")
        described = git("describe", "--always", "--tags")  # the tree now, without the dirty mark
        if described is not None:
            check(i.version in (described, described + "-dirty"),
                  f"version {i.version!r} is not git describe of this tree ({described!r}[-dirty])")
            check(i.git_commit == git("rev-parse", "HEAD") == commit,
                  f"git_commit {i.git_commit!r}, HEAD {git('rev-parse', 'HEAD')!r}")
        check(re.fullmatch(r"[0-9a-f]{40}|unknown", i.git_commit) is not None, f"git_commit {i.git_commit!r}")
        check(i.actuator == "", f"actuator {i.actuator!r} for an unnamed config")
        check(i.build_type != "" and i.target.endswith("-linux-gnu"), f"build {i.build_type!r} target {i.target!r}")
        check(i.hal == "sim", f"hal {i.hal!r}")
        check(i.config_hash == sha256(CONFIG), f"config_hash {i.config_hash} != sha256 {sha256(CONFIG)}")
        check(i.can_config_hash == "", f"can_config_hash {i.can_config_hash!r} without --can-config")
        check(re.fullmatch(r"0x[0-9a-f]{16}", i.spring_table_hash) is not None, f"table {i.spring_table_hash!r}")
        log = rig.log("firmware")
        check(f"version {i.version}," in log, "the firmware's start line names the version")
        check(i.healthy and i.health == "ok", f"healthy {i.healthy} health {i.health!r}")
        check(i.faults == 0 and i.cycles >= 200 and i.uptime_us > 0, f"faults {i.faults} cycles {i.cycles}")
        t = rig.telemetry[-1]
        check(abs(i.cycles - t.cycle) < 5000, f"identity cycles {i.cycles} vs telemetry {t.cycle}")
        check(i.mode == t.mode, f"mode {i.mode} vs telemetry {t.mode}")
        check(abs(i.utime * 1e-6 - time.time()) < 60, f"utime {i.utime} is not the wall clock")
        # Unasked, about once a second; a burst of requests is answered at most 10 times a second.
        channel = lcm_util.IDENTITY
        n0, t0 = len(rig.rec.messages[channel]), time.monotonic()
        rig.wait(lambda: len(rig.rec.messages[channel]) >= n0 + 2, 5.0, "two unasked identities")
        # A request every 10 ms for a second: answered at most 10 times a second, and at least 5.
        request = base.T.identity_request_t()
        n1, t1 = len(rig.rec.messages[channel]), time.monotonic()
        while time.monotonic() - t1 < 1.0:
            rig.lc.publish(lcm_util.IDENTITY_REQUEST, request.encode())
            sent = time.monotonic()
            while time.monotonic() - sent < 0.01:
                rig.rec.poll(0.01)
        elapsed = time.monotonic() - t1
        rig.rec.poll(0.15)
        answers = len(rig.rec.messages[channel]) - n1
        print(f"unasked: 2 in {t1 - t0:.2f} s; a request every 10 ms for {elapsed:.2f} s -> {answers} answers")
        check(5 <= answers <= 10 * elapsed + 2, f"{answers} answers in {elapsed:.2f} s (allowed 5 .. 10/s)")
        # How soon one request is answered (printed, not asserted: the machine is shared).
        rig.wait(lambda: time.monotonic() - t1 > 1.4, 3.0, "a quiet moment")
        delays = []
        for _ in range(5):
            asked = time.monotonic()
            request_identity(rig, "")
            delays.append((time.monotonic() - asked) * 1e3)
            rig.wait(lambda: time.monotonic() - asked > 0.25, 3.0, "the rate limit's gap")
        print("request -> answer: " + ", ".join(f"{d:.1f}" for d in delays) + " ms")
    finally:
        rig.close()


def scenario_two_named(workdir: Path) -> None:
    names = ("knee", "hip")
    configs = {n: named_config(workdir, n, ready=True) for n in names}  # two actuators on one bus: each starts ready
    channels = [lcm_util.channel(c, n) for n in names
                for c in (lcm_util.TELEMETRY, lcm_util.EVENTS, lcm_util.IDENTITY, lcm_util.PLANT_STATE)]
    rig = Rig(workdir)
    rig.rec.close()
    unprefixed = [lcm_util.TELEMETRY, lcm_util.EVENTS, lcm_util.MOTOR_COMMAND, lcm_util.PLANT_FEEDBACK,
                  lcm_util.PLANT_STATE, lcm_util.IDENTITY]
    rig.rec = lcm_util.Recorder(rig.lc, channels + unprefixed)
    try:
        for n in names:
            rig.start(f"plant_{n}", [PLANT, "--config", configs[n], "--sim-config", no_bring_up_pair(workdir)[1], "--clock",
                                     "lockstep"])
            rig.start(f"firmware_{n}", [FIRMWARE, "--config", configs[n], "--lockstep"])
        tel = {n: rig.rec.messages[lcm_util.channel(lcm_util.TELEMETRY, n)] for n in names}
        state = {n: rig.rec.messages[lcm_util.channel(lcm_util.PLANT_STATE, n)] for n in names}
        rig.wait(lambda: all(len(tel[n]) > 50 for n in names), 20.0, "telemetry of both actuators")
        for n in names:
            i = request_identity(rig, n)
            print(f"identity on {n}/VSA_IDENTITY: actuator {i.actuator!r} version {i.version!r} hal {i.hal!r} "
                  f"config_hash {i.config_hash[:16]}... healthy {i.healthy}")
            check(i.actuator == n, f"{n}: identity names {i.actuator!r}")
            check(i.config_hash == sha256(configs[n]), f"{n}: config_hash is not its file's")
        # Command the knee; the hip must stay where it is.
        rest = {n: state[n][-1] for n in names}
        seq = int(time.time() * 1000) % 2**31
        move_to = 0.4
        knee = lcm_util.channel(lcm_util.COMMAND, "knee")
        deadline = time.monotonic() + 2.5
        while time.monotonic() < deadline:  # heartbeats, as a host would (lockstep runs fast: often)
            seq += 1
            rig.lc.publish(knee, lcm_util.command(seq, base.T.actuator_command_t.MODE_POSITION,
                                                  equilibrium_rad=move_to, stiffness_Nm_per_rad=200.0).encode())
            sent = time.monotonic()
            while time.monotonic() - sent < 0.02:
                rig.rec.poll(0.02)
        knee_now, hip_now = state["knee"][-1], state["hip"][-1]
        print(f"knee q_l {rest['knee'].q_l_rad:+.5f} -> {knee_now.q_l_rad:+.5f} rad; "
              f"hip q_l {rest['hip'].q_l_rad:+.6f} -> {hip_now.q_l_rad:+.6f} rad, "
              f"x_r {rest['hip'].x_r_m * 1e3:.5f} -> {hip_now.x_r_m * 1e3:.5f} mm")
        for n in names:
            check(tel[n][-1].faults == 0, f"{n}: faults 0x{tel[n][-1].faults:x}")
        check(abs(knee_now.q_l_rad - move_to) < 0.05, f"the knee did not move to {move_to}: {knee_now.q_l_rad}")
        check(abs(hip_now.q_l_rad - rest["hip"].q_l_rad) < 1e-3, "the hip moved")
        check(abs(hip_now.x_r_m - rest["hip"].x_r_m) < 1e-6, "the hip's rollers moved")
        hip_tel = tel["hip"][-1]
        check(hip_tel.commands_accepted == 0 and hip_tel.enabled == 0, "the hip took the knee's commands")
        for c in unprefixed:
            check(len(rig.rec.messages[c]) == 0, f"{len(rig.rec.messages[c])} messages on the unprefixed {c}")
    finally:
        rig.close()


def scenario_named_session(workdir: Path) -> None:
    """A session (vsa_host.session) of a named config: its link, heartbeats and a script (the
    firmware's --replay) on the prefixed channels."""
    from vsa_host.options import SessionOptions
    from vsa_host.script import Step
    from vsa_host.session import Session

    config = named_config(workdir, "elbow")
    steps = [Step(0.05, "position", {"equilibrium_rad": 0.0, "stiffness_Nm_per_rad": 200.0}),
             Step(0.3, "position", {"equilibrium_rad": 0.25, "stiffness_Nm_per_rad": 200.0})]
    with Session(SessionOptions(config=config, log_dir=workdir / "session", script=steps, script_end_s=1.0)) as s:
        check(s.actuator == "elbow", f"the session's actuator {s.actuator!r}")
        answers = [s.wait_script(i) for i in range(len(steps))]
        q_l = s.latest.q_l_rad
    print(f"elbow: script answers {[a.reason_name for a in answers]}, q_l {q_l:+.4f} rad at the end")
    check(all(a.reason_name == "accepted" for a in answers), f"answers {[a.reason_name for a in answers]}")
    check(abs(q_l - 0.25) < 0.02, f"q_l {q_l} after the script's step to 0.25 rad")


SCENARIOS = {"identity": scenario_identity, "two_named": scenario_two_named, "named_session": scenario_named_session}


if __name__ == "__main__":
    sys.exit(base.main(SCENARIOS, __doc__, prefix="vsa_identity_"))
