"""Headless pictures of the robot (pybullet's CPU TinyRenderer) for demos and reports."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.robot import Robot
from seqspa.sim.pybullet_utils import connect_direct, import_pybullet, pose_robot, silenced_output


def _float_list(values: ArrayLike) -> list[float]:
    """The numbers of a flat array-like as a list of Python floats (what pybullet takes)."""
    return [float(v) for v in np.asarray(values, dtype=np.float64).reshape(-1)]


def render_robot(
    robot: Robot,
    q: ArrayLike,
    boxes: Sequence[tuple[ArrayLike, ArrayLike, tuple[float, float, float, float]]] = (),
    size: tuple[int, int] = (800, 600),
    eye: ArrayLike = (1.3, -1.1, 0.9),
    target: ArrayLike = (0.25, 0.0, 0.2),
) -> NDArray[np.uint8]:
    """An RGB image (height, width, 3) of the robot at q (6,), rad, with optional boxes.

    Args:
        boxes: (centre (3,) m, half extents (3,) m, rgba) of axis-aligned boxes to draw.
        size: (width, height) in pixels.
        eye, target: camera position and look-at point, m, world frame.
    """
    pybullet = import_pybullet()
    client = connect_direct()
    try:
        with silenced_output():
            body = pybullet.loadURDF(str(robot.urdf_path), useFixedBase=True, physicsClientId=client)
        pose_robot(body, client, robot, np.asarray(q, dtype=float))
        for center, half, rgba in boxes:
            shape = pybullet.createVisualShape(
                pybullet.GEOM_BOX, halfExtents=_float_list(half), rgbaColor=list(rgba), physicsClientId=client
            )
            pybullet.createMultiBody(0, -1, shape, _float_list(center), physicsClientId=client)
        floor = pybullet.createVisualShape(
            pybullet.GEOM_BOX,
            halfExtents=[1.2, 1.2, 0.005],
            rgbaColor=[0.85, 0.85, 0.8, 1],
            physicsClientId=client,
        )
        pybullet.createMultiBody(0, -1, floor, [0, 0, -0.006], physicsClientId=client)
        return render_view(client, size, eye, target)
    finally:
        pybullet.disconnect(client)


def render_view(
    client: int,
    size: tuple[int, int] = (800, 600),
    eye: ArrayLike = (1.3, -1.1, 0.9),
    target: ArrayLike = (0.25, 0.0, 0.2),
) -> NDArray[np.uint8]:
    """An RGB image (height, width, 3) of pybullet client ``client`` seen from ``eye`` (m) towards
    ``target`` (m), 45 deg vertical field of view, CPU TinyRenderer (headless)."""
    pybullet = import_pybullet()
    width, height = size
    view = pybullet.computeViewMatrix(
        _float_list(eye), _float_list(target), [0, 0, 1], physicsClientId=client
    )
    projection = pybullet.computeProjectionMatrixFOV(45, width / height, 0.05, 6.0, physicsClientId=client)
    _, _, rgba, _, _ = pybullet.getCameraImage(
        width, height, view, projection, renderer=pybullet.ER_TINY_RENDERER, physicsClientId=client
    )
    return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]


def save_png(image: NDArray[np.uint8], path: str | Path, title: str = "") -> Path:
    """Write an RGB image as PNG (with an optional title) using matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as error:
        raise ImportError("saving pictures needs matplotlib: pip install 'seqspa[bench]'") from error
    path = Path(path)
    figure = plt.figure(figsize=(image.shape[1] / 100, image.shape[0] / 100), dpi=100)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.imshow(image)
    axes.set_axis_off()
    if title:
        axes.text(10, 25, title, fontsize=10, family="monospace", va="top")
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path
