"""End to end: `auscult replay` of a real dry run's MCAP (runtime and twin over DDS, `auscult deploy --dry-run
--record`) predicts the logged flange through the description the twin ran, and is clearly worse through one whose
command latency and dead time are 15 ms longer. Serialised with the other dry runs through their lock file."""

import fcntl
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip("rclpy")

from auscult.deploy.line import DeployLine
from auscult.robots import KNOWN_ROBOTS, load_robot
from auscult.safety.limits import load_safety_limits, shipped_limits_path

ROBOT = load_robot("ur5e")
START_Z_M = DeployLine(ROBOT, load_safety_limits(shipped_limits_path("ur5e"))).reference_z_m + 0.012
"""2 mm above the chest's top: contact within ~1 s of approach (as the deploy tests start)."""
RIGHT_MAX_RMS_MM = 0.1
"""Stated before the run: the twin's own description predicts its flange within 0.1 mm RMS (6 µm measured)."""
OFF_S = 0.015
OFF_MIN_RATIO, OFF_MIN_RMS_MM = 3.0, 0.1
"""Stated before the run: 15 ms more latency and dead time is ≥ 3× the right description's RMS and ≥ 0.1 mm (the
motion over 15 ms: the chest's ~6 mm/s RMS tracking speed gives ~0.1 mm, the approach and retract more; 0.45 mm
measured)."""
MIN_REPLAYED_S = 1.5
"""A run the host ended early (a stall hands the arm to the watchdog, whose commands are not logged) is replayed over
what it logged; one ended before this much motion tells too little (an expected failure on this 2-core VM)."""


@pytest.fixture()
def serial():
    with open(Path("/tmp/auscult-deploy-tests.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield
        fcntl.flock(lock, fcntl.LOCK_UN)


def _cli(*args: str, timeout_s: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "auscult.cli.main", *args], capture_output=True, text=True,
                          timeout=timeout_s, check=False)


def _off_description(folder: Path) -> Path:
    """robots/ur5e/ur5e.yaml with control.command_latency_s and servo_model.dead_time_s both OFF_S longer."""
    doc = yaml.safe_load(KNOWN_ROBOTS["ur5e"].read_text(encoding="utf-8"))
    doc["mjcf_file"] = str(ROBOT.mjcf_path)
    control = doc["control"]
    control["command_latency_s"] += OFF_S
    control["servo_model"]["dead_time_s"] += OFF_S
    path = folder / "ur5e_off.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def _replay(run: Path, robot: str, out: Path) -> dict:
    proc = _cli("replay", str(run), "--robot", robot, "--json", str(out), timeout_s=60)
    assert proc.returncode == 0, proc.stderr[-2000:]
    print(proc.stdout)
    return json.loads(out.read_text(encoding="utf-8"))


def test_replay_of_a_dry_run_predicts_its_flange_and_a_15_ms_off_description_does_not(tmp_path, serial):
    run = tmp_path / "run.mcap"
    deploy = _cli("deploy", "--dry-run", "--controller", "pi_feedforward", "--rate-hz", "250", "--duration", "8",
                  "--record", str(run), "--twin-start-z", str(START_Z_M), "--summary-json",
                  str(tmp_path / "summary.json"), "--log-dir", str(tmp_path / "logs"), "--quiet", timeout_s=90)
    if deploy.returncode == 1 and "cannot hold" in deploy.stderr:
        pytest.xfail(f"the runtime refused the rate on this machine now: {deploy.stderr.strip().splitlines()[-1]}")
    assert deploy.returncode == 0, deploy.stderr[-2000:]
    right = _replay(run, "ur5e", tmp_path / "right.json")
    assert right["flange_rms_mm"] < RIGHT_MAX_RMS_MM, right
    assert right["force"]["chest_source"] == "twin truth", right
    if right["duration_s"] < MIN_REPLAYED_S:
        pytest.xfail(f"the host ended the run {right['duration_s']:.2f} s after its first command")
    off = _replay(run, str(_off_description(tmp_path)), tmp_path / "off.json")
    assert off["flange_rms_mm"] >= max(OFF_MIN_RATIO * right["flange_rms_mm"], OFF_MIN_RMS_MM), (right, off)
