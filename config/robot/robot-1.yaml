# /etc/shoal/robot-1.yaml: robot 1's loop on board, read by shoal-robot (the unit
# shoal-robot@1.service). Relative paths are taken from this file's folder.
robot: 1                     # the robot's id in the scenario; the unit's instance must agree
# What the robot's programs load: its model, its slot in the formation, its controller.
scenario: /usr/share/shoal/config/scenarios/4_1_side_by_side.yaml
# The main bus. In the loop with a simulator on another host, both use the same group and port,
# with ttl=1 so that the datagrams cross the one network hop between them.
lcm_url: udpm://239.255.76.67:7668?ttl=1
robot_bus: per-robot         # per-robot (each robot's own buses) or shared (one bus for all)
# A follower's cameras (a leader needs none). Without this section a follower's shoal-vision
# takes the images on its camera bus as they come: from a simulator in the loop.
camera:
  left: /dev/video0          # a V4L2 device or index, an image sequence (left_%04d.png), a video
  right: /dev/video0         # the same device for both: the multi-camera adapter switches them
  switch: /usr/local/bin/bluebot-camera-switch   # run as `CMD left` / `CMD right` before a capture
  # period_s: 0.2            # between captures (default: the scenario's perception period)
