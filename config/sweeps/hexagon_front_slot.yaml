# How much the hexagon's unstable front slot (alpha 0, follower index 5) disturbs the other five:
# the same 30 rendered trials with the front follower's slot at 0.5 m (the paper's) and at
# 1.5 m ahead of the leader, out of the formation's way.
name: hexagon_front_slot
scenarios: [../scenarios/5_2_hexagon.yaml]
seeds: {count: 30, first: 0}
profiles: [default]
set:
  followers.5.controller.slot.lateral_m: [0.5, 1.5]
duration_s: 500
mode: in-process
perception: rendered
log: none
metrics_from_s: 200
