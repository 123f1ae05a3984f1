"""Safety layer: validated limits, force filter, setpoint smoother and supervisor."""
