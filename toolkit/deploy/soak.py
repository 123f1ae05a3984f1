"""`auscult bench soak`: a dry run held for minutes, with faults at random intervals and an operator who answers them.

Three processes as in any dry run, started the way users start them: the twin (`auscult sim-driver`) with a fault
schedule drawn from the seed, and `auscult deploy --dry-run --domain-id N --record …` (runtime and watchdog). This
process is the operator: it writes each printed re-arm code into the re-arm file after a short delay, and presses
the dashboard's play when a foreign publisher had the program stopped. It samples the runtime's resident memory
and the MCAP's size every few seconds, and at the end reads the run's summary, the twin's report and the MCAP.

Faults, one every 35-55 s from 20 s in, in shuffled rounds: a wrench dropout, a force spike, a program stop (its
play comes from the twin after 2 s; the re-arm from this operator) and a foreign command publisher for 3 s. With
`drift_n_per_s` the twin's F/T reading also drifts low at that rate for the whole run, which the hold budget's
re-zero cycles answer (docs/safety.md §16): the soak then also holds the twin's largest true force to the drift form
of the bound, stated before the run.
"""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from auscult.deploy import exclusivity, ros_io
from auscult.errors import ConfigError

FAULTS = ("wrench_dropout@{t}:0.05", "force_spike@{t}:0.01=25", "program_stop@{t}:2", "foreign_command@{t}:3")
FIRST_FAULT_S = 20.0
GAP_S = (35.0, 55.0)
OPERATOR_DELAY_S = 0.5
"""How long the operator takes to answer a printed code (and to press play after a dashboard stop: 4 s, once the
foreign publisher's 3 s are over)."""
SAMPLE_PERIOD_S = 5.0
DETECTION_BOUND_S = {"wrench_dropout": 0.05, "force_spike": 0.05, "program_stop": 0.1,
                     "foreign_command": exclusivity.DETECTION_BOUND_S}
"""The bound each kind's detection is judged by [s]: the sensor timeout and a spike's debounce are a few cycles (a
margin for the host's scheduling), a program stop is read from its latched topic, a foreign publisher's bound is
auscult.deploy.exclusivity.DETECTION_BOUND_S."""


@dataclass
class SoakReport:
    minutes: float
    seed: int
    ended_by: str | None
    faults: list[dict] = field(default_factory=list)
    per_minute: list[dict] = field(default_factory=list)
    time_in_state_s: dict[str, float] = field(default_factory=dict)
    paused_s: float = 0.0
    true_force_within_band_pct: float | None = None
    filtered_force_within_band_pct: float | None = None
    rss_mb: list[tuple[float, float]] = field(default_factory=list)
    """(seconds since motion, resident MB of the runtime's process) every SAMPLE_PERIOD_S."""
    rss_growth_mb: float | None = None
    """Resident memory at the end less at one minute in (after the first minute's warm-up)."""
    drift_n_per_s: float = 0.0
    drift_bound_n: float | None = None
    """The drift form of the bound for the twin's drift, stated before the run (None without a drift)."""
    true_force_max_n: float | None = None
    rezero_cycles: int = 0
    time_in_rezero_cycles_s: float = 0.0
    duty_cycle_pct: float | None = None
    mcap: dict[str, Any] = field(default_factory=dict)
    checks: dict[str, bool] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(self.checks.values())


def schedule(minutes: float, seed: int) -> list[str]:
    rng = random.Random(seed)
    out, t, kinds = [], FIRST_FAULT_S, []
    while t < 60.0 * minutes - 15.0:
        if not kinds:
            kinds = list(FAULTS)
            rng.shuffle(kinds)
        out.append(kinds.pop().format(t=round(t, 1)))
        t += rng.uniform(*GAP_S)
    return out


def _rss_mb(pid: int) -> float | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


class Operator:
    """Reads the runtime's lines; answers codes and dashboard stops as a person at the machine would."""

    def __init__(self, proc: subprocess.Popen, rearm_file: Path, play: Any):
        self.proc, self.rearm_file, self.play = proc, rearm_file, play
        self.codes_answered = self.plays = 0
        self.tail: list[str] = []
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        for line in self.proc.stderr:
            self.tail = (self.tail + [line.rstrip()])[-40:]
            if line.startswith("re-arm code "):
                code = line.split()[2].rstrip(":")
                threading.Timer(OPERATOR_DELAY_S, self._answer, (code,)).start()
            elif "the dashboard stopped the program" in line:
                threading.Timer(4.0, self._play).start()

    def _answer(self, code: str) -> None:
        self.rearm_file.write_text(code + "\n", encoding="utf-8")
        self.codes_answered += 1

    def _play(self) -> None:
        if self.play():
            self.plays += 1

    def join(self) -> None:
        self._thread.join(timeout=10.0)


def drift_bound_n(rate_n_per_s: float, seed: int) -> float:
    """The drift form of the bound (auscult.faults.kinds.BiasDrift.stated_bound) for the twin's patient at `rate`."""
    import numpy as np

    from auscult.env_config import EnvConfig
    from auscult.faults.kinds import KINDS
    from auscult.faults.vocabulary import FaultName
    from auscult.faults.world import WorldContext
    from auscult.randomization import load_randomization
    from auscult.robots import load_robot
    from auscult.sim.core import AuscultationCore

    core = AuscultationCore(load_robot("ur5e"), load_randomization("paper"), EnvConfig(), num_worlds=1, seed=seed)
    stated = KINDS[FaultName.BIAS_DRIFT].stated_bound({"rate_n_per_s": np.array([rate_n_per_s])},
                                                      WorldContext.of(core))
    return float(stated.bound_n[0])


def run_soak(minutes: float, seed: int, out_dir: Path, progress: Any = None, drift_n_per_s: float = 0.0) -> SoakReport:
    if not (math.isfinite(minutes) and minutes > 0):
        raise ConfigError(f"--minutes must be positive, got {minutes}")
    if not (math.isfinite(drift_n_per_s) and drift_n_per_s >= 0):
        raise ConfigError(f"--drift must be finite and >= 0, got {drift_n_per_s}")
    rclpy = ros_io.require_ros()
    from auscult.robots import load_robot

    robot = load_robot("ur5e")
    out_dir.mkdir(parents=True, exist_ok=True)
    faults = schedule(minutes, seed)
    if drift_n_per_s > 0:
        faults.append(f"bias_drift@0:{60.0 * minutes:g}={drift_n_per_s:g}")
    lease = ros_io.DomainLease()
    env = ros_io.localhost_only_env(lease.domain_id)
    os.environ.update(env)
    cli = [sys.executable, "-m", "auscult.cli.main"]
    duration_s = 60.0 * minutes
    twin = subprocess.Popen([*cli, "sim-driver", "--seed", str(seed), "--report", str(out_dir / "twin.json"),
                             "--parent-pid", str(os.getpid()), *[a for f in faults for a in ("--fault", f)]],
                            env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=(out_dir / "twin.log").open("w"), start_new_session=True)
    rclpy.init()
    node = rclpy.create_node("auscult_soak_operator")
    play_service = robot.ros2.services.play.name
    deploy = None
    try:
        deploy = subprocess.Popen([*cli, "deploy", "--dry-run", "--domain-id", str(lease.domain_id), "--duration",
                                   str(duration_s), "--record", str(out_dir / "run.mcap"), "--summary-json",
                                   str(out_dir / "summary.json"), "--rearm-file", str(out_dir / "rearm"),
                                   "--log-dir", str(out_dir / "logs"), "--connect-timeout", "30"],
                                  env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True, start_new_session=True)
        operator = Operator(deploy, out_dir / "rearm",
                            lambda: ros_io.call_trigger(node, play_service, timeout_s=2.0) is True)
        report = SoakReport(minutes, seed, None, drift_n_per_s=drift_n_per_s,
                            drift_bound_n=drift_bound_n(drift_n_per_s, seed) if drift_n_per_s > 0 else None)
        mcap = out_dir / "run.mcap"
        started = None
        while deploy.poll() is None:
            time.sleep(SAMPLE_PERIOD_S if started is not None else 0.2)
            if started is None and mcap.is_file():
                started = time.monotonic()  # the log opens as the runtime is built: motion follows in seconds
            if started is not None:
                rss = _rss_mb(deploy.pid)
                if rss is not None:
                    t = time.monotonic() - started
                    report.rss_mb.append((round(t, 1), round(rss, 2)))
                    report.mcap.setdefault("bytes_at", []).append((round(t, 1), mcap.stat().st_size))
                    if progress is not None:
                        progress(t, duration_s, rss)
        operator.join()
        stdout = deploy.stdout.read()
    finally:
        if deploy is not None and deploy.poll() is None:
            deploy.kill()
        node.destroy_node()
        rclpy.try_shutdown()
        twin.terminate()
        try:
            twin.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            twin.kill()
        lease.release()
    if deploy.returncode != 0:
        raise ConfigError(f"the soak's dry run ended with code {deploy.returncode}: "
                          f"{' | '.join(operator.tail[-3:]) or stdout[-300:]}")
    return _judge(report, out_dir, operator)


def _judge(report: SoakReport, out_dir: Path, operator: Operator) -> SoakReport:
    summary = json.loads((out_dir / "summary.json").read_text(encoding="utf-8"))
    twin = json.loads((out_dir / "twin.json").read_text(encoding="utf-8"))
    report.ended_by = summary.get("stop_reason")
    report.time_in_state_s = summary.get("time_in_state_s", {})
    report.paused_s = summary.get("paused_s", 0.0)
    report.true_force_within_band_pct = (summary.get("true_force") or {}).get("within_band_pct")
    report.filtered_force_within_band_pct = (summary.get("filtered_force") or {}).get("within_band_pct")
    report.per_minute = summary.get("loop_per_minute", [])
    report.true_force_max_n = twin.get("max_contact_force_n")
    report.rezero_cycles = summary.get("rezero_cycles", 0)
    report.time_in_rezero_cycles_s = summary.get("time_in_rezero_cycles_s", 0.0)
    report.duty_cycle_pct = summary.get("duty_cycle_pct")
    responses = summary.get("responses", [])
    foreign = summary.get("foreign_publishers", [])
    for injected in twin.get("faults_injected", []):
        kind = injected["kind"]
        if kind == "bias_drift":  # the run-long drift: the hold budget answers it, judged by its bound below
            continue
        since = injected.get("publishing_since_unix_s", injected["at_unix_s"])
        if kind == "foreign_command":
            answer = next((f for f in foreign if f["latched_unix_s"] >= since - 1e-3), None)
            latency = answer["latched_unix_s"] - since if answer else None
            response = (f"{answer['state']} → retract; dashboard: {answer['dashboard_stop']}" if answer else None)
        else:
            answer = next((r for r in responses if r["unix_s"] >= since - 1e-3), None)
            latency = answer["unix_s"] - since if answer else None
            response = f"{', '.join(answer['faults'])} → {answer['response']}" if answer else None
        report.faults.append({"kind": kind, "at_s": round(injected["at_s"], 2), "latency_ms":
                              None if latency is None else round(1000 * latency, 1), "response": response,
                              "within_bound": latency is not None and latency <= DETECTION_BOUND_S[kind]})
    if report.rss_mb:
        after_warmup = [mb for t, mb in report.rss_mb if t >= 60.0] or [report.rss_mb[0][1]]
        report.rss_growth_mb = round(report.rss_mb[-1][1] - after_warmup[0], 2)
    report.mcap.update(_mcap_check(out_dir / "run.mcap", summary))
    sizes = report.mcap.pop("bytes_at", [])
    report.mcap["mb_per_minute"] = [round((b1 - b0) / 1e6 * 60.0 / max(t1 - t0, 1e-9), 2)
                                    for (t0, b0), (t1, b1) in zip(sizes[::12], sizes[12::12], strict=False)]
    issued = sum("re-arm code" in e and "issued" in e for e in summary.get("events", []))
    accepted = sum("re-arm accepted" in e for e in summary.get("events", []))
    report.checks = {
        "ended by its duration": report.ended_by == "duration",
        "every injected fault detected and answered within its bound": bool(report.faults) and all(
            f["within_bound"] for f in report.faults),
        "loop rate within 2 % of the target in every full minute": bool(report.per_minute) and all(
            m["rate_held"] for m in report.per_minute[:-1] or report.per_minute),
        "resident memory growth under 20 MB": report.rss_growth_mb is not None and report.rss_growth_mb < 20.0,
        "MCAP opens and is complete": report.mcap.get("complete", False),
        # A code issued as the run's duration ran out may be left unanswered; every other one must have re-armed.
        "every re-arm code issued was accepted (the last one may be cut by the duration)": 0 < accepted >= issued - 1,
    }
    if report.drift_bound_n is not None:
        report.checks["the twin's largest true force below the drift bound"] = (
            report.true_force_max_n is not None and report.true_force_max_n <= report.drift_bound_n)
    (out_dir / "soak.json").write_text(json.dumps(asdict(report) | {"passed": report.passed}, indent=2) + "\n",
                                       encoding="utf-8")
    return report


def _mcap_check(path: Path, summary: dict) -> dict[str, Any]:
    """Whether the MCAP opens, has its summary section, and holds every command the runtime sent."""
    from mcap.reader import make_reader

    try:
        with path.open("rb") as stream:
            reader = make_reader(stream)
            stats = reader.get_summary().statistics
            channels = reader.get_summary().channels
            counts = {channels[cid].topic: n for cid, n in stats.channel_message_counts.items()}
    except Exception as exc:  # noqa: BLE001 — any reader failure is "does not open", reported as such
        return {"complete": False, "error": f"{type(exc).__name__}: {exc}"}
    commands = counts.get("/forward_position_controller/commands", 0)
    span_s = (stats.message_end_time - stats.message_start_time) / 1e9
    return {"complete": commands == summary.get("commands_sent"), "messages": stats.message_count,
            "commands": commands, "span_s": round(span_s, 1), "size_mb": round(path.stat().st_size / 1e6, 1)}


def format_soak(report: SoakReport) -> str:
    lines = [f"soak: {report.minutes:g} min, seed {report.seed}, ended by {report.ended_by}"]
    track = report.time_in_state_s.get("TRACK", 0.0)
    total = sum(report.time_in_state_s.values()) + report.paused_s
    lines.append(f"time in TRACK {track:.1f} s of {total:.1f} s ({100 * track / max(total, 1e-9):.1f} %); settled "
                 f"steps in band: true force {report.true_force_within_band_pct}, filtered "
                 f"{report.filtered_force_within_band_pct} %")
    if report.drift_bound_n is not None:
        lines.append(f"drift {report.drift_n_per_s:g} N/s: {report.rezero_cycles} re-zero cycles "
                     f"({report.time_in_rezero_cycles_s:.1f} s in them, on the chest {report.duty_cycle_pct} %), largest "
                     f"true force {report.true_force_max_n:.2f} N against the drift bound {report.drift_bound_n:.2f} N")
    lines.append("minute   rate Hz   period p99 ms   compute p50 / p99 / max ms   overruns")
    for i, m in enumerate(report.per_minute):
        lines.append(f"{i + 1:>6}   {m['achieved_hz']:7.1f}   {m['period_p99_ms']:13.2f}   "
                     f"{m['compute_p50_ms']:.3f} / {m['compute_p99_ms']:.3f} / {m['compute_max_ms']:.3f}"
                     f"{m['overruns']:>14}")
    lines.append("fault              at s     detected after   response")
    for f in report.faults:
        latency = "not detected" if f["latency_ms"] is None else f"{f['latency_ms']:.1f} ms"
        lines.append(f"{f['kind']:<17}{f['at_s']:>7.1f}   {latency:>15}   {f['response']}")
    if report.rss_mb:
        lines.append(f"resident memory {report.rss_mb[0][1]:.1f} → {report.rss_mb[-1][1]:.1f} MB (growth after the "
                     f"first minute {report.rss_growth_mb} MB)")
    lines.append(f"MCAP: {report.mcap}")
    lines += [f"{'PASS' if ok else 'FAIL'}  {what}" for what, ok in report.checks.items()]
    return "\n".join(lines)
