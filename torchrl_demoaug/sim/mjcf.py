"""Compose a task's MuJoCo model from the short MJCF files in ``mjcf/``.

The scene (table, lights, cameras), the robot and one cube plus one goal
marker per object are separate files; they are attached together with
``MjSpec.attach`` so that nothing is copied between them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

MJCF_DIR = Path(__file__).resolve().parents[2] / "mjcf"
ROBOT_PREFIX = "panda/"


@dataclass(frozen=True)
class ObjectSpec:
    """A block of a task: its name (prefix of its MuJoCo elements), mass and colour."""

    name: str
    mass: float
    rgba: tuple[float, float, float, float]


def _load(file_name: str) -> mujoco.MjSpec:
    path = MJCF_DIR / file_name
    if not path.is_file():
        raise FileNotFoundError(f"MJCF file {path} is missing: is the package installed from a full checkout?")
    return mujoco.MjSpec.from_file(str(path))


def build_model(objects: tuple[ObjectSpec, ...], targets: tuple[ObjectSpec, ...]) -> mujoco.MjModel:
    """Scene + Panda + a cube for each object and a goal marker for each target.

    Element names: ``panda/<name>`` for the robot, ``<object>/joint`` and
    ``<object>/geom`` for a cube, ``<target>_target/marker`` for a goal.
    """
    scene = _load("scene.xml")
    scene.attach(_load("panda.xml"), prefix=ROBOT_PREFIX, frame=scene.frame("robot_base"))
    for obj in objects:
        cube = _load("cube.xml")
        cube.geom("geom").mass = obj.mass
        cube.geom("geom").rgba = obj.rgba
        scene.attach(cube, prefix=f"{obj.name}/", frame=scene.worldbody.add_frame())
    for target in targets:
        marker = _load("goal_marker.xml")
        marker.geom("geom").rgba = (*target.rgba[:3], 0.3)
        scene.attach(marker, prefix=f"{target.name}_target/", frame=scene.worldbody.add_frame())
    return scene.compile()
