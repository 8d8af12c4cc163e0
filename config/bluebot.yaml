# The Bluebot robot model. Every number cites its source. "facts" = shared BLUEBOT.md facts sheet,
# which gathers the paper (Berlinger et al., 3D formations from fisheye LED vision) and the
# authors' public simulator and robot code. SI units; robot frame x forward, y right, z down,
# origin at LED1 (the upper rear LED, the robot's reference point).
body:
  body_length_m: 0.130          # facts: BL = 130 mm
  hull_length_m: 0.150          # facts: hull for drag, length includes the caudal fin
  hull_width_m: 0.050           # facts
  hull_height_m: 0.080          # facts
  hull_center_m: [0.050, 0.0, 0.040]  # shoal's choice: LED1 at the hull's upper rear (facts give no offset)
  effective_mass_kg: 0.5        # facts: 0.25 kg dry, doubled for added mass
  yaw_inertia_kgm2: 7.25e-4     # facts: m/5 * (l^2 + h^2)/4
  net_buoyancy_n: 0.001         # facts: +1 mN in the paper's simulator (+10 mN in the original)

drag:                           # facts: F = 1/2 rho Cd A v|v| per robot axis
  water_density_kgm3: 998.0     # facts
  surge_area_m2: 3.14e-3        # facts: pi/4 * h * w
  surge_cd_forward: 0.5         # facts
  surge_cd_backward: 1.0        # facts
  sway_area_m2: 1.09e-2         # facts: pi/4 * l * h + 1.5e-3
  sway_cd: 2.1                  # facts: 2.1 * (1 + 4 |vx| / 0.16)
  sway_cd_speed_gain: 4.0       # facts
  heave_area_m2: 5.89e-3        # facts: pi/4 * l * w
  heave_cd: 10.0                # facts: the paper's simulator (0.7 in the original)
  yaw_area_m2: 1.09e-2          # facts: same area as sway
  yaw_cd: 1.0                   # facts: 1.0 * (1 + 9 |vx| / 0.16)
  yaw_cd_speed_gain: 9.0        # facts
  yaw_lever_m: 0.025            # facts: the yaw torque uses the speed (l/6) * yaw rate, l = 0.150
  reference_speed_mps: 0.16     # facts: the 0.16 in the speed-dependent coefficients

fins:
  # Force is linear in flapping frequency: F = max_force_n * hz / full_scale_hz (facts: the
  # authors' simulator's gain in [0, 1] stands for frequency). Commands above max_hz are
  # clamped. min_hz is the lowest frequency the hardware flaps reliably; the paper's simulator
  # uses gains (0.1 = 0.3 Hz caudal) below it, so commands below min_hz are allowed.
  caudal:         {max_force_n: 0.020, full_scale_hz: 3.0, max_hz: 3.0, min_hz: 1.4}    # facts
  pectoral_left:  {max_force_n: 0.006, full_scale_hz: 10.0, max_hz: 10.0, min_hz: 2.5}  # facts
  pectoral_right: {max_force_n: 0.006, full_scale_hz: 10.0, max_hz: 10.0, min_hz: 2.5}  # facts
  dorsal:         {max_force_n: 0.020, full_scale_hz: 6.0, max_hz: 6.0, min_hz: 0.0}    # facts: 6 Hz on/off
  pectoral_angle_deg: 30.0      # facts: angled 30 degrees forward of lateral
  pectoral_lever_arm_m: 0.055   # facts

leds:                           # facts: LED2 86 mm below LED1, LED3 86 mm ahead of LED1
  led1_m: [0.0, 0.0, 0.0]
  led2_m: [0.0, 0.0, 0.086]
  led3_m: [0.086, 0.0, 0.0]

cameras:
  left_azimuth_deg: -80.0       # facts: optical axes at -80 / +80 degrees azimuth
  right_azimuth_deg: 80.0
  left_position_m: [0.0, 0.0, 0.0]   # shoal's choice: cameras at LED1 (facts give no offset)
  right_position_m: [0.0, 0.0, 0.0]
  width_px: 256                 # facts: 256 x 192 grayscale
  height_px: 192
  fov_deg: 190.0                # facts: about 190 degrees each
  perception_period_s: 0.2      # facts: 5 Hz on the robots
  ocam:                         # facts: OCamCalib at 2592 x 1944 (scaled by 10.125 to 256 x 192)
    calib_width_px: 2592
    calib_height_px: 1944
    center_row_px: 989.066
    center_col_px: 1240.888
    c: 1.000095
    d: 1.3488e-4
    e: -2.7664e-5
    poly: [-550.6325, 0.0, 4.1997e-4, -3.65763e-8, 2.906e-10]
