"""The robot model's parameters shoal-fit can fit, by their override paths (`--set` syntax).

DEFAULT_PARAMETERS is the issue's default set: every fin's force, the surge (forward), sway,
heave and yaw drag coefficients and the net buoyancy. FITTABLE adds what a lab may ask for
with --fit; mass and yaw inertia are among them but are never fitted by default: with positions
alone, scaling mass, forces and drag together leaves every trajectory unchanged.
"""

FINS = ('caudal', 'pectoral_left', 'pectoral_right', 'dorsal')

DEFAULT_PARAMETERS = (
    'robot.fins.caudal.max_force_n',
    'robot.fins.pectoral_left.max_force_n',
    'robot.fins.pectoral_right.max_force_n',
    'robot.fins.dorsal.max_force_n',
    'robot.drag.surge_cd_forward',
    'robot.drag.sway_cd',
    'robot.drag.heave_cd',
    'robot.drag.yaw_cd',
    'robot.body.net_buoyancy_n',
)

# The scale of the physics: fitting any of these with forces and drag leaves a degeneracy.
MASS_PARAMETERS = ('robot.body.effective_mass_kg', 'robot.body.yaw_inertia_kgm2')

FITTABLE = DEFAULT_PARAMETERS + MASS_PARAMETERS + (
    'robot.drag.surge_cd_backward',
    'robot.drag.sway_cd_speed_gain',
    'robot.drag.yaw_cd_speed_gain',
    'robot.fins.pectoral_angle_deg',
    'robot.fins.pectoral_lever_arm_m',
)
