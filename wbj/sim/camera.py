"""A side-view camera that follows the walking robot, and the projection of world points into
its image (for the walk's figure and animation)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from wbj.sim._pybullet import pybullet as pb
from wbj.sim.world import World

__all__ = ["CameraImage", "project", "side_view"]

SIDE_DISTANCE = 0.60  # [m] camera to the robot, across its path (from its right, -y)
SIDE_HEIGHT = 0.30  # [m] camera above the body's target point: the ground polygon shows
SIDE_LEAD = 0.05  # [m] the camera sits this far ahead of the body
FOV = 40.0  # [deg] vertical field of view


class CameraImage(NamedTuple):
    """A rendered image and the camera that took it."""

    image: np.ndarray  # (H, W, 3) uint8
    view: np.ndarray  # (4, 4) world-to-camera (OpenGL convention)
    projection: np.ndarray  # (4, 4) camera-to-clip


_HIGHLIGHT_RGBA = (0.9, 0.1, 0.1, 1.0)  # the swing leg, as in World.render


def _leg_links(world: World, leg: str) -> list[int]:
    """PyBullet link indices of ``leg``'s three links (the child link of joint j is link j)."""
    cid, robot = world.client, world.robot
    return [
        j
        for j in range(pb.getNumJoints(robot, physicsClientId=cid))
        if pb.getJointInfo(robot, j, physicsClientId=cid)[1].decode().startswith(f"{leg}_")
    ]


def side_view(
    world: World,
    width: int = 480,
    height: int = 360,
    elevation: float = SIDE_HEIGHT,
    distance: float = SIDE_DISTANCE,
    highlight_leg: str | None = None,
) -> CameraImage:
    """Render ``world`` from the robot's right side (TinyRenderer), looking at the body, the
    camera ``distance`` [m] to its right and ``elevation`` [m] above the target point;
    ``highlight_leg`` (e.g. the swing leg) is drawn red."""
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    cid = world.client
    restore = []
    if highlight_leg is not None:
        links = set(_leg_links(world, highlight_leg))
        for shape in pb.getVisualShapeData(world.robot, physicsClientId=cid):
            if shape[1] in links:
                restore.append((shape[1], tuple(shape[7])))
        for link in links:
            pb.changeVisualShape(world.robot, link, rgbaColor=_HIGHLIGHT_RGBA, physicsClientId=cid)
    body = np.array(pb.getBasePositionAndOrientation(world.robot, physicsClientId=cid)[0])
    target = np.array([body[0] + 0.02, body[1], 0.6 * body[2]])
    eye = target + np.array([SIDE_LEAD, -distance, elevation])
    view = pb.computeViewMatrix(eye.tolist(), target.tolist(), [0, 0, 1], physicsClientId=cid)
    proj = pb.computeProjectionMatrixFOV(
        fov=FOV, aspect=width / height, nearVal=0.02, farVal=5.0, physicsClientId=cid
    )
    img = pb.getCameraImage(
        width,
        height,
        view,
        proj,
        renderer=pb.ER_TINY_RENDERER,
        lightDirection=[0.4, -1.0, 1.2],
        shadow=1,
        physicsClientId=cid,
    )
    for link, colour in restore:
        pb.changeVisualShape(world.robot, link, rgbaColor=colour, physicsClientId=cid)
    rgba = np.asarray(img[2], dtype=np.uint8).reshape(height, width, 4)
    v = np.array(view, dtype=float).reshape(4, 4).T  # PyBullet gives column-major
    p = np.array(proj, dtype=float).reshape(4, 4).T
    return CameraImage(np.ascontiguousarray(rgba[:, :, :3]), v, p)


def project(points: np.ndarray, camera: CameraImage) -> np.ndarray:
    """(N, 2) pixel coordinates (x right, y down) of world points (N, 3) [m] in ``camera``'s
    image; points behind the camera come out NaN."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    homo = np.c_[pts, np.ones(len(pts))]
    clip = homo @ (camera.projection @ camera.view).T
    h, w = camera.image.shape[:2]
    with np.errstate(divide="ignore", invalid="ignore"):
        ndc = clip[:, :3] / clip[:, 3:4]
    px = np.c_[(ndc[:, 0] + 1) / 2 * w, (1 - ndc[:, 1]) / 2 * h]
    px[clip[:, 3] <= 0] = np.nan
    return px
