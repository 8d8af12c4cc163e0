# Paper section 4.1: follow a leader swimming in a straight line, in the same plane.
# The follower targets in-line behind the leader while farther than 500 mm, then side by side at
# 90 degrees and 200 mm (1.5 BL); pitch range [-1, 1] degrees keeps it in the leader's plane.
# Big tank (6.4 m across, 2.4 m deep). The paper's run lasted over 250 s in a tank that let the
# leader turn; here the leader crosses the tank once (about 5 m at 0.10 m/s). The follower starts
# 0.1 m above the leader's plane, behind and to its left.
name: 4_1_side_by_side
section: "4.1"
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.4, depth_m: 2.4}
duration_s: 50
seed: 1
perception: {mode: rendered, period_s: 0.2}
leaders:
  - name: leader
    start: {position_m: [-2.4, 0.0, 0.40], yaw_deg: 0}
    controller: {type: leader, motion: straight, caudal_hz: 1.2, depth_m: 0.40}
followers:
  - name: follower
    start: {position_m: [-3.0, -0.45, 0.30], yaw_deg: 15}
    controller:
      type: follower
      law: zones
      slot: {alpha_deg: 90, lateral_m: 0.20}
      zones: {approach_m: 0.5}
      approach: {target: in_line}
      depth: {pitch_range_deg: [-1, 1], dorsal_hz: 6.0}   # the hardware's on/off dorsal
