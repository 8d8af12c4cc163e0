# A held-out manoeuvre for shoal-fit: 40 s of mixed commands, none of them as the calibration
# script (calibration.yaml) gives them, for checking that a fitted model predicts a run it was
# not fitted to. The robot starts at rest on the surface, so the prediction needs only the start
# pose; it swims while the depth hold takes it down to 0.6 m. Run it on the same robot as the
# calibration, after it, the same way (README, shoal-fit).
name: calibration_holdout
robot_model: ../bluebot.yaml
tank: {type: cylinder, diameter_m: 6.4, depth_m: 2.4}
duration_s: 40
seed: 1
perception: {mode: analytic, period_s: 0.1}
leaders:
  - name: calibration
    start: {position_m: [-1.4, -0.4, 0.0], yaw_deg: 10}
    controller:
      type: leader
      caudal_hz: 2.0
      depth_m: 0.6                  # depth hold: the dorsal on until 0.6 m, then as it needs
      dorsal_hz: 6.0
      script:
        - {at_s: 6, pectoral_left_hz: 6}                  # swimming turn to the right
        - {at_s: 12, caudal_hz: 0, pectoral_left_hz: 0, pectoral_right_hz: 8}   # spot turn left
        - {at_s: 20, pectoral_left_hz: 4, pectoral_right_hz: 4}                 # backward
        - {at_s: 25, caudal_hz: 2.5, pectoral_left_hz: 0, pectoral_right_hz: 3} # turn left
        # brake and dive, then rise back to the hold and coast
        - {at_s: 30, caudal_hz: 0, pectoral_left_hz: 5, pectoral_right_hz: 5, depth_m: 2.4}
        - {at_s: 33, depth_m: 0.6}
        - {at_s: 34, pectoral_left_hz: 0, pectoral_right_hz: 0}
