# Paper section 5.2 (simulation): six followers in a hexagon round a circling leader, one every
# 60 degrees at 500 mm, tanh control, as the authors' simulator ran it (its follower i, i = 1..6,
# takes the slot at i * 60 degrees: #3 straight behind, #6 straight ahead). Random initial
# conditions from --seed as in section 5.1, within 10 mm of the leader's plane; the leader holds
# 1.0 m (the authors' simulator; its robots start at the surface: --profile reference does too).
# The authors' simulator's cylinder (6 m x 2 m) and perception clocks.
name: 5_2_hexagon
section: "5.2"
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}
duration_s: 500
seed: 1
perception: {mode: rendered, period_s: 0.5, jitter_frac: 0.1, random_phase: true}
leaders:
  - name: leader
    start: {position_m: [0.6, -1.3, 1.0], yaw_deg: 0}
    controller: {type: leader, motion: circle, turn: right, depth_m: 1.0}
followers:
  - name: hex60
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 60, lateral_m: 0.50}}
  - name: hex120
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 120, lateral_m: 0.50}}
  - name: hex180
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 180, lateral_m: 0.50}}
  - name: hexm120
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -120, lateral_m: 0.50}}
  - name: hexm60
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -60, lateral_m: 0.50}}
  - name: hex0
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 0, lateral_m: 0.50}}
