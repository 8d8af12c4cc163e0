# shoal configured as the authors' simulator (FastSim, branch Ko, commit 924230bd: the simulator
# behind the paper's section 5 figures), to check shoal against it: docs/VALIDATION.md compares
# the two, experiment by experiment. Each entry names the reference's rule it reproduces.
# Kept from shoal: Bullet's integration (10 ms steps, forces applied continuously) where the
# reference takes 10 Euler steps per 0.5 s clock and moves one robot at a time (its log rows mix
# robots up to 0.5 s apart), and the tank's wall as a contact where the reference clips
# positions to its radius. Its velocity integration without the rotating frame's term does
# matter (the circle's radius): sim.physics.sideslip reproduces it.
description: the authors' simulator (FastSim) as shoal can run it
robot:
  body:
    # The reference's robots are points at LED1 that turn about it: the body's centre under LED1.
    hull_center_m: [0.0, 0.0, 0.040]
  fins:
    # Its steering gain 0.5 + |bearing| / 155 reaches 1.5 (9 mN), beyond the hardware's 10 Hz.
    pectoral_left: {max_hz: 15.0}
    pectoral_right: {max_hz: 15.0}
perception:
  mode: analytic                  # exact LED directions, no camera model
  period_s: 0.5                   # each robot on its own clock: 0.5 s, sd 10 %, Gaussian
  jitter_frac: 0.1
  jitter: normal
  random_phase: false
  visibility: reference           # seen with p = 1 / (1 + exp(0.005/mm (d - 2000 mm))), a 50 mm
  reference_visibility:           # blind strip behind, 50 mm occluding spheres, no reflections
    range_m: 2.0
    falloff_per_m: 5.0
    blind_width_m: 0.05
    occluder_radius_m: 0.05
sim:
  physics:
    robot_contacts: false         # its robots pass through each other
    sideslip: false               # its velocity turns with the body (no omega x v term): the
                                  # leader circles at 0.97 m (shoal's rigid body: 0.93 m)
vision:
  smoothing_alpha: 0              # no filtering of the distance
  ray_parse: pitch_order          # its LED labelling: by pitch, then LED2's azimuth within 1 deg
leaders:
  "*":
    start:
      position_m: {"2": 0.0}      # every robot starts at the surface
    controller:
      depth_band_m: 0             # dorsal 0.1 below the target depth, off at or beyond it
      dorsal_hz: 0.6
followers:
  "*":
    start: {depth_min_m: 0.0, depth_max_m: 0.010}
    controller:
      slot_distance: 3d           # |slot - self| in 3D picks the zone and the tanh speed
      steering:
        damping_s: 0              # steering on the bearing alone
        straight_deg: 2
        caudal_below_deg: 20
        spot_turn_deg: 155
        pectoral_min_hz: 5.0      # far pectoral gain 0.5 + |b| / 155
        pectoral_max_hz: 15.0
        pectoral_full_deg: 155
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
