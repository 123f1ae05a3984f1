"""Safety layer: validated limits, force filter, setpoint smoother, clamps and supervisor."""
