# Scale (issue 17): one leader circling as in 5_2_hexagon and 49 tanh followers on three rings
# round it, 8 slots at 0.40 m (every 45 degrees), 16 at 0.80 m (every 22.5, offset 11.25) and 25
# at 1.20 m (every 14.4, offset 7.2): about 0.3 m between neighbouring slots, twice a hull's
# length, so the rings can fill without the followers piling on one another. The leader circles
# as in 5_2_hexagon.yaml (about 1 m radius, 1.0 m deep, in the authors' 6 m x 2 m cylinder),
# which keeps most of the outer ring's slots inside the tank (followers whose slot passes the
# wall press against it). Random starts from --seed as in section 5.1, spread over 0.8 to 1.2 m
# in depth so that few hulls overlap at t = 0. Perception on the robots' own 5 Hz (period
# 0.2 s), one common clock (no jitter, no random phase): every follower renders at the same
# stops, 49 robots' two cameras each.
name: swarm_50
section: "scale"
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}
duration_s: 60
seed: 1
perception: {mode: rendered, period_s: 0.2}
leaders:
  - name: leader
    start: {position_m: [0.6, -1.3, 1.0], yaw_deg: 0}
    controller: {type: leader, motion: circle, turn: right, depth_m: 1.0}
followers:
  # ring 1: 8 slots at 0.40 m
  - name: r1_00
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 0, lateral_m: 0.40}}
  - name: r1_01
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 45, lateral_m: 0.40}}
  - name: r1_02
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 90, lateral_m: 0.40}}
  - name: r1_03
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 135, lateral_m: 0.40}}
  - name: r1_04
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 180, lateral_m: 0.40}}
  - name: r1_05
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -135, lateral_m: 0.40}}
  - name: r1_06
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -90, lateral_m: 0.40}}
  - name: r1_07
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -45, lateral_m: 0.40}}
  # ring 2: 16 slots at 0.80 m
  - name: r2_00
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 11.25, lateral_m: 0.80}}
  - name: r2_01
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 33.75, lateral_m: 0.80}}
  - name: r2_02
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 56.25, lateral_m: 0.80}}
  - name: r2_03
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 78.75, lateral_m: 0.80}}
  - name: r2_04
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 101.25, lateral_m: 0.80}}
  - name: r2_05
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 123.75, lateral_m: 0.80}}
  - name: r2_06
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 146.25, lateral_m: 0.80}}
  - name: r2_07
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 168.75, lateral_m: 0.80}}
  - name: r2_08
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -168.75, lateral_m: 0.80}}
  - name: r2_09
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -146.25, lateral_m: 0.80}}
  - name: r2_10
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -123.75, lateral_m: 0.80}}
  - name: r2_11
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -101.25, lateral_m: 0.80}}
  - name: r2_12
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -78.75, lateral_m: 0.80}}
  - name: r2_13
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -56.25, lateral_m: 0.80}}
  - name: r2_14
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -33.75, lateral_m: 0.80}}
  - name: r2_15
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -11.25, lateral_m: 0.80}}
  # ring 3: 25 slots at 1.20 m
  - name: r3_00
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 7.2, lateral_m: 1.20}}
  - name: r3_01
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 21.6, lateral_m: 1.20}}
  - name: r3_02
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 36, lateral_m: 1.20}}
  - name: r3_03
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 50.4, lateral_m: 1.20}}
  - name: r3_04
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 64.8, lateral_m: 1.20}}
  - name: r3_05
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 79.2, lateral_m: 1.20}}
  - name: r3_06
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 93.6, lateral_m: 1.20}}
  - name: r3_07
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 108, lateral_m: 1.20}}
  - name: r3_08
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 122.4, lateral_m: 1.20}}
  - name: r3_09
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 136.8, lateral_m: 1.20}}
  - name: r3_10
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 151.2, lateral_m: 1.20}}
  - name: r3_11
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 165.6, lateral_m: 1.20}}
  - name: r3_12
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: 180, lateral_m: 1.20}}
  - name: r3_13
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -165.6, lateral_m: 1.20}}
  - name: r3_14
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -151.2, lateral_m: 1.20}}
  - name: r3_15
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -136.8, lateral_m: 1.20}}
  - name: r3_16
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -122.4, lateral_m: 1.20}}
  - name: r3_17
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -108, lateral_m: 1.20}}
  - name: r3_18
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -93.6, lateral_m: 1.20}}
  - name: r3_19
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -79.2, lateral_m: 1.20}}
  - name: r3_20
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -64.8, lateral_m: 1.20}}
  - name: r3_21
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -50.4, lateral_m: 1.20}}
  - name: r3_22
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -36, lateral_m: 1.20}}
  - name: r3_23
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -21.6, lateral_m: 1.20}}
  - name: r3_24
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.8, depth_max_m: 1.2}
    controller: {type: follower, law: tanh, slot: {alpha_deg: -7.2, lateral_m: 1.20}}
