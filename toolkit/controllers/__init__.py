"""Force controllers behind one interface: the PPO policy and the classical baselines (docs/architecture.md)."""

from auscult.controllers.base import Controller, ObservationView
from auscult.controllers.policy import Policy, PolicyController, load_policy

__all__ = ["Controller", "ObservationView", "Policy", "PolicyController", "load_policy"]
