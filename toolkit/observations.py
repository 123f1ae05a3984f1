"""The actor observation: the paper's state S first, then what a policy needs to anticipate the breathing.

The layout is data (`ACTOR_TERMS`) so the env docstring, the policy manifest and the deploy runtime all read the
same description. Nothing in it is an absolute position: Pz is measured from the contact-onset height.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ObservationTerm:
    """A contiguous block of the observation vector."""

    name: str
    size: int
    unit: str
    description: str
    sampled_from: str | None = None
    """For a history of another (one-value) term: that term's name. A warm start that adds the history gives it that
    term's normaliser statistics, since a history filled at reset has no spread of its own to seed from."""


LATENCY_TERM = ObservationTerm(
    "command_latency_s", 1, "s", "the arm's nominal command-to-motion latency (training: each world's drawn latency, "
    "without its jitter; deploy: the robot description's control.command_latency_s)")
"""Optional last term: a known property of the arm, like the desired force a task input. Without it one policy
must hedge across every latency it trained on (trained at 20-60 ms it lost the 20 and 35 ms cases it held when
trained at 35 ms alone)."""


def actor_terms(history_len: int, history_stride: int, control_dt_s: float = 0.002,
                command_latency: bool = False, pz_history_len: int = 0,
                pz_history_stride: int = 50) -> tuple[ObservationTerm, ...]:
    """The actor observation layout for a given history length (index order); `pz_history_len` > 0 adds the
    breath-long height history, `command_latency` appends LATENCY_TERM."""
    span_ms = history_len * history_stride * control_dt_s * 1000.0
    pz_span_s = pz_history_len * pz_history_stride * control_dt_s
    pz_history = (ObservationTerm("pz_history_m", pz_history_len, "m",
                                  f"flange z relative to the contact-onset height, newest first, every "
                                  f"{pz_history_stride} steps ({pz_span_s:.1f} s: the breath's rhythm)", "pz_m"),
                  ) if pz_history_len else ()
    return (
        ObservationTerm("pz_m", 1, "m", "flange z relative to the height where contact began (paper's Pz)"),
        ObservationTerm("vz_m_per_s", 1, "m/s", "flange z speed (paper's V)"),
        ObservationTerm("force_xy_n", 2, "N", "external force on the tool, tool frame x, y (paper's Fx, Fy)"),
        ObservationTerm("force_z_n", 1, "N", "Kalman-filtered external force along tool z; pressing is negative "
                                               "(paper's Fz)"),
        ObservationTerm("torque_n_m", 3, "N·m", "external torque on the tool, tool frame (paper's Tx, Ty, Tz)"),
        ObservationTerm("desired_force_n", 1, "N", "desired normal contact force"),
        ObservationTerm("force_rate_n_per_s", 1, "N/s", "Kalman-filtered rate of the normal force"),
        ObservationTerm("force_error_history_n", history_len, "N",
                        f"filtered normal force minus desired, newest first, every {history_stride} steps "
                        f"({span_ms:.0f} ms)"),
        ObservationTerm("dz_history_m", history_len, "m",
                        f"commanded Δz summed over each {history_stride}-step window, newest first (what is still "
                        f"in flight through the servo delay)"),
    ) + pz_history + ((LATENCY_TERM,) if command_latency else ())


class ObservationBuilder:
    """Keeps the force-error and Δz histories of N worlds and assembles the actor observation."""

    def __init__(self, num_worlds: int, history_len: int, history_stride: int, command_latency: bool = False,
                 pz_history_len: int = 0, pz_history_stride: int = 50):
        self.history_len = history_len
        self.pz_history_len, self.pz_history_stride = pz_history_len, pz_history_stride
        self._pz_span = max(pz_history_len * pz_history_stride, 1)
        self._pz = np.zeros((num_worlds, self._pz_span))
        self._pz_head = 0
        self._pz_offsets = np.arange(pz_history_len) * pz_history_stride  # steps back of each sample, newest first
        self.command_latency = command_latency
        self.history_stride = history_stride
        span = max(history_len * history_stride, 1)
        self._span = span
        self._error = np.zeros((num_worlds, span))
        self._dz = np.zeros((num_worlds, span))
        self._head = 0
        self.size = sum(t.size for t in actor_terms(history_len, history_stride, command_latency=command_latency,
                                                    pz_history_len=pz_history_len))

    def reset(self, mask: np.ndarray, force_error_n: np.ndarray) -> None:
        """Fill the masked worlds' history with the current error, no motion and the onset height."""
        self._error[mask] = force_error_n[mask, None]
        self._dz[mask] = 0.0
        self._pz[mask] = 0.0

    def push(self, force_error_n: np.ndarray, dz_m: np.ndarray, pz_m: np.ndarray) -> None:
        """Record this step's filtered force error, commanded Δz and flange height above the onset."""
        self._head = (self._head + 1) % self._span
        self._error[:, self._head] = force_error_n
        self._dz[:, self._head] = dz_m
        if self.pz_history_len:  # off by default: no work on the env's and the robot's step
            self._pz_head = (self._pz_head + 1) % self._pz_span
            self._pz[:, self._pz_head] = pz_m

    def actor(self, pz_m, vz_m_per_s, wrench, filtered_force_n, filtered_rate_n_per_s, desired_force_n,
              command_latency_s=None) -> np.ndarray:
        """(N, size) actor observation in the order of `actor_terms`; `command_latency_s` is required exactly when
        the builder observes it."""
        if (command_latency_s is not None) != self.command_latency:
            raise ValueError("command_latency_s must be given exactly when the observation includes it")
        h, s = self.history_len, self.history_stride
        newest_first = (self._head - np.arange(h * s)) % self._span
        error_hist = self._error[:, newest_first[::s]]
        dz_hist = self._dz[:, newest_first].reshape(-1, h, s).sum(axis=2) if h else self._dz[:, :0]
        pz_hist = (self._pz[:, (self._pz_head - self._pz_offsets) % self._pz_span] if self.pz_history_len
                   else self._pz[:, :0])
        return np.column_stack([
            pz_m, vz_m_per_s, wrench[:, :2], -filtered_force_n, wrench[:, 3:6], desired_force_n,
            filtered_rate_n_per_s, error_hist, dz_hist, pz_hist,
            *(() if command_latency_s is None else (command_latency_s,)),
        ])
