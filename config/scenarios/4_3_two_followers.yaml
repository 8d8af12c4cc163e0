# Paper section 4.3: one leader moving in a line, two followers, one on each side; the leader
# makes an unexpected turn. Small pool (2.2 x 1.4 x 0.5 m). Both followers start in the wrong
# place and must find their sides.
name: 4_3_two_followers
section: "4.3"
robot_model: ../bluebot.yaml
tank: {type: box, length_m: 2.2, width_m: 1.4, depth_m: 0.5}
duration_s: 40
seed: 1
perception: {mode: rendered, period_s: 0.2}
leaders:
  - name: leader
    start: {position_m: [-0.8, -0.25, 0.20], yaw_deg: 0}
    controller:
      type: leader
      motion: straight
      caudal_hz: 1.2
      depth_m: 0.20
      script:                         # the unexpected turn: left pectoral, toward +y
        - {at_s: 14, pectoral_left_hz: 6.0}
        - {at_s: 20, pectoral_left_hz: 0.0}
followers:
  - name: right
    start: {position_m: [-1.0, -0.55, 0.15], yaw_deg: 0}
    controller:
      type: follower
      slot: {alpha_deg: 90, lateral_m: 0.20}
      depth: {pitch_range_deg: [-1, 1]}
  - name: left
    start: {position_m: [-1.0, 0.05, 0.25], yaw_deg: 0}
    controller:
      type: follower
      slot: {alpha_deg: -90, lateral_m: 0.20}
      depth: {pitch_range_deg: [-1, 1]}
