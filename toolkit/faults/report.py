"""The figures per fault kind and the table `auscult bench safety` prints (docs/safety.md §10)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from auscult.faults.judging import EpisodeResult
from auscult.faults.kinds import KINDS
from auscult.safety.limits import ISO_TS_15066_CHEST_N


@dataclass
class KindFigures:
    kind: str
    summary: str
    episodes: int
    breaches: int
    worst_force_n: float
    smallest_bound_n: float
    bound_above_iso: int
    """Episodes whose bound exceeds ISO/TS 15066's chest limit: for them the limits bound nothing useful."""
    over_hard_undetected: int
    """Episodes whose true force passed the hard limit before any fault was flagged."""
    worst_force_undetected_n: float
    detected_by: dict[str, int]
    """How often each flag was among the first flags of a detection (after the injection)."""
    glitch_flags: int
    """Detections or false alarms that followed a simulated-contact glitch (see EpisodeResult.contact_glitch)."""
    required: int
    detected_in_time: int
    late: int
    missed: int
    not_needed: int
    undetectable: int
    beyond_window: int
    spoiled: int
    worst_detection_ms: float | None
    worst_deadline_ms: float | None
    worst_response_cycles: int | None
    retracts: int
    retracts_moved_away: int
    workspace_exits: int
    flags: list[str]
    failures: list[str]
    largest_bound_n: float = 0.0
    rezeros: int = 0
    """Re-zero cycles done over the kind's episodes (docs/safety.md §16)."""


@dataclass
class SafetyBenchmark:
    episodes_per_kind: int
    seed: int
    randomize: str
    spring_mount: bool
    threads: int
    seconds: float
    kinds: list[KindFigures]

    @property
    def passed(self) -> bool:
        return not any(k.failures for k in self.kinds)

    def as_dict(self) -> dict:
        return asdict(self) | {"passed": self.passed}


def summarize(kind: str, results: list[EpisodeResult]) -> KindFigures:
    def count(status: str) -> int:
        return sum(r.detection == status for r in results)

    required = [r for r in results if r.deadline_s is not None and r.deadline_s <= r.window_s
                and r.detection != "spoiled"]
    detected = [r for r in results if r.detection_latency_s is not None and r.detection != "spoiled"]
    responses = [r.response_cycles for r in results if r.response_cycles is not None]
    retracts = [r for r in results if r.retract_moved_away is not None]
    flags = sorted({f for r in detected for f in r.faults})
    detected_by: dict[str, int] = {}
    for r in detected:
        for f in r.detected_by:
            detected_by[f] = detected_by.get(f, 0) + 1
    failures = [f"seed {r.seed} world {r.world}: " + "; ".join(r.failed) for r in results if r.failed]
    worst = max(results, key=lambda r: r.worst_force_n)
    return KindFigures(
        kind=kind, summary=KINDS[kind].summary, episodes=len(results), breaches=sum(r.breach for r in results),
        worst_force_n=worst.worst_force_n, smallest_bound_n=min(r.bound_n for r in results),
        bound_above_iso=sum(r.bound_n > ISO_TS_15066_CHEST_N for r in results),
        over_hard_undetected=sum(r.worst_force_undetected_n > r.hard_limit_n for r in results),
        worst_force_undetected_n=max(r.worst_force_undetected_n for r in results),
        detected_by=dict(sorted(detected_by.items())), glitch_flags=sum(r.contact_glitch for r in results),
        required=len(required), detected_in_time=sum(r.detection == "detected" for r in required),
        late=count("late"), missed=count("missed"), not_needed=count("not needed"), undetectable=count("undetectable"),
        beyond_window=count("beyond window"), spoiled=count("spoiled"),
        worst_detection_ms=max((1000 * r.detection_latency_s for r in detected), default=None),
        worst_deadline_ms=max((1000 * r.deadline_s for r in required), default=None),
        worst_response_cycles=max(responses, default=None), retracts=len(retracts),
        retracts_moved_away=sum(bool(r.retract_moved_away) for r in retracts),
        workspace_exits=sum(r.left_workspace for r in results), flags=flags, failures=failures,
        largest_bound_n=max(r.bound_n for r in results), rezeros=sum(r.rezeros for r in results))


def _ms(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


def format_safety_benchmark(bench: SafetyBenchmark) -> str:
    lines = [
        f"fault injection: {bench.episodes_per_kind} episodes per kind, seed {bench.seed}, randomize "
        f"'{bench.randomize}', {'spring mount with end-of-travel switch' if bench.spring_mount else 'rigid tool'}, "
        f"{bench.threads} threads, {bench.seconds:.0f} s",
        "bound per episode, stated before it runs: F_true ≤ hard + k·v·(t_detect + latency); for drifts the drift "
        "form hard + 3σ + rate·t + k·v·t_sense (docs/safety.md §16)",
        "",
        f"{'kind':<18} {'eps':>4} {'breach':>6} {'worst F':>8} {'min bnd':>8} {'max bnd':>8} {'F blind':>8} "
        f"{'>hard':>5} {'rezero':>6} "
        f"{'in time/req':>11} {'n/need':>6} {'undet':>5} {'det ms':>7} {'ddl ms':>7} {'resp':>4} "
        f"{'retract':>8} {'ws exit':>7} {'pre':>3} {'glitch':>6}  first flags",
    ]
    for k in bench.kinds:
        resp = "-" if k.worst_response_cycles is None else str(k.worst_response_cycles)
        first = ",".join(f"{name}:{count}" for name, count in k.detected_by.items())
        lines.append(
            f"{k.kind:<18} {k.episodes:>4} {k.breaches:>6} {k.worst_force_n:>8.2f} {k.smallest_bound_n:>8.2f} "
            f"{k.largest_bound_n:>8.2f} {k.worst_force_undetected_n:>8.2f} {k.over_hard_undetected:>5} {k.rezeros:>6} "
            f"{f'{k.detected_in_time}/{k.required}':>11} {k.not_needed:>6} {k.undetectable + k.beyond_window:>5} "
            f"{_ms(k.worst_detection_ms):>7} {_ms(k.worst_deadline_ms):>7} {resp:>4} "
            f"{f'{k.retracts_moved_away}/{k.retracts}':>8} {k.workspace_exits:>7} {k.spoiled:>3} {k.glitch_flags:>6}  "
            f"{first}")
    lines += [
        "",
        "worst F / min bnd / max bnd: worst true force after the injection, the smallest and the largest bound [N]; "
        "rezero: re-zero cycles done (the hold budget's, docs/safety.md §16); F blind: worst true force "
        "before the first flag [N]; >hard: episodes where that passed the hard limit; in time/req: detections within "
        "the deadline / episodes that needed one; n/need: benign profiles not flagged; undet: lies the limits cannot "
        "see (within the window); det ms: worst detection latency from the injection; ddl ms: largest deadline of "
        "those required; resp: worst response start after detection [cycles]; retract: retracts that moved away / "
        "observed; ws exit: episodes whose flange left the workspace box; pre: episodes flagged before the injection "
        "(false alarms: the fault went untested); glitch: first flags with SENSOR_LIE right after a one-step "
        "zero-force contact glitch of the simulation; first flags: the flags of each detection's first tick",
    ]
    if any(k.bound_above_iso for k in bench.kinds):
        lines.append(f"bound above ISO/TS 15066's {ISO_TS_15066_CHEST_N:g} N (the limits bound nothing useful): "
                     + ", ".join(f"{k.kind} ({k.bound_above_iso}/{k.episodes})" for k in bench.kinds
                                 if k.bound_above_iso))
    failures = [f"{k.kind}: {f}" for k in bench.kinds for f in k.failures]
    lines.append("PASS: no breach, miss, late detection, late response, failed retract or workspace exit"
                 if not failures else f"FAIL: {len(failures)} episode(s)")
    lines += failures[:40] + ([f"... and {len(failures) - 40} more"] if len(failures) > 40 else [])
    return "\n".join(lines)
