# SPDX-License-Identifier: Apache-2.0
"""vsa_host.Actuator, the Python API: its commands always full length (the generated type alone
encodes 32 bytes short) with a sequence in range, refusals raised with the firmware's reason,
bounded waits that say what they waited for (unit, a stand-in firmware); against the simulated
plant in a private network namespace: enable, stiffness, position and wait_settled reaching the
target, torque against a wall, a refusal raised, signed commands accepted and unsigned ones
refused by a firmware with a key, and the firmware's own name for an out-of-range sequence."""
from __future__ import annotations

import inspect
import json
import textwrap
import time
from pathlib import Path

import pytest

from test_session_helpers import PY, require_private_netns
from vsa_host import Actuator, ActuatorTimeout, CommandError, CommandRefused, actuator, lcm_util, netns, signing

T = lcm_util.types()
KEY = bytes(range(32))


# ---------------------------------------------------------------- a stand-in firmware
class _Sub:
    def set_queue_capacity(self, n: int) -> None:
        pass


class FakeFirmware:
    """An lcm.LCM stand-in with a firmware behind it: each command on VSA_COMMAND is answered on
    VSA_EVENTS as answer(command) says (("command", REASON_*), ("link", LINK_*) or None: no
    answer), with `faults` latched; while `running`, every wait that finds nothing queued is 20 ms
    of firmware time and one telemetry sample."""

    def __init__(self, answer=None, running: bool = True, prefix: str = ""):
        self.answer = answer or (lambda cmd: ("command", T.telemetry_t.REASON_ACCEPTED))
        self.running = running
        self.prefix = prefix
        self.faults = 0
        self.handlers: dict[str, object] = {}
        self.queued: list[tuple[str, bytes]] = []
        self.published: list[tuple[str, bytes]] = []
        self.utime = 0
        self.cycle = 0

    def _channel(self, base: str) -> str:
        return lcm_util.channel(base, self.prefix)

    def subscribe(self, channel, handler):
        self.handlers[channel] = handler
        return _Sub()

    def unsubscribe(self, sub) -> None:
        pass

    def publish(self, channel, data) -> None:
        self.published.append((channel, bytes(data)))
        if channel != self._channel(lcm_util.COMMAND):
            return
        cmd = T.actuator_command_t.decode(data)
        said = self.answer(cmd)
        if said is None:
            return
        kind, code = said
        ev = T.event_t()
        ev.utime, ev.cycle, ev.command_sequence, ev.faults = self.utime, self.cycle, cmd.sequence, self.faults
        if kind == "link":
            ev.kind, ev.link_refusal = T.event_t.KIND_LINK_REFUSAL, code
        else:
            ev.kind, ev.command_reason, ev.command_mode = T.event_t.KIND_COMMAND, code, cmd.mode
        self.queued.append((self._channel(lcm_util.EVENTS), ev.encode()))

    def handle_timeout(self, timeout_ms: int) -> int:
        if not self.queued and self.running and timeout_ms > 0:  # time passes while one waits
            self.utime += 20_000
            self.cycle += 20
            t = T.telemetry_t()
            t.utime, t.cycle, t.faults, t.mode, t.enabled = self.utime, self.cycle, self.faults, 2, True
            t.stiffness_target_Nm_per_rad, t.k_Nm_per_rad = 100.0, 100.0
            self.queued.append((self._channel(lcm_util.TELEMETRY), t.encode()))
        if not self.queued:
            time.sleep(min(timeout_ms, 5) / 1000)
            return 0
        channel, data = self.queued.pop(0)
        handler = self.handlers.get(channel)
        if handler is not None:
            handler(channel, data)
        return 1

    def commands(self) -> list[bytes]:
        return [d for c, d in self.published if c == self._channel(lcm_util.COMMAND)]


# ---------------------------------------------------------------- the command builder
def test_the_generated_type_alone_is_32_bytes_short_and_cannot_be_sent_through_the_api():
    raw = T.actuator_command_t()  # lcm-gen leaves tag b''
    assert bytes(raw.tag) == b"" and len(raw.encode()) == actuator.command_bytes() - signing.TAG_BYTES == 77
    with pytest.raises(CommandError, match="tag is 0 bytes, not 32: the firmware would count the message as "
                                           "undecodable"):
        actuator.encode_command(raw)
    for key in (None, KEY):
        msg = actuator.command_message(7, "position", key=key, equilibrium_rad=0.2, stiffness_Nm_per_rad=100.0)
        assert len(actuator.encode_command(msg)) == actuator.command_bytes() == 109
        assert len(bytes(msg.tag)) == 32 and (bytes(msg.tag) == bytes(32)) == (key is None)
    assert signing.verify(actuator.command_message(8, "hold", key=KEY), KEY)
    # Every tool's builder is this one (lcm_util.command, the sessions' link, the scripts).
    a = actuator.command_message(9, "idle", utime_us=5, clear_faults=True)
    b = lcm_util.command(9, T.actuator_command_t.MODE_IDLE, clear_faults=True)
    b.utime = 5
    assert a.encode() == b.encode()


def test_what_leaves_an_actuator_is_always_full_length_with_an_increasing_sequence():
    fw = FakeFirmware()
    with Actuator(lc=fw, key=KEY) as a:
        a.enable()
        a.position(0.2, 150.0)
        a.keep_alive(0.25)
        a.clear_faults()
    sent = [T.actuator_command_t.decode(d) for d in fw.commands()]
    assert len(sent) >= 4 and all(len(d) == actuator.command_bytes() for d in fw.commands())
    assert all(signing.verify(m, KEY) for m in sent)
    assert all(b.sequence > a.sequence for a, b in zip(sent, sent[1:]))


def test_a_queued_answer_to_another_programs_command_with_the_same_sequence_is_not_this_ones():
    # Another program's command refused (bad_tag) with the sequence this actuator sends next: the
    # answer was queued before this actuator published, so it is not the answer to its command.
    fw = FakeFirmware()
    with Actuator(lc=fw, key=KEY) as a:
        a.enable()
        upcoming = a._sequences._last + 1_000_000  # far ahead of the clock: the counter's next
        a._sequences._last = upcoming - 1
        ev = T.event_t()
        ev.kind, ev.link_refusal, ev.command_sequence = T.event_t.KIND_LINK_REFUSAL, T.event_t.LINK_BAD_TAG, upcoming
        fw.queued.append((lcm_util.EVENTS, ev.encode()))
        result = a.disable()
    assert result.sequence == upcoming and not result.refused and result.reason_name == "accepted"


@pytest.mark.parametrize("sequence", [-1, 1 << 32, -(1 << 63), (1 << 63) - 1])
def test_a_sequence_out_of_range_is_refused_naming_the_range(sequence):
    with pytest.raises(CommandError, match=r"command sequence -?\d+ is out of range: allowed 0 \.\. 4294967295"):
        actuator.command_message(sequence, "hold", key=KEY)
    raw = actuator.command_message(1, "hold")
    raw.sequence = sequence
    with pytest.raises(CommandError, match="out of range"):
        actuator.encode_command(raw)


def test_the_ends_of_the_sequence_range_are_built_and_the_counter_stays_inside():
    for sequence in (0, 0xFFFFFFFF):
        assert actuator.command_message(sequence, "hold").sequence == sequence
    clock = [((1 << 32) - 3) * 1_000_000]
    counter = actuator.SequenceCounter(lambda: clock[0])
    seqs = [counter.next() for _ in range(6)]
    assert all(0 <= s <= 0xFFFFFFFF for s in seqs) and seqs[-1] < seqs[0]  # wrapped, as the firmware expects


def test_unknown_fields_modes_and_keys_are_refused_before_anything_is_sent():
    with pytest.raises(CommandError, match="has no field 'stiffness' to set"):
        actuator.command_message(1, "position", stiffness=3.0)
    with pytest.raises(CommandError, match="has no field 'tag' to set"):
        actuator.command_message(1, "position", tag=bytes(32))
    with pytest.raises(CommandError, match="unknown mode 'fast'"):
        actuator.command_message(1, "fast")
    with pytest.raises(CommandError, match="32 bytes expected, got 31"):
        Actuator(lc=FakeFirmware(), key=bytes(31))


# ---------------------------------------------------------------- answers, refusals, waits
def test_a_refusal_by_the_command_receiver_raises_with_its_reason():
    fw = FakeFirmware(answer=lambda cmd: ("link", T.event_t.LINK_UNSIGNED))
    with Actuator(lc=fw) as a, pytest.raises(CommandRefused) as e:
        a.position(0.3, 100.0)
    assert e.value.reason == "unsigned" and e.value.by_receiver
    assert "refused by the firmware's command receiver: unsigned (the firmware requires signed commands" in str(e.value)


def test_a_refusal_by_the_controller_raises_with_its_reason_and_the_latched_faults():
    fw = FakeFirmware(answer=lambda cmd: ("command", T.telemetry_t.REASON_FAULTED))
    fw.faults = T.telemetry_t.FAULT_DEFLECTION_LIMIT
    with Actuator(lc=fw) as a, pytest.raises(CommandRefused) as e:
        a.hold()
    assert e.value.reason == "faulted" and not e.value.by_receiver and e.value.faults == ["deflection_limit"]
    assert "refused by the firmware: faulted (latched faults: deflection_limit; clear_faults() clears them)" \
        in str(e.value)


def test_a_clamped_command_is_accepted_and_says_why():
    fw = FakeFirmware(answer=lambda cmd: ("command", T.telemetry_t.REASON_STIFFNESS_OUT_OF_RANGE))
    with Actuator(lc=fw) as a:
        result = a.stiffness(5000.0)
    assert result.clamped and not result.refused and result.reason_name == "stiffness_out_of_range"


def test_heartbeats_repeat_the_accepted_command_without_clear_faults_and_never_after_idle():
    fw = FakeFirmware()
    with Actuator(lc=fw, heartbeat_s=0.1) as a:
        a.command("position", equilibrium_rad=0.1, stiffness_Nm_per_rad=80.0, clear_faults=True)
        repeats = a.keep_alive(0.5)
        assert 3 <= repeats <= 6, repeats
        a.disable()
        assert a.keep_alive(0.3) == 0
    sent = [T.actuator_command_t.decode(d) for d in fw.commands()]
    assert sent[0].clear_faults and not any(m.clear_faults for m in sent[1:])
    assert all((m.mode, m.equilibrium_rad) == (T.actuator_command_t.MODE_POSITION, 0.1) for m in sent[1:-1])
    assert sent[-1].mode == T.actuator_command_t.MODE_IDLE


def test_every_wait_is_bounded_and_says_what_it_waited_for():
    fw = FakeFirmware(answer=lambda cmd: None, running=False, prefix="knee")
    with Actuator("knee", lc=fw, url="memq://", answer_timeout_s=0.2) as a:
        started = time.monotonic()
        with pytest.raises(ActuatorTimeout) as e:
            a.hold()
        assert time.monotonic() - started < 2.0
        assert isinstance(e.value, TimeoutError) and e.value.what == "answer"
        assert str(e.value).startswith("no answer to command ")
        assert "on knee/VSA_EVENTS within 0.2 s on memq:// (actuator knee): is vsa_firmware running?" in str(e.value)
        with pytest.raises(ActuatorTimeout, match="no telemetry on knee/VSA_TELEMETRY within 0.1 s"):
            a.telemetry(timeout_s=0.1)
        with pytest.raises(ActuatorTimeout, match=r"no identity on knee/VSA_IDENTITY within 0.1 s .* \(asked on "
                                                  r"knee/VSA_IDENTITY_REQUEST\)"):
            a.identity(timeout_s=0.1)


def test_wait_settled_names_what_is_still_off():
    fw = FakeFirmware()  # its telemetry: the link at 0, the target 0 too, the stiffness 100 of 100
    with Actuator(lc=fw) as a:
        assert a.wait_settled(timeout_s=2.0).q_l_rad == 0.0
    t = T.telemetry_t()
    t.mode, t.q_l_rad, t.equilibrium_target_rad, t.equilibrium_ref_rad = 2, 0.15, 0.2, 0.2
    t.k_Nm_per_rad, t.stiffness_target_Nm_per_rad = 280.0, 300.0
    off = actuator.settle_errors(t, 0.005, 0.05, 0.1)
    assert off == ["the link at +0.1500 rad is -0.0500 from the equilibrium target +0.2000 (tolerance 0.005)",
                   "the stiffness 280.00 N·m/rad is not within 5% of the commanded 300.00"]


def test_the_api_is_documented_with_units():
    assert Actuator.__doc__ and "key_file" in Actuator.__doc__
    public = [(n, m) for n, m in inspect.getmembers(Actuator) if not n.startswith("_")]
    assert {"enable", "disable", "hold", "position", "stiffness", "torque", "sweep", "clear_faults", "wait_settled",
            "telemetry", "faults", "identity", "keep_alive"} <= {n for n, _ in public}
    undocumented = [n for n, m in public if not (m.__doc__ or "").strip()]
    assert not undocumented
    for name in ("position", "stiffness", "torque", "wait_settled"):
        assert "[rad]" in getattr(Actuator, name).__doc__ or "[N·m" in getattr(Actuator, name).__doc__, name


# ---------------------------------------------------------------- against the simulated plant
def run_in_private_netns(code: str, folder: Path) -> dict:
    """Runs `code` (which prints one JSON line last) in a private network namespace; its result."""
    require_private_netns()
    script = folder / "actuator_script.py"
    script.write_text(textwrap.dedent(code))
    done = netns.run_private([PY, str(script)], capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def unsigned_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("actuator")
    return run_in_private_netns(f"""
        import json
        from pathlib import Path
        import pytest
        from vsa_host import Actuator, ActuatorTimeout, CommandRefused, lcm_util
        from vsa_host.actuator import command_bytes
        from vsa_host.session import Session, SessionOptions

        out = {{}}
        with Session(SessionOptions(log_dir=Path({str(folder / "logs")!r}), wall_angle_rad=0.3)) as s:
            spy = lcm_util.open_lcm(s.options.lcm_url)
            sizes = []
            spy.subscribe(lcm_util.COMMAND, lambda c, d: sizes.append(len(d))).set_queue_capacity(100000)
            with Actuator(url=s.options.lcm_url) as a:
                idle = a.telemetry()
                out["idle"] = {{"enabled": bool(idle.enabled), "faults": a.faults()}}
                with pytest.raises(CommandRefused) as e:
                    a.torque(1.0, 100.0)  # from idle: the controller refuses it
                out["refusal"] = {{"reason": e.value.reason, "by_receiver": e.value.by_receiver,
                                  "text": str(e.value)}}
                with pytest.raises(CommandRefused) as e:
                    a.command(99)
                out["unknown_mode"] = e.value.reason
                out["enable"] = a.enable().reason_name
                out["stiffness"] = a.stiffness(300.0).reason_name
                out["position"] = a.position(0.2).reason_name
                t = a.wait_settled(tol_rad=0.005, timeout_s=30.0)
                out["settled"] = {{"q_l": t.q_l_rad, "target": t.equilibrium_target_rad, "k": t.k_Nm_per_rad,
                                  "k_target": t.stiffness_target_Nm_per_rad, "mode": t.mode}}
                out["setpoints"] = list(a.setpoints())
                out["torque"] = a.torque(2.0).reason_name  # towards the wall at 0.3 rad, at 300 N·m/rad
                t = a.wait_settled(torque_tol_Nm=0.1, timeout_s=30.0)
                out["pressed"] = {{"torque": -t.tau_spring_Nm, "q_l": t.q_l_rad}}
                out["heartbeats"] = a.heartbeats
                out["watchdog_tripped"] = bool(a.telemetry(fresh=True).watchdog_tripped)
                out["identity"] = {{"hal": a.identity().hal, "actuator": a.identity().actuator}}
                out["clear"] = a.clear_faults().reason_name
                out["after_clear"] = {{"enabled": bool(a.telemetry(fresh=True).enabled), "faults": a.faults()}}
                with pytest.raises(ActuatorTimeout) as e:
                    Actuator("nobody", url=s.options.lcm_url).identity(timeout_s=0.3)
                out["timeout"] = str(e.value)
                t = a.telemetry(fresh=True)
                out["counts"] = {{"accepted": t.commands_accepted, "refused": t.commands_refused,
                                 "undecodable": t.commands_undecodable}}
            while spy.handle_timeout(50) > 0:
                pass
            out["sizes"] = sorted(set(sizes))
            out["command_bytes"] = command_bytes()
        print(json.dumps(out))
    """, folder)


def test_sim_enable_stiffness_position_and_wait_settled_reach_the_target(unsigned_run):
    r = unsigned_run
    assert r["idle"] == {"enabled": False, "faults": []}
    assert (r["enable"], r["stiffness"], r["position"]) == ("accepted", "accepted", "accepted")
    s = r["settled"]
    assert s["mode"] == T.actuator_command_t.MODE_POSITION and s["target"] == pytest.approx(0.2)
    assert s["q_l"] == pytest.approx(0.2, abs=0.005)
    assert s["k_target"] == pytest.approx(300.0) and s["k"] == pytest.approx(300.0, rel=0.05)
    assert r["setpoints"] == pytest.approx([300.0, 0.2])


def test_sim_torque_mode_presses_the_wall_with_the_commanded_torque(unsigned_run):
    r = unsigned_run
    assert r["torque"] == "accepted"
    assert r["pressed"]["torque"] == pytest.approx(2.0, abs=0.1) and r["pressed"]["q_l"] == pytest.approx(0.3, abs=0.01)
    # The API's heartbeats kept the command alive: the firmware's watchdog never took over.
    assert r["heartbeats"] >= 1 and not r["watchdog_tripped"]


def test_sim_a_refusal_raises_with_the_firmwares_reason(unsigned_run):
    r = unsigned_run
    assert r["refusal"]["reason"] == "invalid_in_state" and not r["refusal"]["by_receiver"]
    assert "refused by the firmware: invalid_in_state (from idle, enable first" in r["refusal"]["text"]
    assert r["unknown_mode"] == "unknown_mode"
    assert r["counts"]["refused"] == 2


def test_sim_faults_identity_clear_and_timeouts(unsigned_run):
    r = unsigned_run
    assert r["identity"] == {"hal": "sim", "actuator": ""}
    assert r["clear"] == "accepted" and r["after_clear"] == {"enabled": False, "faults": []}
    assert r["timeout"].startswith("no identity on nobody/VSA_IDENTITY within 0.3 s on udpm://")
    assert "(actuator nobody)" in r["timeout"]


def test_sim_every_command_on_the_bus_was_full_length(unsigned_run):
    r = unsigned_run
    assert r["sizes"] == [r["command_bytes"]] == [109]
    assert r["counts"]["undecodable"] == 0 and r["counts"]["accepted"] >= 6


@pytest.fixture(scope="module")
def signed_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("actuator_signed")
    key = signing.keygen(folder / "actuator.key")
    other = signing.keygen(folder / "other.key")
    return run_in_private_netns(f"""
        import json, time
        from pathlib import Path
        import pytest
        from vsa_host import Actuator, CommandRefused, lcm_util, signing
        from vsa_host.session import Session, SessionOptions

        T = lcm_util.types()
        key_file, other = Path({str(key)!r}), Path({str(other)!r})
        out = {{}}
        with Session(SessionOptions(log_dir=Path({str(folder / "logs")!r}), command_key=key_file)) as s:
            with Actuator(url=s.options.lcm_url, key_file=key_file) as a:
                out["signed"] = a.signed
                out["enable"] = a.enable().reason_name
                out["position"] = a.position(0.1, 100.0).reason_name
                t = a.wait_settled(timeout_s=30.0)
                out["settled_q_l"] = t.q_l_rad
                for name, kw in (("unsigned", {{}}), ("bad_tag", {{"key_file": other}})):
                    with Actuator(url=s.options.lcm_url, **kw) as b, pytest.raises(CommandRefused) as e:
                        b.position(0.3, 100.0)
                    out[name] = {{"reason": e.value.reason, "by_receiver": e.value.by_receiver,
                                 "text": str(e.value)}}

                # What the API cannot send, by hand with the generated type: a signed command whose
                # sequence is outside the uint32 range, and one with the generated empty tag.
                def counts():
                    t = a.telemetry(fresh=True)
                    return {{n: getattr(t, "commands_" + n) for n in
                            ("sequence_out_of_range", "replayed", "undecodable", "accepted")}}
                a.disable()  # no heartbeats from here on: whatever is accepted now came through
                before = counts()
                raw = T.actuator_command_t()
                raw.utime, raw.sequence, raw.mode = int(time.time() * 1e6), 1 << 32, T.actuator_command_t.MODE_HOLD
                raw.tag = bytes(32)
                signing.sign(raw, signing.load_key(key_file))
                a.lc.publish(lcm_util.COMMAND, raw.encode())
                empty = T.actuator_command_t()
                empty.utime, empty.sequence = int(time.time() * 1e6), 1
                a.lc.publish(lcm_util.COMMAND, empty.encode())
                deadline = time.monotonic() + 10.0
                while time.monotonic() < deadline:
                    after = counts()
                    if after["sequence_out_of_range"] > before["sequence_out_of_range"] and \\
                            after["undecodable"] > before["undecodable"]:
                        break
                out["before"], out["after"] = before, after
                out["empty_bytes"] = len(empty.encode())
                t = a.telemetry(fresh=True)
                out["commands_signed"] = bool(t.commands_signed)
        print(json.dumps(out))
    """, folder)


def test_sim_a_signed_actuator_is_accepted_by_a_firmware_with_a_key(signed_run):
    r = signed_run
    assert r["signed"] and r["commands_signed"]
    assert (r["enable"], r["position"]) == ("accepted", "accepted")
    assert r["settled_q_l"] == pytest.approx(0.1, abs=0.005)


def test_sim_unsigned_and_wrongly_signed_commands_are_refused_with_the_receivers_reason(signed_run):
    r = signed_run
    assert r["unsigned"]["reason"] == "unsigned" and r["unsigned"]["by_receiver"]
    assert "refused by the firmware's command receiver: unsigned" in r["unsigned"]["text"]
    assert r["bad_tag"]["reason"] == "bad_tag" and r["bad_tag"]["by_receiver"]


def test_sim_the_firmware_names_an_out_of_range_sequence_and_counts_the_short_message(signed_run):
    r = signed_run
    before, after = r["before"], r["after"]
    assert after["sequence_out_of_range"] == before["sequence_out_of_range"] + 1
    assert after["replayed"] == before["replayed"]  # no longer misnamed
    assert r["empty_bytes"] == 77 and after["undecodable"] == before["undecodable"] + 1
    assert after["accepted"] == before["accepted"]  # neither reached the controller


@pytest.fixture(scope="module")
def homing_run(tmp_path_factory):
    """An actuator whose screw encoder is incremental (homing.required 1) and whose motor 1 and link
    encoders read with offsets, against the plant started at a seeded roller position: through the
    API, zero (the offsets had latched faults), a stiffness refused until homed, home, then the
    stiffness."""
    folder = tmp_path_factory.mktemp("homing")
    sim = folder / "sim.yaml"
    from vsa_host.options import SIM_CONFIG, with_overrides

    sim.write_text(with_overrides(SIM_CONFIG, {"initial.x_r_seed": 9, "sensors.motor2_encoder_absolute": 0,
                                               "sensors.encoder_offset_seed": 3}))
    return run_in_private_netns(f"""
        import json
        from pathlib import Path
        import pytest
        from vsa_host import Actuator, CommandRefused
        from vsa_host.session import Session, SessionOptions

        out = {{}}
        with Session(SessionOptions(log_dir=Path({str(folder / "logs")!r}), sim_config=Path({str(sim)!r}),
                                    config_overrides={{"homing.required": 1, "homing.at_startup": 0}},
                                    bring_up=False)) as s:
            with Actuator(url=s.options.lcm_url) as a:
                t = a.telemetry(fresh=True)
                out["before"] = {{"homed": bool(t.homed), "faults": a.faults()}}
                out["zero"] = a.zero().reason_name  # the offsets had latched the deflection limit
                t = a.telemetry(fresh=True)
                out["zeroed"] = {{"q_l": t.q_l_rad, "delta": t.delta_rad, "faults": a.faults()}}
                with pytest.raises(CommandRefused) as e:
                    a.stiffness(300.0)
                out["refused"] = {{"reason": e.value.reason, "text": str(e.value)}}
                t = a.home(timeout_s=30.0)
                out["homed"] = {{"homed": bool(t.homed), "x_r": t.x_r_m, "mode": t.mode, "phase": t.homing_phase}}
                out["stiffness"] = a.stiffness(300.0).reason_name
                t = a.wait_settled(timeout_s=30.0)
                out["settled_k"] = t.k_Nm_per_rad
        print(json.dumps(out))
    """, folder)


def test_sim_homing_and_zeros_through_the_api(homing_run):
    r = homing_run
    assert r["before"]["homed"] is False and "deflection_limit" in r["before"]["faults"]
    assert r["refused"]["reason"] == "not_homed", r["refused"]
    assert r["zero"] == "accepted"
    assert r["zeroed"]["faults"] == [] and abs(r["zeroed"]["delta"]) < 1e-3 and abs(r["zeroed"]["q_l"]) < 1e-3
    h = r["homed"]
    assert h["homed"] and h["mode"] == T.actuator_command_t.MODE_IDLE and h["phase"] == T.telemetry_t.HOMING_NONE
    assert h["x_r"] == pytest.approx(0.053, abs=5e-5)  # the stop at 55 mm, backed off by 2 mm
    assert r["stiffness"] == "accepted" and r["settled_k"] == pytest.approx(300.0, rel=0.05)


@pytest.fixture(scope="module")
def calibration_run(tmp_path_factory):
    """vsa calibrate against a firmware that keeps its calibration (--calibration FILE), with
    encoders that read with offsets; then a restart that loads it, and an edited file not used."""
    folder = tmp_path_factory.mktemp("calibration")
    sim = folder / "sim.yaml"
    from vsa_host.options import SIM_CONFIG, with_overrides

    sim.write_text(with_overrides(SIM_CONFIG, {"sensors.encoder_offset_seed": 5}))
    kept = folder / "calibration.yaml"
    return run_in_private_netns(f"""
        import hashlib, json
        from pathlib import Path
        from vsa_host import Actuator
        from vsa_host.ctl import calibrate
        from vsa_host.session import Session, SessionError, SessionOptions

        kept = Path({str(kept)!r})
        def options(name):
            return SessionOptions(log_dir=Path({str(folder)!r}) / name, sim_config=Path({str(sim)!r}),
                                  firmware_args=["--calibration", str(kept)], bring_up=False)
        out = {{}}
        with Session(options("first")) as s:
            with Actuator(url=s.options.lcm_url) as a:
                out["before"] = a.identity().calibration_hash
                out["calibrate"] = calibrate(a, home=False)
                t = a.telemetry(fresh=True)
                out["zeros"] = [t.motor1_zero_rad, t.link_zero_rad]
                out["identity"] = a.identity().calibration_hash
        out["file_sha256"] = hashlib.sha256(kept.read_bytes()).hexdigest()
        with Session(options("again")) as s:
            with Actuator(url=s.options.lcm_url) as a:
                t = a.telemetry(fresh=True)
                i = a.identity()
                out["loaded"] = {{"zeros": [t.motor1_zero_rad, t.link_zero_rad], "faults": a.faults(),
                                 "identity": i.calibration_hash, "status": i.calibration_status, "q_l": t.q_l_rad}}
        kept.write_text(kept.read_text().replace("link_zero_rad: ", "link_zero_rad: 1"))
        with Session(options("edited")) as s:  # not used: uncalibrated, and the identity says why
            with Actuator(url=s.options.lcm_url) as a:
                i = a.identity()
                t = a.telemetry(fresh=True)
                out["edited"] = {{"status": i.calibration_status, "hash": i.calibration_hash,
                                 "zeros": [t.motor1_zero_rad, t.link_zero_rad]}}
        print(json.dumps(out))
    """, folder)


def test_sim_calibrate_keeps_the_zeros_on_the_board_and_a_restart_loads_them(calibration_run):
    r = calibration_run
    assert r["before"] == "" and r["calibrate"] == 0
    assert r["identity"] == r["file_sha256"] and len(r["file_sha256"]) == 64
    assert all(z != 0.0 for z in r["zeros"])  # the seeded offsets
    loaded = r["loaded"]
    assert loaded["zeros"] == r["zeros"] and loaded["identity"] == r["file_sha256"]
    assert loaded["faults"] == [] and abs(loaded["q_l"]) < 1e-3 and loaded["status"] == "loaded"


def test_sim_an_edited_calibration_is_not_used_and_the_identity_says_why(calibration_run):
    edited = calibration_run["edited"]
    assert edited["status"].startswith("refused: ") and \
        "its checksum does not match its contents: the file was edited or cut short" in edited["status"], edited
    assert edited["hash"] == "" and edited["zeros"] == [0.0, 0.0]
