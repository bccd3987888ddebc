"""Ray-cast simulator of a LiDAR rig driving through randomised traffic scenes, with ground truth.

``Simulator(config, SceneConfig(density=0.5), seed=0).frames(n)`` yields :class:`SimFrame` s:
one :class:`SensorScan` per sensor (points in its own frame, per-point class and instance) and
the 3D boxes. ``volmap simulate`` (:mod:`volmap_ros.cli.simulate`) records them as an MCAP bag.
"""

from volmap_ros.sim.frames import BOX_DTYPE, GT_DTYPE, POINT_DTYPE, SensorScan, SimFrame
from volmap_ros.sim.lidar import LidarModel
from volmap_ros.sim.scene import SceneConfig, SceneConfigError
from volmap_ros.sim.sequence import Simulator

__all__ = ['BOX_DTYPE', 'GT_DTYPE', 'LidarModel', 'POINT_DTYPE', 'SceneConfig',
           'SceneConfigError', 'SensorScan', 'SimFrame', 'Simulator']
