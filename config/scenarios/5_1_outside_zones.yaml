# Paper section 5.1 (simulation): a circling leader, one follower on the outside at 200 mm, zones
# control; random initial conditions drawn from --seed as in the authors' simulator (followers
# on a ring 0.5 to 2.5 m from the centre, random heading, within 10 mm of the leader's plane;
# trial i = seed i).
# The authors' simulator: cylinder 6 m across and 2 m deep, 500 s per trial, each robot on its
# own perception clock of 0.5 s +- 10 %. The leader holds 0.25 m (the authors' simulator; its robots
# start at the surface and the leader dives there: --profile reference does the same).
name: 5_1_outside_zones
section: "5.1"
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}
duration_s: 500
seed: 1
perception: {mode: rendered, period_s: 0.5, jitter_frac: 0.1, random_phase: true}
leaders:
  - name: leader
    start: {position_m: [0.6, -1.3, 0.25], yaw_deg: 0}
    controller: {type: leader, motion: circle, turn: right, depth_m: 0.25}
followers:
  - name: outside
    start: {random: true, ring_min_m: 0.5, ring_max_m: 2.5, depth_min_m: 0.24, depth_max_m: 0.26}
    controller:
      type: follower
      law: zones
      slot: {alpha_deg: -90, lateral_m: 0.20}
      zones: {follow_law: constant, follow_constant_hz: 1.2,   # the authors' simulator: gain 0.4
              dead: back_up}                            # and both pectorals 0.1 when too close
      approach: {caudal_hz: 2.4}                              # and 0.8 in approach
