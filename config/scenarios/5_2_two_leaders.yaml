# Paper section 5.2 (simulation): two leaders circling in opposite directions with different
# radii; six followers that each follow the nearer leader (the controller follows the nearest
# observation), reshuffling when the leaders cross. The authors' simulator's cylinder and clocks;
# random starts as in section 5.1, within 10 mm of the leaders' plane 0.30 m down.
name: 5_2_two_leaders
section: "5.2"
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}
duration_s: 500
seed: 1
perception: {mode: rendered, period_s: 0.5, jitter_frac: 0.1, random_phase: true}
leaders:
  - name: leader_ccw                # turns left (counterclockwise seen from above), radius ~0.97 m
    start: {position_m: [0.0, 1.1, 0.30], yaw_deg: 0}
    controller: {type: leader, motion: circle, turn: left, depth_m: 0.30}
  - name: leader_cw                 # turns right, wider circle (more caudal)
    start: {position_m: [0.0, -0.2, 0.30], yaw_deg: 180}
    controller: {type: leader, motion: circle, turn: right, caudal_hz: 0.45, depth_m: 0.30}
followers:
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.29, depth_max_m: 0.31}
    controller: {type: follower, slot: {alpha_deg: 90, lateral_m: 0.30}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.29, depth_max_m: 0.31}
    controller: {type: follower, slot: {alpha_deg: -90, lateral_m: 0.30}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.29, depth_max_m: 0.31}
    controller: {type: follower, slot: {alpha_deg: 90, lateral_m: 0.30}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.29, depth_max_m: 0.31}
    controller: {type: follower, slot: {alpha_deg: -90, lateral_m: 0.30}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.29, depth_max_m: 0.31}
    controller: {type: follower, slot: {alpha_deg: 90, lateral_m: 0.30}}
  - start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.29, depth_max_m: 0.31}
    controller: {type: follower, slot: {alpha_deg: -90, lateral_m: 0.30}}
