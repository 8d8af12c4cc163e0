# Paper section 5.2 (simulation): two leaders circling in opposite directions with different
# radii; six followers that each follow the nearer leader (the controller follows the nearest
# observation), reshuffling when the leaders cross. As the authors' simulator ran it: both leaders
# start at (0.2, -0.7) and hold 1.0 m; the first heads +x and turns right on half the pectoral of
# the second (a wider circle), the second turns left; follower i (i = 2..7) takes the slot at
# 90 + 36 (i - 2) degrees, 500 mm, with the caudal at tanh(distance to the leader / 0.6 m).
# That simulator leaves the second leader's heading as drawn at random for every robot (it fixes
# only the first's); here it heads +x too (the circles touch at the start), and
# scripts/validate.py's column (b) draws it (start.random_yaw).
# shoal starts the leaders 0.1 m apart in depth so their hulls do not overlap at t = 0 (the
# authors' robots are points; --profile reference starts both at the surface, contacts off).
name: 5_2_two_leaders
section: "5.2"
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}
duration_s: 500
seed: 1
perception: {mode: rendered, period_s: 0.5, jitter_frac: 0.1, random_phase: true}
leaders:
  - name: leader_cw                 # turns right, the wider circle
    start: {position_m: [0.2, -0.7, 0.95], yaw_deg: 0}
    controller: {type: leader, motion: circle, turn: right, pectoral_left_hz: 0.5, depth_m: 1.0}
  - name: leader_ccw                # turns left, radius ~0.97 m
    start: {position_m: [0.2, -0.7, 1.05]}   # yaw 0 (no yaw_deg, so random_yaw may be set)
    controller: {type: leader, motion: circle, turn: left, depth_m: 1.0}
followers:
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 90, lateral_m: 0.50}, tanh: {distance: leader}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 126, lateral_m: 0.50}, tanh: {distance: leader}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 162, lateral_m: 0.50}, tanh: {distance: leader}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -162, lateral_m: 0.50}, tanh: {distance: leader}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -126, lateral_m: 0.50}, tanh: {distance: leader}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.99, depth_max_m: 1.01}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -90, lateral_m: 0.50}, tanh: {distance: leader}}
