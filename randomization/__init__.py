"""Domain randomisation: typed parameter ranges, samplers and YAML presets."""
