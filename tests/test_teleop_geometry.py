"""The teleop page's geometry: the hello lists the model's own geoms, each scene places them where the sim has them."""

import json
import time

import imageio.v3 as iio
import mujoco
import numpy as np
import pytest

from torchrl_demoaug.sim.mjcf import ROBOT_PREFIX
from torchrl_demoaug.teleop import MAX_MESSAGE_BYTES, DemoRecorder, Mapping, TeleopMessage
from torchrl_demoaug.teleop.geometry import PageGeometry, UnsupportedGeomError
from torchrl_demoaug.teleop.headless import HeadlessChromium
from torchrl_demoaug.teleop.recorder import SHOWN_ERROR_CHARACTERS
from torchrl_demoaug.teleop.webxr import WebXRServer, encode

ONE_OF_EACH_SHAPE = """
<mujoco>
  <worldbody>
    <geom name="ground" type="plane" size="1 1 0.1"/>
    <body name="row" pos="0 0 0.1">
      <geom name="box" type="box" size="0.03 0.02 0.01" pos="0 -0.2 0" rgba="1 0 0 1"/>
      <geom name="sphere" type="sphere" size="0.04" pos="0 -0.1 0" rgba="0 1 0 1"/>
      <geom name="capsule" type="capsule" size="0.02 0.03" pos="0 0 0" euler="0.5 0 0" rgba="0 0 1 1"/>
      <geom name="cylinder" type="cylinder" size="0.03 0.02" pos="0 0.1 0" rgba="1 1 0 1"/>
      <geom name="ellipsoid" type="ellipsoid" size="0.04 0.02 0.03" pos="0 0.2 0" rgba="1 0 1 1"/>
      <geom name="hidden" type="box" size="0.5 0.5 0.5" group="3"/>
      <geom name="invisible" type="box" size="0.5 0.5 0.5" rgba="1 1 1 0"/>
    </body>
  </worldbody>
</mujoco>
"""


def stepped_recorder(task: str) -> DemoRecorder:
    """A recorder whose arm has moved and whose gripper has closed, so no pose is the start pose."""
    recorder = DemoRecorder(task, Mapping.for_device("keyboard"), seed=1, device="keyboard")
    for k in range(20):
        move = TeleopMessage(0.0, (0.004 * k, -0.003 * k, -0.004 * k), grip=1.0, buttons=frozenset({"clutch"}))
        recorder.tick([move.to_json()])
    return recorder


def test_the_hello_lists_every_robot_geom_of_the_model_with_its_shape_size_and_colour():
    recorder = DemoRecorder("stack", Mapping.for_device("keyboard"))
    model = recorder.sim.model
    geoms = recorder.hello()["geoms"]
    robot_geoms = [g for g in range(model.ngeom) if model.body(model.geom_bodyid[g]).name.startswith(ROBOT_PREFIX)]
    drawn_robot = [d for d in geoms if d["body"].startswith(ROBOT_PREFIX)]
    assert len(drawn_robot) == len(robot_geoms) == 15  # panda.xml: 12 capsules, the hand and two finger pads
    assert [d["shape"] for d in drawn_robot] == ["capsule"] * 12 + ["box"] * 3
    for description, geom in zip(drawn_robot, robot_geoms):
        assert description["body"] == model.body(model.geom_bodyid[geom]).name
        entries = 2 if description["shape"] == "capsule" else 3
        assert description["size"] == pytest.approx(model.geom_size[geom][:entries], abs=1e-4)
        assert description["rgba"] == pytest.approx(model.geom_rgba[geom], abs=1e-4)
    by_body = {d["body"]: d for d in geoms}
    assert by_body["world"]["rgba"] == [0.55, 0.5, 0.45, 1.0]  # the table's colour comes from its material
    assert by_body["object1_target/marker"]["rgba"][3] == pytest.approx(0.3)  # goal markers drawn see-through
    assert [d["body"] for d in geoms].count("world") == 1  # the table; the floor plane is left out
    assert len(geoms) == len(robot_geoms) + 1 + 2 + 2  # robot, table, two cubes, two goal markers


def test_the_hello_maps_every_primitive_shape_and_leaves_out_planes_and_hidden_geoms():
    geometry = PageGeometry(mujoco.MjModel.from_xml_string(ONE_OF_EACH_SHAPE))
    assert [(d["shape"], d["size"]) for d in geometry.descriptions] == [
        ("box", [0.03, 0.02, 0.01]),
        ("sphere", [0.04]),
        ("capsule", [0.02, 0.03]),
        ("cylinder", [0.03, 0.02]),
        ("ellipsoid", [0.04, 0.02, 0.03]),
    ]


@pytest.mark.parametrize(
    "asset, geom, kind",
    [
        ('<mesh name="tetra" vertex="0 0 0  0.1 0 0  0 0.1 0  0 0 0.1"/>', 'type="mesh" mesh="tetra"', "mesh"),
        ('<hfield name="ground" nrow="2" ncol="2" size="1 1 0.1 0.1"/>', 'type="hfield" hfield="ground"', "hfield"),
    ],
)
def test_a_visible_geom_without_a_primitive_is_refused_by_name_and_a_hidden_one_is_skipped(asset, geom, kind):
    xml = f'<mujoco><asset>{asset}</asset><worldbody><geom name="odd" {geom} GROUP/></worldbody></mujoco>'
    with pytest.raises(UnsupportedGeomError, match=rf"geom 'odd' is a {kind}; the teleop page draws only primitive"):
        PageGeometry(mujoco.MjModel.from_xml_string(xml.replace("GROUP", "")))
    assert PageGeometry(mujoco.MjModel.from_xml_string(xml.replace("GROUP", 'group="3"'))).descriptions == []


@pytest.mark.parametrize("task", ["pick_and_place", "stack"])
def test_a_scene_places_every_geom_where_the_stepped_sim_has_it(task):
    recorder = stepped_recorder(task)
    data = recorder.sim.worlds.datas[0]
    ids = recorder.geometry.geom_ids
    poses = np.array(recorder.scene()["geoms"])
    assert poses.shape == (len(recorder.hello()["geoms"]), 7)
    start = DemoRecorder(task, Mapping.for_device("keyboard"), seed=1).scene()["geoms"]
    assert np.abs(poses - np.array(start)).max() > 0.05, "the arm should have moved"
    np.testing.assert_allclose(poses[:, :3], data.geom_xpos[ids], atol=0.6e-4)
    for pose, geom in zip(poses, ids):
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, pose[3:] / np.linalg.norm(pose[3:]))
        np.testing.assert_allclose(rotation, data.geom_xmat[geom], atol=5e-4)


def test_a_scene_of_the_largest_task_stays_under_the_message_cap_even_at_its_longest():
    recorder = stepped_recorder("stack")
    junk = json.dumps({"t": 0, **{f"key{k}": 0 for k in range(150)}})  # a bad_field error naming 150 keys
    recorder.tick(["{broken", b"\x00", "x" * (MAX_MESSAGE_BYTES + 1), '{"t": NaN}', junk])
    scene = recorder.scene()
    assert len(recorder.stats.last_error) > SHOWN_ERROR_CHARACTERS
    assert len(encode(scene).encode()) <= MAX_MESSAGE_BYTES
    # The longest it can get: every rounded number 7 characters, every counter ten digits, both segments marked.
    longest = -1.2345
    scene.update(
        geoms=[[longest] * 7 for _ in scene["geoms"]],
        ee=[longest] * 3,
        target=[longest] * 3,
        width=longest,
        tick=10**9,
        waypoints=10**9,
        segments={"switch": 10**9, "z_start": 10**9},
        next_segment="z_start",
    )
    scene["messages"].update(
        accepted=10**9,
        rejected=dict.fromkeys(["not_json", "bad_field", "non_finite", "oversized", "binary"], 10**9),
        last_error="\\" * SHOWN_ERROR_CHARACTERS,  # JSON writes each backslash as two characters
    )
    assert len(encode(scene).encode()) <= MAX_MESSAGE_BYTES


def test_the_page_draws_each_primitive_shape_without_errors(tmp_path):
    """Box, sphere, capsule, cylinder and ellipsoid meshes, in a row across the table; each colour must show."""
    model = mujoco.MjModel.from_xml_string(ONE_OF_EACH_SHAPE.replace('pos="0 0 0.1"', 'pos="-0.1 0 0.05"'))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    geometry = PageGeometry(model)
    server = WebXRServer({"type": "hello", "task": "shapes", "geoms": geometry.descriptions}, port=0).start()
    scene = {"type": "scene", "geoms": geometry.poses(data), "target": [0.0, 0.0, 0.3], "messages": {"rejected": {}}}
    try:
        with HeadlessChromium(server.url, width=960, height=600) as page:
            page.wait_for("window.teleopStatus && teleopStatus.connected && teleopStatus.hello")
            deadline = time.monotonic() + 20
            while not page.evaluate("teleopStatus.geomsDrawn") and time.monotonic() < deadline:
                server.publish(scene)
                time.sleep(0.1)
            assert page.evaluate("({drawn: teleopStatus.geomsDrawn, error: teleopStatus.error})") == {
                "drawn": 5,
                "error": "",
            }
            screenshot = page.screenshot()
            (tmp_path / "shapes.png").write_bytes(screenshot)
    finally:
        server.close()
    pixels = iio.imread(screenshot)[..., :3].astype(float) / 255.0
    lit = pixels.max(-1) > 0.35
    for rgb in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1]):
        off = np.array(rgb) == 0
        # A shaded surface of this colour: its off channels dark, its on channels equal and lit.
        matches = lit & (pixels[..., off].max(-1) < 0.05) & (np.ptp(pixels[..., ~off], axis=-1) < 0.03)
        assert matches.sum() > 300, f"colour {rgb} hardly on the page: {matches.sum()} pixels ({tmp_path})"
