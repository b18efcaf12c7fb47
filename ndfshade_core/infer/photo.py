"""The geometry of a photographed sphere: a circle (centre, radius in pixels) in the target stands
for a unit sphere seen from far away, so each pixel inside it has the normal of the sphere point
below it and the view straight at the camera (orthographic: the photo's camera is distant, as a
long lens makes it). Lights are the scene's directional lights, their directions in that view's
frame: x right, y up, z towards the camera (the default camera's world frame).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..material import Material
from ..mesh.frame import axis_tangents, bitangents
from ..render.reference import SurfacePoints
from ..scene import Scene

RIM = 0.995
"""Pixels beyond this fraction of the radius are left out: their normals graze, the circle's fit
to the photo is least sure there, and the rim's pixels are part background."""


def sphere_points(
    scene: Scene, material: Material, circle: tuple[float, float, float], shape: tuple[int, int]
) -> tuple[np.ndarray, SurfacePoints]:
    """The pixels inside the circle (H×W bool) and their points, row-major; errors name the field."""
    cx, cy, radius = circle
    if not radius > 0:
        raise InputError("the circle's radius must be positive", "sphere")
    if any(light.type != "directional" for light in scene.lights):
        raise InputError("a photographed sphere takes directional lights only", "scene.lights")
    height, width = shape
    rows, columns = np.mgrid[0:height, 0:width]
    x = (columns + 0.5 - cx) / radius
    y = (cy - (rows + 0.5)) / radius
    inside = x * x + y * y < RIM * RIM
    if not np.any(inside):
        raise InputError("the circle covers no pixel of the image", "sphere")
    n = np.stack([x[inside], y[inside], np.sqrt(1.0 - x[inside] ** 2 - y[inside] ** 2)], axis=-1)
    t = axis_tangents(n, np.asarray(material.tangent_axis, dtype=np.float64))
    v = np.broadcast_to(np.array([0.0, 0.0, 1.0]), n.shape)
    lights = [
        (np.broadcast_to(np.asarray(light.vector) / np.linalg.norm(light.vector), n.shape), light.radiance)
        for light in scene.lights
    ]
    return inside, SurfacePoints(n, t, bitangents(n, t), v, np.asarray(material.kd, dtype=np.float64), lights)
