# A test profile: every follower's slot wider, the first one's angle changed, a heavier heave drag.
description: wider slots for the overrides test
followers:
  "*":
    controller:
      slot: {lateral_m: 0.35}
  0:
    controller:
      slot: {alpha_deg: 45}
robot:
  drag: {heave_cd: 12.5}
