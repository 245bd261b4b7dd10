"""The model's own geometry on the teleop page: which geoms to draw (sent once) and where they are (every tick).

The page draws what the simulator simulates: every visible geom of the
compiled MjModel (the Panda's capsules and boxes, the table, the blocks, the
goal markers) as the primitive MuJoCo makes of it, placed where the world's
MjData puts it. Nothing about the robot is written into the page.

- Visible: in geom groups 0-2 (what MuJoCo's viewer shows by default) and not
  fully transparent.
- Planes are left out: the sim's floor lies 0.4 m below the table top, which
  the page puts at waist height, so drawn it would float above the room's
  floor the operator stands on.
- A visible mesh, height field or SDF geom has no primitive to draw: such a
  model is refused with the geom's name (``UnsupportedGeomError``).

Colours follow MuJoCo's rule: a geom's rgba wins over its material's unless
it is MuJoCo's default rgba. Poses are rounded to 0.1 mm and 1e-4 in the
quaternion, far below what a headset resolves, so that a scene of the
largest task stays under the message cap (``MAX_MESSAGE_BYTES``).
"""

from __future__ import annotations

import mujoco
import numpy as np

# The page builds one mesh per geom from these; the value is how many entries of geom_size the shape uses
# (MuJoCo's conventions: box half-sizes; sphere radius; capsule / cylinder radius and half-length along z;
# ellipsoid radii).
# Keyed by the plain int: model.geom_type holds numpy ints, which never equal mjtGeom members as dict keys.
SHAPES = {
    int(mujoco.mjtGeom.mjGEOM_BOX): ("box", 3),
    int(mujoco.mjtGeom.mjGEOM_SPHERE): ("sphere", 1),
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): ("capsule", 2),
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): ("cylinder", 2),
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): ("ellipsoid", 3),
}
LEFT_OUT_SHAPES = (int(mujoco.mjtGeom.mjGEOM_PLANE),)
VISIBLE_GROUPS = range(3)
MUJOCO_DEFAULT_RGBA = (0.5, 0.5, 0.5, 1.0)
DECIMALS = 4  # positions to 0.1 mm, quaternions to 1e-4; sizes and colours likewise


class UnsupportedGeomError(ValueError):
    """A visible geom of a shape the page cannot draw."""


def _rounded(values) -> list[float]:
    return np.round(np.asarray(values, dtype=np.float64), DECIMALS).tolist()


def _is_visible(model: mujoco.MjModel, geom: int) -> bool:
    return int(model.geom_group[geom]) in VISIBLE_GROUPS and _rgba(model, geom)[3] > 0


def _rgba(model: mujoco.MjModel, geom: int) -> np.ndarray:
    rgba, material = model.geom_rgba[geom], model.geom_matid[geom]
    if material >= 0 and tuple(rgba) == MUJOCO_DEFAULT_RGBA:
        return model.mat_rgba[material]
    return rgba


def _geom_label(model: mujoco.MjModel, geom: int) -> str:
    name = model.geom(geom).name
    return f"geom {name!r}" if name else f"geom {geom} (unnamed, of body {model.body(model.geom_bodyid[geom]).name!r})"


class PageGeometry:
    """The drawn geoms of ``model``: ``descriptions`` for the hello, ``poses(data)`` for each scene.

    ``descriptions[k]``: ``{"body", "shape", "size", "rgba"}``; ``poses(data)[k]``: the same geom's
    ``[x, y, z, qw, qx, qy, qz]`` in the world frame.
    """

    def __init__(self, model: mujoco.MjModel):
        drawn = []
        for geom in range(model.ngeom):
            geom_type = int(model.geom_type[geom])
            if not _is_visible(model, geom) or geom_type in LEFT_OUT_SHAPES:
                continue
            if geom_type not in SHAPES:
                kind = mujoco.mjtGeom(geom_type).name.removeprefix("mjGEOM_").lower()
                drawable = ", ".join(shape for shape, _ in SHAPES.values())
                raise UnsupportedGeomError(
                    f"{_geom_label(model, geom)} is a {kind}; the teleop page draws only primitive geoms "
                    f"({drawable}): give it a primitive shape or move it to a geom group above 2 to hide it"
                )
            drawn.append(geom)
        self.geom_ids = np.array(drawn, dtype=int)
        self.descriptions = [self._describe(model, geom) for geom in drawn]
        self._quats = np.zeros((len(drawn), 4))

    @staticmethod
    def _describe(model: mujoco.MjModel, geom: int) -> dict:
        shape, size_entries = SHAPES[int(model.geom_type[geom])]
        return {
            "body": model.body(model.geom_bodyid[geom]).name,
            "shape": shape,
            "size": _rounded(model.geom_size[geom][:size_entries]),
            "rgba": _rounded(_rgba(model, geom)),
        }

    def poses(self, data: mujoco.MjData) -> list[list[float]]:
        """Where ``data`` (after its kinematics) puts each drawn geom: ``[x, y, z, qw, qx, qy, qz]``, rounded."""
        for k, geom in enumerate(self.geom_ids):
            mujoco.mju_mat2Quat(self._quats[k], data.geom_xmat[geom])
        return _rounded(np.concatenate([data.geom_xpos[self.geom_ids], self._quats], axis=1))
