# Calibration manoeuvres for shoal-fit: one robot running an open-loop script a lab can run on its
# own robot (every command within the hardware's range: caudal 1.5-3 Hz, above its 1.4 Hz
# minimum; pectorals 2.5-10 Hz; dorsal on/off at 6 Hz), recorded with an overhead camera and the
# robot's own depth sensor, then fitted (README, shoal-fit). 595 s.
#
# Each block excites its own parameters (the robot model's, config/bluebot.yaml):
#   dives and rises      dorsal force, heave drag, net buoyancy (the depth hold's dorsal
#                        pulses in every later block add to them)
#   straight runs        caudal force and forward surge drag: three frequencies, with coasts
#   brakes               both pectorals: they push 30 degrees aft of sideways (pectoral_angle),
#                        so together they push straight back: the pectorals' sum, backward drag
#   spot turns           each pectoral alone: yaw torque (yaw drag), a sideways push (sway drag)
#                        and a backward one; four frequencies per side, so each fin's force is
#                        seen at several speeds of the speed-dependent sway and yaw drag
#   circling arcs        caudal and one pectoral: the turn at swimming speed, where the sway and
#                        yaw drag are several times their values at rest
# Mass and yaw inertia are taken as measured: positions alone cannot tell them from the forces.
#
# Room: the script is open loop and a lab's robot may differ from the model by 10-40 % in every
# force and drag coefficient, so no manoeuvre can count on where the robot has got to. The
# dives come first because a robot with its caudal and pectorals off does not move sideways; the
# straight runs come next, while the heading is still the start's, along the tank's diameter;
# the spot turns keep the robot on small circles; the circling arcs are short and braked, since
# the turning circle's radius spans 0.3-2 m over that range and a full circle would not fit.
# Over 300 such perturbed models (shoal.fit.synthetic, seeds 0-299) LED1 stays within 2.65 m
# of the centre once the straight runs have taken it from its start (from 310 s on; the hull
# 0.4 m from the wall; 2.25 m for 95 % of them), and between 0.65 and 1.7 m deep once down.
#
# Times are from the first depth reading (on the robot the controller starts the script there).
# The leader's depth hold is the only closed loop: on (depth_m 1.0) outside the dives, and at
# the start, to take the robot from the surface to 1 m. In the dives it is taken out of the
# loop by targets it never reaches: depth_m 2.4 (the floor) keeps the dorsal on, depth_m 0 (the
# surface) keeps it off.
name: calibration
robot_model: ../bluebot.yaml
# The paper's large tank (6.4 m across, 2.4 m deep).
tank: {type: cylinder, diameter_m: 6.4, depth_m: 2.4}
duration_s: 595
seed: 1
# The leader uses no vision; its controller cycles on each depth reading, here at 10 Hz, and the
# ground truth comes at the same rate (shoal.fit.synthetic samples the tracks from it).
perception: {mode: analytic, period_s: 0.1}
leaders:
  - name: calibration
    # At rest on the surface, LED1 0.4 m in from the wall, heading across the tank along its
    # diameter: where a lab puts the robot in the water.
    start: {position_m: [-2.8, 0.0, 0.0], yaw_deg: 0}
    controller:
      type: leader
      caudal_hz: 0
      depth_m: 1.0
      dorsal_hz: 6.0
      script:
        # --- Dives and rises, 0-287 s: dorsal force, heave drag, net buoyancy. From the surface
        # the depth hold takes the robot down to 1 m (a 40 s dive); then dives of 2-8 s (the
        # short ones are mostly the speed-up, whose length scale is mass / heave drag), each
        # followed by a rise on the buoyancy alone, and twice a 15 s hold to bring the robot
        # back toward 1 m. The descent fixes dorsal force over heave drag far better than
        # either, which only the speed-ups and slow-downs scale: the two come out about 0.94
        # correlated, each to about 1 % (shoal.fit.synthetic --identifiability).
        - {at_s: 50, depth_m: 2.4}    # dorsal on
        - {at_s: 54, depth_m: 0}      # dorsal off: rise
        - {at_s: 79, depth_m: 2.4}
        - {at_s: 87, depth_m: 0}
        - {at_s: 127, depth_m: 1.0}   # hold
        - {at_s: 142, depth_m: 2.4}
        - {at_s: 144, depth_m: 0}
        - {at_s: 159, depth_m: 2.4}
        - {at_s: 163, depth_m: 0}
        - {at_s: 188, depth_m: 2.4}
        - {at_s: 196, depth_m: 0}
        - {at_s: 236, depth_m: 1.0}   # hold
        - {at_s: 251, depth_m: 2.4}
        - {at_s: 257, depth_m: 0}
        # --- Straight runs, 287-317 s: caudal force and forward surge drag. Three frequencies,
        # each from a coast (the speed-up gives force / mass, the coast-down drag / mass, the
        # speed the force over the drag); short, because a fast robot covers 1.6 times the
        # model's distance. Then a brake on both pectorals: their sum and the backward drag.
        - {at_s: 287, depth_m: 1.0, caudal_hz: 1.5}
        - {at_s: 292, caudal_hz: 0}   # coast
        - {at_s: 295, caudal_hz: 2.25}
        - {at_s: 298, caudal_hz: 0}   # coast
        - {at_s: 301, caudal_hz: 3.0}
        - {at_s: 304, caudal_hz: 0}   # coast down
        - {at_s: 309, pectoral_left_hz: 10, pectoral_right_hz: 10}   # brake, then backward
        - {at_s: 315, pectoral_left_hz: 0, pectoral_right_hz: 0}
        # --- Turns on the spot with the left pectoral, 317-440 s (a right turn): its force,
        # yaw drag, sway drag, backward drag; 30 s at each frequency, then a 3 s coast.
        - {at_s: 317, pectoral_left_hz: 10}
        - {at_s: 347, pectoral_left_hz: 5}
        - {at_s: 377, pectoral_left_hz: 2.5}
        - {at_s: 407, pectoral_left_hz: 7.5}
        - {at_s: 437, pectoral_left_hz: 0}
        # --- Circling right, 440-456 s: caudal 1.5 Hz and the left pectoral at 10 Hz (radius
        # about 0.8 m for the model), then a brake on both pectorals.
        - {at_s: 440, caudal_hz: 1.5, pectoral_left_hz: 10}
        - {at_s: 448, caudal_hz: 0, pectoral_left_hz: 10, pectoral_right_hz: 10}
        - {at_s: 454, pectoral_left_hz: 0, pectoral_right_hz: 0}
        # --- Turns on the spot with the right pectoral, 456-579 s (a left turn).
        - {at_s: 456, pectoral_right_hz: 10}
        - {at_s: 486, pectoral_right_hz: 5}
        - {at_s: 516, pectoral_right_hz: 2.5}
        - {at_s: 546, pectoral_right_hz: 7.5}
        - {at_s: 576, pectoral_right_hz: 0}
        # --- Circling left, 579-595 s, then a brake.
        - {at_s: 579, caudal_hz: 1.5, pectoral_right_hz: 10}
        - {at_s: 587, caudal_hz: 0, pectoral_left_hz: 10, pectoral_right_hz: 10}
        - {at_s: 593, pectoral_left_hz: 0, pectoral_right_hz: 0}
