"""The servoj model: a commanded joint step reaches the joints after the configured latency."""

import mujoco
import numpy as np
import pytest

from auscult.robots import load_robot
from auscult.sim.scene import build_scene
from auscult.sim.servo_stream import DEFAULT_SMOOTHING_S, ServoStream

DT_CONTROL_S = 0.002
SUBSTEPS = 4


def step_response(latency_s: float, smoothing_s: float, steps: int = 60) -> np.ndarray:
    stream = ServoStream(1, 6, SUBSTEPS, DT_CONTROL_S / SUBSTEPS, max_latency_s=0.1)
    all_worlds = np.ones(1, dtype=bool)
    stream.configure(all_worlds, np.array([latency_s]), np.array([0.0]), smoothing_s)
    stream.reset(all_worlds, np.zeros((1, 6)))
    out = [stream.push(np.ones((1, 6)))[0][0, :, 0] for _ in range(steps)]
    return np.concatenate(out)


@pytest.mark.parametrize("smoothing_s", [0.0, 0.004, 0.03])
@pytest.mark.parametrize("latency_s", [0.002, 0.020, 0.035, 0.060])
def test_a_step_starts_after_the_delay_line_and_is_half_way_as_a_first_order_lag_predicts(latency_s, smoothing_s):
    """The delay line's delay is the latency less the smoothing (at least one period); the step then rises as the
    one-period interpolation followed by exp(−t/τ) does."""
    target = step_response(latency_s, smoothing_s)
    t_s = (np.arange(target.size) + 1) * DT_CONTROL_S / SUBSTEPS
    tau = min(smoothing_s, max(latency_s - DT_CONTROL_S, 0.0))
    delay = max(latency_s - tau, DT_CONTROL_S)
    assert abs(t_s[np.argmax(target > 1e-9)] - (delay - DT_CONTROL_S)) <= DT_CONTROL_S  # ±1 control cycle
    half_s = delay - DT_CONTROL_S / 2 + tau * np.log(2.0)
    assert abs(t_s[np.argmax(target >= 0.5)] - half_s) <= DT_CONTROL_S
    assert np.all(np.diff(target) >= -1e-15)  # no overshoot or ringing in the command path


def _ramp_punctual_and_jittered(steps: int, seed: int, smoothing_s: float = DEFAULT_SMOOTHING_S
                                ) -> tuple[np.ndarray, np.ndarray]:
    """A 1 mrad-per-step ramp through two worlds at 35 ms, the second with 4 ms of jitter: (targets, rates), each
    (2, steps × SUBSTEPS) for joint 0."""
    stream = ServoStream(2, 6, SUBSTEPS, DT_CONTROL_S / SUBSTEPS, max_latency_s=0.1)
    both = np.ones(2, dtype=bool)
    stream.configure(both, np.array([0.035, 0.035]), np.array([0.0, 0.004]), smoothing_s)
    stream.reset(both, np.zeros((2, 6)))
    rng = np.random.default_rng(seed)
    pushed = [stream.push(np.full((2, 6), k * 1e-3), rng.random(2)) for k in range(steps)]
    return tuple(np.concatenate([out[:, :, 0] for out in outs], 1) for outs in zip(*pushed))


def test_jitter_only_ever_delays():
    out, _ = _ramp_punctual_and_jittered(80, seed=0)
    assert np.all(out[1] <= out[0] + 1e-15)  # the jittered stream is never ahead of the punctual one
    assert np.any(out[1] < out[0] - 1e-6)


def test_jitter_delays_packets_in_order_so_the_playback_never_runs_backward_or_jumps():
    # The jitter model on its own shows best through a short smoothing (4 ms), which hides little of it.
    target, rate = (x[:, 40:] for x in _ramp_punctual_and_jittered(120, seed=1, smoothing_s=0.004))
    assert np.all(np.diff(target[1]) >= -1e-15) and np.all(rate[1] >= 0.0)  # no late packet replays an older pose
    # A missed tick is caught up over the next period, not in one jump: the rate the stiff servo is fed changes by
    # at most a few times the punctual stream's per-substep change (a jump on the playback clock made it 8x).
    punctual_kick, jittered_kick = (np.abs(np.diff(r)).max() for r in rate)
    assert 1.2 * punctual_kick < jittered_kick <= 3.0 * punctual_kick


def test_the_lookahead_spreads_a_jitter_catch_up_so_the_arm_is_not_shaken():
    """The rate change fed to the stiff servo is what the wrist sensor reads as the tool's inertia: the default
    30 ms lookahead must feed a jittered ramp's catch-ups at least 10x more gently than a 4 ms smoothing."""
    kicks = {}
    for smoothing_s in (0.004, DEFAULT_SMOOTHING_S):
        target, rate = (x[:, 160:] for x in _ramp_punctual_and_jittered(120, seed=1, smoothing_s=smoothing_s))
        assert np.all(np.diff(target[1]) >= -1e-15)
        kicks[smoothing_s] = np.abs(np.diff(rate[1])).max()
    assert kicks[DEFAULT_SMOOTHING_S] < kicks[0.004] / 10


def test_latency_beyond_capacity_is_refused():
    stream = ServoStream(1, 6, SUBSTEPS, DT_CONTROL_S / SUBSTEPS, max_latency_s=0.05)
    with pytest.raises(ValueError, match="max_latency_s"):
        stream.configure(np.ones(1, dtype=bool), np.array([0.06]), np.array([0.0]))


def test_joint_follows_commanded_step_after_latency_in_mujoco():
    """A 1 mrad step on the elbow, through the stream and the stiff MuJoCo servo, starts after the delay line and
    reaches half-way when the stream's own step does."""
    robot = load_robot("ur5e")
    model, layout = build_scene(robot)
    data = mujoco.MjData(model)
    home = np.asarray(robot.home_joint_positions_rad, dtype=float)
    data.qpos[layout.arm_qpos_adr] = home
    data.ctrl[layout.pos_actuator_ids] = home
    mujoco.mj_forward(model, data)
    latency_s = 0.035
    stream = ServoStream(1, 6, SUBSTEPS, model.opt.timestep, max_latency_s=0.1)
    one = np.ones(1, dtype=bool)
    stream.configure(one, np.array([latency_s]), np.array([0.0]))
    stream.reset(one, home[None])
    command = home.copy()
    command[2] += 1e-3
    elbow = []
    for _ in range(100):
        q_des, qdot_des = stream.push(command[None])
        for j in range(SUBSTEPS):
            data.ctrl[layout.pos_actuator_ids] = q_des[0, j]
            data.ctrl[layout.vel_actuator_ids] = qdot_des[0, j]
            mujoco.mj_step(model, data)
            elbow.append(data.qpos[layout.arm_qpos_adr[2]] - home[2])
    elbow = np.array(elbow) / 1e-3
    t_s = (np.arange(elbow.size) + 1) * model.opt.timestep
    delay_s = latency_s - DEFAULT_SMOOTHING_S  # the delay line's part: the rest is the lookahead smoothing
    half_s = delay_s - DT_CONTROL_S / 2 + DEFAULT_SMOOTHING_S * np.log(2.0)
    assert abs(t_s[np.argmax(elbow >= 0.5)] - half_s) <= DT_CONTROL_S  # the stiff servo adds < 1 cycle
    assert np.max(np.abs(elbow[t_s < delay_s - DT_CONTROL_S])) < 0.02  # nothing moves before the delay has passed
    assert elbow[-1] == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize("latency_s", [0.020, 0.035, 0.060])
def test_slow_signal_lags_by_the_latency(latency_s):
    """How the UR's ~35 ms was measured: the lag that best aligns command and motion (cross-correlation)."""
    stream = ServoStream(1, 6, SUBSTEPS, DT_CONTROL_S / SUBSTEPS, max_latency_s=0.1)
    one = np.ones(1, dtype=bool)
    stream.configure(one, np.array([latency_s]), np.array([0.0]))
    stream.reset(one, np.zeros((1, 6)))
    t_cmd = np.arange(2000) * DT_CONTROL_S
    command = np.sin(2 * np.pi * t_cmd / 1.0)
    out = np.concatenate([stream.push(np.full((1, 6), c))[0][0, :, 0] for c in command])
    t_out = (np.arange(out.size) + 1) * DT_CONTROL_S / SUBSTEPS
    lags = np.arange(0.0, 0.1, 0.0005)
    errors = [np.mean((np.interp(t_out[800:] - lag, t_cmd, command) - out[800:]) ** 2) for lag in lags]
    assert abs(lags[int(np.argmin(errors))] - latency_s) <= DT_CONTROL_S


@pytest.mark.parametrize("q_cmd, jitter", [(np.zeros((2, 6)), None), (np.zeros((3, 5)), None),
                                           (np.zeros((3, 6)), np.zeros(2))])
def test_inputs_of_the_wrong_shape_are_refused_before_the_compiled_loop_reads_them(q_cmd, jitter):
    stream = ServoStream(3, 6, 4, 0.0005, 0.08)
    stream.reset(np.ones(3, dtype=bool), np.zeros((3, 6)))
    with pytest.raises(ValueError, match=r"q_cmd must have shape \(3, 6\)"):
        stream.push(q_cmd, jitter)
