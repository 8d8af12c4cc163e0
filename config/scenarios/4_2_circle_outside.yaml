# Paper section 4.2: follow a leader swimming in a circle, at a different depth, on the outside.
# The leader turns right (toward +y), so the circle's centre is on its right: outside = -90 deg.
# Lateral 150 mm, leader 40 to 45 degrees above the follower (pitch range [-45, -40] degrees):
# wanted distance 196 to 212 mm. Big tank.
name: 4_2_circle_outside
section: "4.2"
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.4, depth_m: 2.4}
duration_s: 260
seed: 1
perception: {mode: rendered, period_s: 0.2}
leaders:
  - name: leader
    start: {position_m: [0.0, -1.0, 0.30], yaw_deg: 0}
    controller: {type: leader, motion: circle, turn: right, depth_m: 0.30}
followers:
  - name: outside
    start: {position_m: [-0.6, -1.5, 0.45], yaw_deg: 10}
    controller:
      type: follower
      slot: {alpha_deg: -90, lateral_m: 0.15}
      depth: {pitch_range_deg: [-45, -40]}
