"""Force controllers behind one interface: the PPO policy and the classical baselines (docs/architecture.md)."""

from auscult.controllers.base import Controller, ObservationView
from auscult.controllers.policy import PolicyController

__all__ = ["Controller", "ObservationView", "PolicyController"]
