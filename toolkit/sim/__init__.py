"""The simulated plant: the MuJoCo scene and patient, the sensor and servo models, and `AuscultationCore`, the
pipeline of `docs/architecture.md` run over N worlds for training and evaluation."""
