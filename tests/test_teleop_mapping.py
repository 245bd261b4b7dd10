"""The pure functions between the teleop stream and the robot: messages, calibration, clutch, scaling, clipping."""

import json
import sys
import types

import numpy as np
import pytest

from torchrl_demoaug.teleop.keyboard import KeyboardDevice
from torchrl_demoaug.teleop.mapping import (
    CALIBRATIONS,
    Clutch,
    Mapping,
    Workspace,
    calibrate,
    clutch_step,
    gripper_width,
)
from torchrl_demoaug.teleop.messages import MAX_MESSAGE_BYTES, MessageError, MessageStats, TeleopMessage, parse_message
from torchrl_demoaug.teleop.spacemouse import SpaceMouseDevice, SpaceMouseReader

GOOD = {"t": 1.5, "pos": [0.1, 1.0, -0.3], "quat": [0, 0, 0, 1], "grip": 1, "buttons": ["clutch"]}


def test_the_paper_unity_calibration_is_sim_equals_z_minus_x_y():
    # demos/README.md and docs/DEMOS.md: sim = [z_vr, -x_vr, y_vr]
    assert np.allclose(calibrate(CALIBRATIONS["unity"], [1.0, 2.0, 3.0]), [3.0, -1.0, 2.0])


def test_the_webxr_calibration_maps_forward_left_up_to_sim_x_y_z():
    webxr = CALIBRATIONS["webxr"]
    assert np.allclose(calibrate(webxr, [0, 0, -1]), [1, 0, 0])  # forward (-z in WebXR) -> +x, away from the base
    assert np.allclose(calibrate(webxr, [-1, 0, 0]), [0, 1, 0])  # left -> +y
    assert np.allclose(calibrate(webxr, [0, 1, 0]), [0, 0, 1])  # up -> +z
    assert np.isclose(np.linalg.det(webxr), 1.0)  # both frames right-handed: a proper rotation
    assert np.allclose(calibrate(CALIBRATIONS["spacemouse"], [0, 1, 0]), [1, 0, 0])  # puck pushed forward -> +x


def test_a_calibration_that_is_not_orthogonal_is_refused():
    with pytest.raises(ValueError, match="orthogonal"):
        calibrate(np.diag([1.0, 2.0, 1.0]), [0, 0, 0])
    with pytest.raises(ValueError, match="no calibration for device 'joystick'"):
        Mapping.for_device("joystick")


def test_the_clutch_moves_the_target_only_while_held_and_resets_its_origin_on_every_press():
    clutch, target = Clutch(), np.array([0.0, 0.0, 0.2])
    clutch, target = clutch_step(clutch, False, [5.0, 5.0, 5.0], target, scale=1.0)
    assert np.allclose(target, [0, 0, 0.2])  # released: the hand moves, the robot does not
    clutch, target = clutch_step(clutch, True, [1.0, 1.0, 1.0], target, scale=1.0)
    assert clutch.engaged and np.allclose(target, [0, 0, 0.2])  # the press itself never moves the robot
    clutch, target = clutch_step(clutch, True, [1.1, 1.0, 0.95], target, scale=2.0)
    assert np.allclose(target, [0.2, 0.0, 0.1])  # held: displacement since the press, scaled
    clutch, target = clutch_step(clutch, False, [3.0, 3.0, 3.0], target, scale=2.0)
    assert not clutch.engaged and np.allclose(target, [0.2, 0.0, 0.1])
    clutch, target = clutch_step(clutch, True, [-4.0, 0.0, 0.0], target, scale=2.0)  # re-centred hand far away
    assert np.allclose(target, [0.2, 0.0, 0.1])
    clutch, target = clutch_step(clutch, True, [-4.0, 0.05, 0.0], target, scale=2.0)
    assert np.allclose(target, [0.2, 0.1, 0.1])  # relative to the new origin


def test_the_mapping_calibrates_scales_and_clips_to_the_workspace():
    mapping = Mapping.for_device("webxr", scale=0.5, workspace=Workspace((-0.3, -0.3, 0.0), (0.3, 0.3, 0.4)))
    clutch, target = mapping.step(Clutch(), True, [0.0, 1.0, 0.0], [0.0, 0.0, 0.2])
    clutch, target = mapping.step(clutch, True, [0.0, 1.1, -0.2], target)  # 20 cm forward, 10 cm up
    assert np.allclose(target, [0.1, 0.0, 0.25])
    clutch, target = mapping.step(clutch, True, [-2.0, -1.0, -3.0], target)  # far left, down, forward
    assert np.allclose(target, [0.3, 0.3, 0.0])
    assert Mapping.from_dict(mapping.as_dict()).as_dict() == mapping.as_dict()  # as the log stores it
    with pytest.raises(ValueError, match="below high"):
        Workspace((0.0, 0.0, 0.0), (0.1, -0.1, 0.1))
    assert gripper_width(0.0) == pytest.approx(0.08) and gripper_width(1.0) == 0.0


def test_a_well_formed_message_parses_and_round_trips():
    message = parse_message(json.dumps(GOOD))
    assert message == TeleopMessage(1.5, (0.1, 1.0, -0.3), (0.0, 0.0, 0.0, 1.0), 1.0, frozenset({"clutch"}))
    assert parse_message(message.to_json()) == message


@pytest.mark.parametrize(
    ("raw", "reason"),
    [
        ("{not json", "not_json"),
        ("[1, 2]", "bad_field"),
        (json.dumps({**GOOD, "extra": 1}), "bad_field"),
        (json.dumps({k: v for k, v in GOOD.items() if k != "grip"}), "bad_field"),
        (json.dumps({**GOOD, "pos": [0, 1]}), "bad_field"),
        (json.dumps({**GOOD, "pos": [0, "1", 2]}), "bad_field"),
        (json.dumps({**GOOD, "t": True}), "bad_field"),
        (json.dumps({**GOOD, "quat": [0, 0, 0, 2]}), "bad_field"),
        (json.dumps({**GOOD, "grip": 1.5}), "bad_field"),
        (json.dumps({**GOOD, "buttons": ["self_destruct"]}), "bad_field"),
        (json.dumps(GOOD).replace("1.5", "NaN"), "non_finite"),
        (json.dumps(GOOD).replace("1.5", "1e999"), "non_finite"),
        (json.dumps({**GOOD, "pad": "x" * MAX_MESSAGE_BYTES}), "oversized"),
        (b"\x00\x01", "binary"),
    ],
)
def test_malformed_and_oversized_messages_are_rejected_with_a_reason(raw, reason):
    with pytest.raises(MessageError) as error:
        parse_message(raw)
    assert error.value.reason == reason
    stats = MessageStats()
    assert stats.parse(raw) is None and stats.rejected[reason] == 1 and stats.accepted == 0


def test_the_keyboard_device_integrates_key_presses_and_sends_each_button_press_once():
    device = KeyboardDevice(-1, step=0.01, clock=lambda: 2.0)
    assert device.keys_to_messages("x?") == []  # no teleop key, no message
    (message,) = device.keys_to_messages("wwa")
    assert np.allclose(message.pos, [0.02, 0.01, 0.0]) and message.buttons == {"clutch"}
    held, released = device.keys_to_messages(" m")
    assert held.grip == 1.0 and held.buttons == {"clutch", "mark"} and released.buttons == {"clutch"}


def test_the_spacemouse_reader_integrates_deflection_and_maps_its_buttons():
    class State:
        def __init__(self, t, x=0.0, y=0.0, z=0.0, buttons=(0, 0)):
            self.t, self.x, self.y, self.z, self.buttons = t, x, y, z, list(buttons)

    reader = SpaceMouseReader(speed=0.5)
    assert reader.message(State(0.0)).buttons == frozenset()  # at rest: clutch released
    moved = reader.message(State(0.2, y=1.0, z=0.02))  # z inside the deadband
    assert np.allclose(moved.pos, [0.0, 0.1, 0.0]) and "clutch" in moved.buttons
    assert reader.message(State(0.3, buttons=(1, 0))).grip == 1.0
    assert reader.message(State(0.4, buttons=(1, 0))).grip == 1.0  # held, not pressed again
    assert "mark" in reader.message(State(0.5, buttons=(0, 1))).buttons
    assert "finish" in reader.message(State(0.6, buttons=(1, 1))).buttons


def test_the_spacemouse_device_reads_through_pyspacemouse_or_names_the_extra_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyspacemouse", None)  # not installed
    with pytest.raises(RuntimeError, match=r"torchrl-demoaug\[teleop\]"):
        SpaceMouseDevice()

    class FakeState:
        t, x, y, z, buttons = 1.0, 0.0, 0.5, 0.0, [0, 0]

    fake = types.ModuleType("pyspacemouse")
    fake.open = lambda: types.SimpleNamespace(read=FakeState, close=lambda: None)
    monkeypatch.setitem(sys.modules, "pyspacemouse", fake)
    (raw,) = SpaceMouseDevice().poll()
    assert parse_message(raw).buttons == {"clutch"}  # deflected: the clutch is held
    fake.open = lambda: None
    with pytest.raises(RuntimeError, match="no SpaceMouse found"):
        SpaceMouseDevice()
