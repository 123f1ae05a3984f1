"""The servoj model family: a dead time, then servoj's smoothing (first order, or a second-order position loop);
a slow motion lags by the configured latency whatever the split."""

import mujoco
import numpy as np
import pytest

from auscult.randomization import RandomizationConfig, load_randomization
from auscult.randomization.params import PRESETS, SERVO_NOMINAL_DEAD_TIME_FRACTION
from auscult.robots import load_robot
from auscult.sim.scene import build_scene
from auscult.sim.servo_stream import ServoStream

DT_CONTROL_S = 0.002
SUBSTEPS = 4
NOMINAL_SMOOTHING_S = 0.03
"""The nominal member's smoothing at the 35 ms latency: 5 ms of dead time + 30 ms."""


def configured(latency_s, jitter_s=0.0, fraction=SERVO_NOMINAL_DEAD_TIME_FRACTION, second_order=False,
               damping=0.7, worlds=1, max_latency_s=0.1) -> ServoStream:
    stream = ServoStream(worlds, 6, SUBSTEPS, DT_CONTROL_S / SUBSTEPS, max_latency_s=max_latency_s)
    every = np.ones(worlds, dtype=bool)
    full = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (worlds,))  # noqa: E731
    stream.configure(every, full(latency_s), full(jitter_s), full(fraction),
                     np.broadcast_to(second_order, (worlds,)), full(damping))
    stream.reset(every, np.zeros((worlds, 6)))
    return stream


def fraction_for(latency_s: float, smoothing_s: float) -> float:
    """The dead-time fraction that leaves `smoothing_s` of smoothing in `latency_s`."""
    return 1.0 - smoothing_s / latency_s


def step_response(stream: ServoStream, steps: int = 60) -> np.ndarray:
    return np.concatenate([stream.push(np.ones((1, 6)))[0][0, :, 0] for _ in range(steps)])


def substep_times(samples: int) -> np.ndarray:
    return (np.arange(samples) + 1) * DT_CONTROL_S / SUBSTEPS


@pytest.mark.parametrize("fraction", [0.0, 0.1, SERVO_NOMINAL_DEAD_TIME_FRACTION, 0.5, 0.9, 1.0])
@pytest.mark.parametrize("latency_s", [0.002, 0.020, 0.035, 0.060])
def test_a_first_order_step_starts_after_the_dead_time_and_is_half_way_as_a_first_order_lag_predicts(latency_s,
                                                                                                       fraction):
    """The dead time is its share of the latency (at least one period); the step then rises as the one-period
    interpolation followed by exp(−t/τ), τ = latency − dead time, does."""
    target = step_response(configured(latency_s, fraction=fraction))
    t_s = substep_times(target.size)
    delay = max(fraction * latency_s, DT_CONTROL_S)
    tau = max(latency_s - delay, 0.0)
    assert abs(t_s[np.argmax(target > 1e-9)] - (delay - DT_CONTROL_S)) <= DT_CONTROL_S  # ±1 control cycle
    half_s = delay - DT_CONTROL_S / 2 + tau * np.log(2.0)
    assert abs(t_s[np.argmax(target >= 0.5)] - half_s) <= DT_CONTROL_S
    assert np.all(np.diff(target) >= -1e-15)  # no overshoot or ringing in the first-order command path


def test_the_nominal_member_is_five_ms_of_dead_time_and_thirty_ms_of_smoothing():
    target = step_response(configured(0.035))
    t_s = substep_times(target.size)
    assert abs(t_s[np.argmax(target > 1e-9)] - (0.005 - DT_CONTROL_S)) <= DT_CONTROL_S
    half_s = 0.005 - DT_CONTROL_S / 2 + NOMINAL_SMOOTHING_S * np.log(2.0)
    assert abs(t_s[np.argmax(target >= 0.5)] - half_s) <= DT_CONTROL_S


@pytest.mark.parametrize("damping", [0.5, 0.6, 0.8])
@pytest.mark.parametrize("latency_s, fraction", [(0.035, 0.1), (0.050, 0.1), (0.060, 0.5)])
def test_a_second_order_step_starts_after_the_dead_time_and_overshoots_by_the_analytic_amount(latency_s, fraction,
                                                                                             damping):
    stream = configured(latency_s, fraction=fraction, second_order=True, damping=damping)
    target = step_response(stream, steps=600)
    t_s = substep_times(target.size)
    delay = fraction * latency_s
    assert abs(t_s[np.argmax(target > 1e-9)] - (delay - DT_CONTROL_S)) <= DT_CONTROL_S
    overshoot = target.max() - 1.0
    # The stream reaches the step over one control period (the interpolation), not at once: a few 1e-3 less.
    assert overshoot == pytest.approx(np.exp(-np.pi * damping / np.sqrt(1 - damping**2)), abs=0.01)
    assert target[-1] == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("second_order", [False, True])
@pytest.mark.parametrize("latency_s, fraction", [(0.020, 0.1), (0.035, SERVO_NOMINAL_DEAD_TIME_FRACTION),
                                                 (0.035, 0.5), (0.050, 0.9), (0.060, 0.1), (0.060, 1.0)])
def test_a_ramp_lags_by_the_total_latency_in_either_form(latency_s, fraction, second_order):
    """The steady lag of a ramp: dead time + τ for the first-order form, dead time + 2ζ/ω for the second."""
    steps = 1000
    stream = configured(latency_s, fraction=fraction, second_order=second_order, damping=0.6)
    out = np.concatenate([stream.push(np.full((1, 6), k * 1e-3))[0][0, :, 0] for k in range(steps)])
    t_s = substep_times(out.size)
    rate_per_s = 1e-3 / DT_CONTROL_S
    lag_s = (rate_per_s * t_s[-1] - out[-1]) / rate_per_s  # command k was issued at k·period
    # The smoothing reads each substep's input at its end: half a substep ahead of a continuous lag.
    assert lag_s == pytest.approx(latency_s, abs=0.5 * DT_CONTROL_S / SUBSTEPS + 1e-6)


def _ramp_punctual_and_jittered(steps: int, seed: int, smoothing_s: float = NOMINAL_SMOOTHING_S
                                ) -> tuple[np.ndarray, np.ndarray]:
    """A 1 mrad-per-step ramp through two worlds at 35 ms, the second with 4 ms of jitter: (targets, rates), each
    (2, steps × SUBSTEPS) for joint 0."""
    stream = configured(np.array([0.035, 0.035]), np.array([0.0, 0.004]), fraction=fraction_for(0.035, smoothing_s),
                        worlds=2)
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
    for smoothing_s in (0.004, NOMINAL_SMOOTHING_S):
        target, rate = (x[:, 160:] for x in _ramp_punctual_and_jittered(120, seed=1, smoothing_s=smoothing_s))
        assert np.all(np.diff(target[1]) >= -1e-15)
        kicks[smoothing_s] = np.abs(np.diff(rate[1])).max()
    assert kicks[NOMINAL_SMOOTHING_S] < kicks[0.004] / 10


def test_latency_beyond_capacity_is_refused():
    with pytest.raises(ValueError, match="max_latency_s"):
        configured(0.06, max_latency_s=0.05)


@pytest.mark.parametrize("fraction, second_order, damping", [(-0.1, False, 0.7), (1.1, False, 0.7),
                                                             (0.5, True, 0.0)])
def test_an_impossible_member_is_refused(fraction, second_order, damping):
    with pytest.raises(ValueError, match="servo member"):
        configured(0.035, fraction=fraction, second_order=second_order, damping=damping)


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
    assert model.opt.timestep == DT_CONTROL_S / SUBSTEPS
    stream = configured(latency_s)
    stream.reset(np.ones(1, dtype=bool), home[None])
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
    delay_s = latency_s - NOMINAL_SMOOTHING_S  # the delay line's part: the rest is the lookahead smoothing
    half_s = delay_s - DT_CONTROL_S / 2 + NOMINAL_SMOOTHING_S * np.log(2.0)
    assert abs(t_s[np.argmax(elbow >= 0.5)] - half_s) <= DT_CONTROL_S  # the stiff servo adds < 1 cycle
    assert np.max(np.abs(elbow[t_s < delay_s - DT_CONTROL_S])) < 0.02  # nothing moves before the delay has passed
    assert elbow[-1] == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize("fraction, second_order", [(SERVO_NOMINAL_DEAD_TIME_FRACTION, False), (0.1, False),
                                                     (0.5, False), (0.9, False), (0.1, True)])
@pytest.mark.parametrize("latency_s", [0.020, 0.035, 0.060])
def test_slow_signal_lags_by_the_latency(latency_s, fraction, second_order):
    """How the UR's ~35 ms was measured: the lag that best aligns command and motion (cross-correlation), for
    every split of the latency and either form."""
    stream = configured(latency_s, fraction=fraction, second_order=second_order, damping=0.6)
    t_cmd = np.arange(3000) * DT_CONTROL_S
    command = np.sin(2 * np.pi * t_cmd / 2.0)  # a 2 s period: slow against every member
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


def test_pinned_presets_draw_exactly_the_nominal_member_and_randomised_ones_draw_the_family():
    rng = np.random.default_rng(0)
    for name in PRESETS:
        cfg = load_randomization(name)
        drawn = cfg.sample(rng, 400)
        if cfg.command_latency_s.is_pinned:
            assert np.all(drawn["servo_dead_time_fraction"] == SERVO_NOMINAL_DEAD_TIME_FRACTION), name
            assert np.all(drawn["servo_second_order_share"] == 0.0), name
        else:
            fraction = drawn["servo_dead_time_fraction"]
            assert 0.1 <= fraction.min() < 0.2 and 0.9 < fraction.max() <= 1.0, name
            assert set(np.unique(drawn["servo_second_order_share"])) == {0.0, 1.0}, name
            assert 0.1 < drawn["servo_second_order_share"].mean() < 0.4, name
            assert np.all((drawn["servo_damping_ratio"] >= 0.5) & (drawn["servo_damping_ratio"] <= 1.0)), name


def test_the_servo_member_draws_leave_every_older_parameter_s_draws_as_they_were():
    """The family's parameters draw from a child stream: the main stream, and so every seed's episode, is the
    one the nominal-member releases drew."""
    cfg = load_randomization("wide")
    rng = np.random.default_rng([7, 0])
    drawn = cfg.sample(rng, 1)
    legacy = np.random.default_rng([7, 0])
    for name, spec in RandomizationConfig.specs().items():
        if not spec.own_stream:
            assert drawn[name][0] == getattr(cfg, name).quantile(legacy.random(1))[0], name
    assert rng.random() == legacy.random()


@pytest.mark.parametrize(("second_order", "damping"), [(True, 0.5), (True, 0.7), (True, 1.0), (False, 0.7)])
def test_the_overshoot_past_a_stopped_ramp_is_what_the_bounds_add(second_order, damping):
    """A ramp at v that stops dead: the arm ends at most v·overshoot_s past the command (the bounds of
    auscult.faults.world add it to the latency), and an underdamped member does overshoot by that much."""
    speed, latency_s = 0.05, 0.035  # rad/s on every joint
    stream = configured(latency_s, fraction=0.1, second_order=second_order, damping=damping)
    ramp_steps = 200
    commands = [np.full((1, 6), speed * DT_CONTROL_S * min(k, ramp_steps)) for k in range(1, 400)]
    peak = max(stream.push(q)[0][0, -1, 0] for q in commands)
    past_m = peak - speed * DT_CONTROL_S * ramp_steps
    expected = speed * stream.overshoot_s[0]
    assert past_m <= expected + 1e-3 * speed * latency_s
    if second_order and damping < 1.0:
        assert expected > 0.05 * speed * latency_s
        assert past_m == pytest.approx(expected, rel=0.05)
