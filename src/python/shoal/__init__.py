"""shoal: the Python side of the shoal simulator and robot stack.

Importing shoal gives the bus's message types (lcm-gen's, from lcmtypes/: `from shoal import
truth_t`) and nothing heavier; each subpackage is imported on its own and states what it needs:

  shoal.protocol    the bus protocol's channels and ports (from cmake/ShoalProtocol.cmake)
  shoal.node        the robot side of the bus protocol, a controller or vision of one's own (lcm)
  shoal.sweep       shoal-sweep: studies on this machine's cores or on Slurm (yaml, matplotlib)
  shoal.view        shoal-view: a run in Rerun's web viewer (lcm, rerun-sdk)
  shoal.validation  the formation metrics that compare shoal with the authors' simulator (numpy)
  shoal.log         an LCM log as numpy arrays (lcm, numpy)
  shoal.sim         the in-process engine (a compiled extension)
  shoal.gym         Gymnasium and PettingZoo environments (gymnasium, pettingzoo)

The build assembles the package in build/python/shoal/ (src/python/CMakeLists.txt): this file
replaces the __init__.py lcm-gen writes there, so the lines below must re-export every message
type as lcm-gen's does, in its order (lcm-gen's own modules use `shoal.X_t` as the class).
"""

from .image_t import image_t
from .depth_t import depth_t
from .fin_cmd_t import fin_cmd_t
from .leader_obs_t import leader_obs_t
from .leader_estimate_t import leader_estimate_t
from .tick_t import tick_t
from .hello_t import hello_t
from .run_info_t import run_info_t
from .robot_truth_t import robot_truth_t
from .truth_t import truth_t
from .led_rays_t import led_rays_t
from .run_summary_t import run_summary_t
from .vision_blob_t import vision_blob_t
from .vision_blobs_t import vision_blobs_t
from .shm_images_t import shm_images_t
