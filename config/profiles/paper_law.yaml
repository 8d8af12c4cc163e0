# shoal's robot, physics, cameras, vision and scenarios with the paper's follower law: the
# follower controller keys of the `reference` profile (the authors' simulator, FastSim, branch Ko,
# commit 924230bd), its steering gain held to the robot's pectoral range; none of its robot,
# physics, perception or vision keys (its LED labelling by pitch order is its perception, not the
# law). docs/VALIDATION.md column (m): what the law alone does in shoal's world, beside the
# shipped law (c, d) and the authors' simulator as shoal runs it (b).
description: shoal's physics with the paper's follower law
followers:
  "*":
    controller:
      slot_distance: 3d           # |slot - self| in 3D picks the zone and the tanh speed
      steering:
        damping_s: 0              # steering on the bearing alone
        straight_deg: 2
        caudal_below_deg: 20
        spot_turn_deg: 155
        pectoral_min_hz: 5.0      # far pectoral gain 0.5 + |b| / 155
        pectoral_max_hz: 10.0     # the gain's 1.5 at 155 degrees is 15 Hz: held to the robot's
        pectoral_full_deg: 155    # 10 Hz (the reference profile raises the robot's maximum)
        spot_turn: right_keep_other   # target behind: left pectoral 0.5, the right one as it was
        spot_turn_hz: 5.0
      depth:
        pitch_range_deg: [0, 0]   # dorsal 0.1 while the leader is below, off while above
        in_range: hold
        dorsal_hz: 0.6
      zones:
        dead_m: 0.1
        approach_m: 1.0
        dead: back_up             # both pectorals 0.1
        back_up_hz: 1.0
        follow_law: constant      # 0.4 in the follow zone
        follow_constant_hz: 1.2
      approach:
        target: slot              # 0.8 toward the slot itself beyond 1 m
        caudal_hz: 2.4
      tanh: {scale_m: 0.6, caudal_max_hz: 3.0}
      avoid: {radius_m: 0, front_m: 0}   # no rule of shoal's for keeping clear of the leader
      lost:
        hold_s: 1.0e9             # leader unseen: the previous fin commands, for ever
        stale_s: 1.0
        heading_resolve: none     # a heading as it is seen (its vision always has one)
