# The paper's section 5.1: four conditions (inside/outside the leader's circle, tanh/zones
# control) x 30 random trials of 500 s, metrics over the last 300 s. Trial i = seed i.
#   build/bin/shoal-sweep run config/sweeps/paper_5_1.yaml --out out/paper_5_1
name: paper_5_1
scenarios:
  - ../scenarios/5_1_inside_tanh.yaml
  - ../scenarios/5_1_outside_tanh.yaml
  - ../scenarios/5_1_inside_zones.yaml
  - ../scenarios/5_1_outside_zones.yaml
seeds: {count: 30, first: 0}
profiles: [default]
duration_s: 500
mode: in-process
perception: analytic
log: truth
metrics_from_s: 200
