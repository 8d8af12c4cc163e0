# The paper's section 5.2: six followers in a hexagon round a circling leader, and the two-leader
# experiment, 30 random trials of 500 s each, metrics over the last 300 s. Trial i = seed i.
#   build/bin/shoal-sweep run config/sweeps/paper_5_2.yaml --out out/paper_5_2
name: paper_5_2
scenarios:
  - ../scenarios/5_2_hexagon.yaml
  - ../scenarios/5_2_two_leaders.yaml
seeds: {count: 30, first: 0}
profiles: [default]
duration_s: 500
mode: in-process
perception: analytic
log: truth
metrics_from_s: 200
