"""Pose estimation from depth points: a body's points registered to its known surface model.

Pure numpy / scipy (no pybullet): the simulated RGB-D camera (:mod:`seqspa.sim.depth_camera`) is one
producer of the points, a real camera's segmented point cloud would be another.
"""

from __future__ import annotations

from seqspa.perception.depth_pose import PoseEstimate, PoseEstimatorSettings, PoseTracker
from seqspa.perception.icp import IcpFit, IcpSettings, register
from seqspa.perception.surface_model import SurfaceModel, yaw_error

__all__ = [
    "IcpFit",
    "IcpSettings",
    "PoseEstimate",
    "PoseEstimatorSettings",
    "PoseTracker",
    "SurfaceModel",
    "register",
    "yaw_error",
]
