# SPDX-License-Identifier: Apache-2.0
"""vsa calibrate spring (vsa_host.spring_cal): the fit on the model's own points, its refusals and
the atomic write (unit); against the simulated plant in a private network namespace: the
perturbed plant (config/sim_plant_perturbed.yaml) identified to within 2 % of its true T and k
over the envelope (the nominal table: 12.7 %), the identified table loaded by the firmware and a
session run with it, and the refusals that write nothing: a link not against a stop (no wall),
readings too noisy, a damaged table file. 15-35 s in all, most of it the one calibration run."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from test_session_helpers import PY, require_private_netns
from vsa_host import netns, spring_cal
from vsa_host.actuator import ActuatorTimeout, CommandRefused, CommandResult
from vsa_host.paths import BUILD, DEFAULT_CONFIG, ROOT

PERTURBED = ROOT / "config" / "sim_plant_perturbed.yaml"


def vsa(*args, timeout: float = 300.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vsa_host.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def spring_error(*args) -> dict:
    done = vsa("spring", "error", "--json", "--sim-config", PERTURBED, *args, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def synthetic(c: float, o: float) -> list[spring_cal.Point]:
    """Points of the spring c T_nominal(delta, x_r + o), as the procedure would average them."""
    xs = [0.016 + i * (0.054 - 0.016) / 6 for i in range(7)]
    at0 = spring_cal.evaluate(DEFAULT_CONFIG, [(0.0, x) for x in xs])
    pts = [(-f * e["delta_max_rad"], x) for x, e in zip(xs, at0) for f in (0.2, 0.3, 0.4, 0.5)]
    truth = spring_cal.evaluate(DEFAULT_CONFIG, pts, factor=c, offset_m=o)
    return [spring_cal.Point(d, x, t["tau_Nm"], 0.0, 0.3, 0.0, 0.0) for (d, x), t in zip(pts, truth)]


# ---------------------------------------------------------------- unit: the fit and its checks
def test_the_fit_recovers_a_known_correction():
    f = spring_cal.fit(DEFAULT_CONFIG, synthetic(1.06, 0.0004))
    assert f.converged and f.points == 28
    assert f.stiffness_factor == pytest.approx(1.06, abs=2e-5)
    assert f.roller_offset_m == pytest.approx(0.0004, abs=2e-7)
    assert f.rms < 1e-5
    spring_cal.check_fit(f, spring_cal.SpringCalParams())  # passes


def test_the_fit_refuses_what_it_cannot_trust():
    params = spring_cal.SpringCalParams()
    f = spring_cal.fit(DEFAULT_CONFIG, synthetic(1.06, 0.0004))
    with pytest.raises(spring_cal.SpringCalError, match=r"too few valid points: 5, the fit needs at least 12"):
        spring_cal.check_fit(spring_cal.Fit(1.0, 0.0, 0.0, 0.0, 5, True), params)
    with pytest.raises(spring_cal.SpringCalError, match=r"the fit did not converge"):
        spring_cal.check_fit(spring_cal.Fit(1.0, 0.002, 0.0, 0.0, 28, False), params)
    with pytest.raises(spring_cal.SpringCalError, match=r"RMS residual is 3.00 % of the torque, more than the "
                                                        r"allowed 2.00 %"):
        spring_cal.check_fit(spring_cal.Fit(1.0, 0.0, 0.03, 0.05, 28, True), params)
    with pytest.raises(spring_cal.SpringCalError, match=r"stiffness factor c = 1.8000 is implausible: allowed 0.6 "
                                                        r"to 1.6"):
        spring_cal.check_fit(spring_cal.Fit(1.8, 0.0, 0.0, 0.0, 28, True), params)
    with pytest.raises(spring_cal.SpringCalError, match=r"roller offset o = \+1.800 mm is implausible"):
        spring_cal.check_fit(spring_cal.Fit(1.0, 0.0018, 0.0, 0.0, 28, True), params)
    # Noise on the torques shows in the residual: 5 % scatter is refused.
    noisy = synthetic(1.06, 0.0004)
    for i, p in enumerate(noisy):
        p.tau_Nm *= 1.0 + (0.05 if i % 2 else -0.05)
    with pytest.raises(spring_cal.SpringCalError, match="RMS residual"):
        spring_cal.check_fit(spring_cal.fit(DEFAULT_CONFIG, noisy), params)
    assert f.converged


def test_a_table_that_cannot_be_made_writes_nothing(tmp_path):
    out = tmp_path / "identified.bin"
    with pytest.raises(spring_cal.SpringCalError, match=r"the identified table was not made: .*--stiffness-factor"):
        spring_cal.write_table(DEFAULT_CONFIG, spring_cal.Fit(3.0, 0.0, 0.001, 0.002, 28, True), out)
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary one


class _Drives:
    def __init__(self):
        self.disabled = 0

    def disable(self):
        self.disabled += 1


@pytest.mark.parametrize("ending", [
    spring_cal.SpringCalError("a refusal"),
    CommandRefused(CommandResult(sequence=7, mode="torque", fields={}, reason_name="invalid_in_state", answered=True)),
    ActuatorTimeout("no answer", "the torque command"),
    KeyboardInterrupt(),
])
def test_whatever_ends_the_procedure_early_turns_the_drives_off(ending):
    drives = _Drives()
    with pytest.raises(type(ending)):
        with spring_cal.drives_off_on_failure(drives):
            raise ending
    assert drives.disabled == 1
    with spring_cal.drives_off_on_failure(drives):
        pass  # a procedure that ends well leaves them as it left them
    assert drives.disabled == 1


def test_the_parameters_and_the_command_line_are_checked():
    with pytest.raises(ValueError, match=r"x_r_points 2: allowed 3 to 40"):
        spring_cal.SpringCalParams(x_r_points=2).check()
    with pytest.raises(ValueError, match=r"fractions \(0.9,\): each in \[0.02, 0.8\]"):
        spring_cal.SpringCalParams(fractions=(0.9,)).check()
    done = vsa("calibrate", "spring", "--fractions", "0.5,0.2")
    assert done.returncode == 2 and "--fractions 0.5,0.2: increasing, each once" in done.stderr
    done = vsa("calibrate", "spring", "--x-r-points", "2", "--sim-config", PERTURBED)
    assert done.returncode == 2 and "x_r_points 2: allowed 3 to 40" in done.stderr
    done = vsa("calibrate", "--help")
    assert done.returncode == 0 and "--home" in done.stdout and "spring" in done.stdout
    # `vsa calibrate [--home]` parses as before (the zeros), `vsa calibrate spring` as the spring.
    from vsa_host import calibrate, command

    ap = command.parser("calibrate", calibrate.add_arguments)
    a = ap.parse_args(["--home"])
    assert (a.what, a.home, a.calibrate_what) == ("calibrate", True, None)
    a = ap.parse_args(["--config", str(DEFAULT_CONFIG), "spring", "--out", "x.bin", "--x-r-points", "5"])
    assert (a.calibrate_what, a.out, a.x_r_points, a.config) == ("spring", Path("x.bin"), 5, DEFAULT_CONFIG)


# ---------------------------------------------------------------- against the simulated plant
@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    require_private_netns()
    folder = tmp_path_factory.mktemp("spring_cal")
    out = folder / "spring_table_identified.bin"
    done = vsa("calibrate", "spring", "--sim-config", PERTURBED, "--out", out, "--json")
    assert done.returncode == 0, done.stdout + done.stderr
    return out, json.loads(done.stdout.strip().splitlines()[-1])


def test_calibration_on_the_perturbed_plant_is_within_two_percent(identified):
    out, r = identified
    assert out.is_file() and r["out"] == str(out)
    nominal = spring_error()
    got = spring_error("--table", out)
    assert got["table_origin"] == "identified" and got["table_sha256"] == r["sha256"]
    assert nominal["tau"]["max_rel_err"] > 0.12 and nominal["k"]["max_rel_err"] > 0.12  # 12.73 %
    # Measured: 0.6 % in T and k (c within 0.3 % of the truth's, o within 0.05 mm).
    assert got["tau"]["max_rel_err"] <= 0.02 and got["k"]["max_rel_err"] <= 0.02, got
    truth = got["truth"]
    assert r["fit"]["stiffness_factor"] == pytest.approx(truth["stiffness_factor"], rel=0.01)
    assert r["fit"]["roller_offset_m"] == pytest.approx(truth["roller_offset_m"], abs=1.5e-4)
    assert r["fit"]["converged"] and r["fit"]["points"] == 28
    assert got["identification"]["fit_points"] == 28
    assert got["identification"]["stiffness_factor"] == r["fit"]["stiffness_factor"]


def _check_off() -> dict:
    """The override that keeps the firmware's online stiffness check off the nominal table (where the
    config has it): `vsa calibrate spring --sim-config` does the same."""
    control = yaml.safe_load(DEFAULT_CONFIG.read_text()).get("control") or {}
    return {"control.stiffness_check_nominal_table": 0} if "stiffness_check_nominal_table" in control else {}


def run_script(code: str, folder: Path) -> dict:
    script = folder / "script.py"
    script.write_text(textwrap.dedent(code))
    done = netns.run_private([PY, str(script)], capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_identified_table_runs_in_the_firmware(identified, tmp_path):
    out, r = identified
    got = run_script(f"""
        import json
        from pathlib import Path
        from vsa_host import Actuator
        from vsa_host.session import Session, SessionOptions

        o = SessionOptions(log_dir=Path({str(tmp_path / "logs")!r}), sim_config=Path({str(PERTURBED)!r}),
                           wall_angle_rad=0.3, firmware_args=["--spring-table", {str(out)!r}])
        with Session(o) as s, Actuator(url=s.options.lcm_url) as a:
            i = a.identity()
            a.enable()
            a.position(0.2, 300.0)
            t = a.wait_settled(tol_rad=0.005, timeout_s=30.0)
            a.torque(4.0, 300.0)
            p = a.wait_settled(torque_tol_Nm=0.1, timeout_s=30.0)
            print(json.dumps({{"source": i.spring_table_source, "hash": i.spring_table_hash, "q_l": t.q_l_rad,
                              "pressed_T": p.tau_spring_Nm, "motor1": p.motor1_torque_Nm,
                              "faults": a.faults()}}))
    """, tmp_path)
    assert got["source"].startswith(f"file {out} (identified, from fit c ") and f"sha256 {r['sha256']})" in got["source"]
    # The identity's hash is the one held to the config: its nominal spring section's.
    from vsa_host.flash import table_hash_of

    assert got["hash"].lower() == table_hash_of(DEFAULT_CONFIG)
    assert got["faults"] == [] and got["q_l"] == pytest.approx(0.2, abs=0.005)
    # Against the wall the table's T is what motor 1 holds (the nominal table is 7.7 % off here).
    assert got["pressed_T"] == pytest.approx(-got["motor1"], rel=0.02)


def test_a_link_not_against_a_stop_is_refused_and_nothing_written(tmp_path):
    require_private_netns()
    out = tmp_path / "t.bin"
    done = vsa("calibrate", "spring", "--sim-config", PERTURBED, "--no-wall", "--out", out)
    assert done.returncode == 1, done.stdout + done.stderr
    assert "refused: the link is not against a stop: it moved" in done.stdout and "(--max-approach-rad)" in done.stdout
    assert list(tmp_path.iterdir()) == []


def test_no_firmware_on_the_link_is_said_plainly_and_nothing_written(tmp_path):
    require_private_netns()
    out = tmp_path / "t.bin"
    done = netns.run_private([PY, "-m", "vsa_host.cli", "calibrate", "spring", "--no-netns", "--out", str(out)],
                             capture_output=True, text=True, timeout=60)
    assert done.returncode == 1, done.stdout + done.stderr
    assert "vsa calibrate: error: no telemetry on VSA_TELEMETRY within" in done.stderr
    assert "Traceback" not in done.stderr and list(tmp_path.iterdir()) == []


def test_noisy_readings_are_refused_and_nothing_written(tmp_path):
    require_private_netns()
    sim = yaml.safe_load(PERTURBED.read_text())
    sim["sensors"]["position_noise_counts"] = 2.5  # motor 1: ~1 mrad rms (its encoder: 0.38 mrad a count)
    (tmp_path / "noisy.yaml").write_text(yaml.safe_dump(sim, sort_keys=False))
    out = tmp_path / "t.bin"
    got = run_script(f"""
        import json
        from pathlib import Path
        from vsa_host import Actuator, spring_cal
        from vsa_host.paths import DEFAULT_CONFIG
        from vsa_host.session import Session, SessionOptions

        # The firmware's own noise and torque-residual faults are raised out of the way: this is the procedure's check.
        overrides = {{"control.encoder_noise_max_motor1_rad": 0.05, "control.encoder_noise_max_link_rad": 0.05,
                     "control.torque_residual_Nm": 20.0}}
        overrides.update({_check_off()!r})  # the table being measured is not judged against the spring
        o = SessionOptions(log_dir=Path({str(tmp_path / "logs")!r}), sim_config=Path({str(tmp_path / "noisy.yaml")!r}),
                           wall_angle_rad=0.3, config_overrides=overrides)
        with Session(o) as s, Actuator(url=s.options.lcm_url, heartbeat_s=0.1) as a:
            try:
                spring_cal.identify(a, DEFAULT_CONFIG, Path({str(out)!r}), spring_cal.SpringCalParams(approach_rad=0.4))
                print(json.dumps({{"refused": ""}}))
            except spring_cal.SpringCalError as e:
                print(json.dumps({{"refused": str(e)}}))
    """, tmp_path)
    assert got["refused"].startswith("the readings at rest are too noisy: the deflection scatters by ")
    assert "(--max-noise-rad)" in got["refused"]
    assert not out.exists()


def test_a_damaged_identified_table_is_refused_by_the_firmware_and_the_tools(identified, tmp_path):
    out, _ = identified
    bad = tmp_path / "bad.bin"
    data = bytearray(out.read_bytes())
    data[284] ^= 0x01  # a bit of the stiffness factor
    bad.write_bytes(bytes(data))
    gen = BUILD / "host_tools" / "table_gen" / "vsa_table_gen"
    done = subprocess.run([str(gen), "--config", str(DEFAULT_CONFIG), "--check", str(bad)], capture_output=True,
                          text=True)
    assert done.returncode == 2 and f"spring table {bad}: its checksum does not match its contents" in done.stderr
    firmware = BUILD / "firmware" / "app" / "vsa_firmware"
    done = subprocess.run([str(firmware), "--config", str(DEFAULT_CONFIG), "--spring-table", str(bad)],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "its checksum does not match its contents" in done.stderr
    # Another config's spring: the identified table corrects a spring this config is not.
    thick = yaml.safe_load(DEFAULT_CONFIG.read_text())
    thick["spring"]["thickness_m"] = 0.00105
    (tmp_path / "thick.yaml").write_text(yaml.safe_dump(thick, sort_keys=False))
    done = subprocess.run([str(gen), "--config", str(tmp_path / "thick.yaml"), "--check", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "identified table: its base (nominal) parameters: config's spring" in done.stderr
    assert "first difference: spring.thickness_m" in done.stderr
    done = vsa("spring", "error", "--sim-config", PERTURBED, "--table", bad)
    assert done.returncode == 2 and "checksum does not match" in done.stderr


def test_vsa_flash_ships_an_identified_table_only_after_the_loaders_check(identified, tmp_path):
    from vsa_host import flash

    out, _ = identified
    flash.check_table(DEFAULT_CONFIG, out)  # loads against the config it was made with
    thick = yaml.safe_load(DEFAULT_CONFIG.read_text())
    thick["spring"]["thickness_m"] = 0.00105
    (tmp_path / "thick.yaml").write_text(yaml.safe_dump(thick, sort_keys=False))
    with pytest.raises(flash.FlashError, match="identified table: its base \\(nominal\\) parameters"):
        flash.check_table(tmp_path / "thick.yaml", out)
    done = subprocess.run([sys.executable, "-m", "vsa_host.flash", "--board", "root@b", "--spring-table", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--spring-table: needs --config" in done.stderr
    done = subprocess.run([sys.executable, "-m", "vsa_host.flash", "--board", "root@b", "--config", str(DEFAULT_CONFIG),
                           "--spring-table", "/nonexistent.bin"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--spring-table /nonexistent.bin: no such file" in done.stderr
