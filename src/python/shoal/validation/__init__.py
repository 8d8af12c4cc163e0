"""shoal.validation: shoal against the authors' simulator. formation: the formation metrics
(docs/METRICS.md) that reduce both simulators' trajectories alike; scripts/validate.py (make
validate) and scripts/reference_data.py use them."""
