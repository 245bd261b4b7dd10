"""Perception without a robot: tag images, tag poses, block poses from the twin's camera, tracking, calibration."""

import numpy as np
import pytest

from torchrl_demoaug.hardware.perception_benchmark import measure_perception_errors, start_pose_camera
from torchrl_demoaug.hardware.tag_scene import TagScene, tag_lying_on_table
from torchrl_demoaug.perception import (
    FACE_NAMES,
    BlockTracker,
    CameraCalibration,
    CameraIntrinsics,
    TagDetector,
    TagLayout,
    hand_eye_from_known_tag,
    measure_blocks,
    measure_tag,
    tag_cells,
)
from torchrl_demoaug.perception.apriltag_library import SafeDetector
from torchrl_demoaug.perception.block_measurement import BlockMeasurement
from torchrl_demoaug.perception.cube_tags import block_from_tag_rotation, face_normal
from torchrl_demoaug.perception.transforms import (
    euler_from_rotation,
    invert_transform,
    make_transform,
    rotation_about_z,
    rotation_angle,
    rotation_from_vector,
)

INTRINSICS = CameraIntrinsics.from_vertical_fov(42.0, 640, 480)


def look_at(eye, target, up) -> np.ndarray:
    """OpenCV-convention ``world_from_camera`` at ``eye`` looking at ``target``."""
    forward = np.asarray(target, float) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    return make_transform(np.stack([right, np.cross(forward, right), forward], axis=1), eye)


@pytest.fixture(scope="module")
def one_block_scene():
    layout = TagLayout.default(1, goal_tag_id=24)
    scene = TagScene(layout, INTRINSICS, flat_tags={24: 0.032})
    yield layout, scene, TagDetector(INTRINSICS, layout.tag_size, layout.tag_sizes())
    scene.close()


# -- tag images ---------------------------------------------------------------------------
def test_tag_images_follow_the_official_layout():
    """The AprilTag library itself reads our tags upright: first corner bottom-left, identity pose face-on."""
    detector = SafeDetector(families="tag36h11")
    for tag_id in (0, 7, 24, 31):
        cells = tag_cells(tag_id)
        assert cells.shape == (10, 10)
        assert (cells[0] == 255).all() and (cells[:, 0] == 255).all()  # white border
        assert (cells[1, 1:9] == 0).all() and (cells[1:9, 1] == 0).all()  # black border
        image = np.kron(np.pad(cells, 3, constant_values=255), np.ones((20, 20), np.uint8))
        (found,) = detector.detect(image, estimate_tag_pose=True, camera_params=(400, 400, 160, 160), tag_size=0.1)
        assert found.tag_id == tag_id
        assert found.corners[0][0] < found.center[0] and found.corners[0][1] > found.center[1]
        assert np.allclose(found.pose_R, np.eye(3), atol=1e-2)


def test_face_convention_is_right_handed_with_tag_z_into_the_block():
    for face in FACE_NAMES:
        rotation = block_from_tag_rotation(face)
        assert np.allclose(rotation.T @ rotation, np.eye(3)) and np.isclose(np.linalg.det(rotation), 1.0)
        assert np.allclose(rotation[:, 2], -face_normal(face))


def test_layout_ids_and_lookup():
    layout = TagLayout.default(2, goal_tag_id=24)
    assert layout.block_face_ids[1]["+z"] == 6 and layout.locate(11) == (1, "-y") and layout.locate(24) is None
    with pytest.raises(ValueError, match="used twice"):
        TagLayout(block_face_ids=({"+z": 3}, {"-z": 3}))


# -- the twin's camera, read back -----------------------------------------------------------
def test_every_face_gives_the_block_pose(one_block_scene):
    """Render each face head-on: the twin's textures and the face convention agree on the block's pose."""
    layout, scene, detector = one_block_scene
    block = make_transform(rotation_about_z(0.3), [0.05, -0.02, 0.02])
    for face in FACE_NAMES:
        normal = block[:3, :3] @ face_normal(face)
        up = np.array([0.0, 0.0, 1.0]) if abs(normal[2]) < 0.5 else block[:3, 1]
        camera = look_at(block[:3, 3] + 0.25 * normal + 0.03 * up, block[:3, 3], up)  # a little oblique
        measured = measure_blocks(detector.detect(scene.render(camera, [block])), camera, layout)[0]
        assert measured.face == face
        assert np.linalg.norm(measured.position - block[:3, 3]) < 0.003
        assert np.degrees(rotation_angle(block[:3, :3].T @ measured.rotation)) < 2.0


def test_a_tipped_block_and_the_goal_tag(one_block_scene):
    layout, scene, detector = one_block_scene
    tipped = make_transform(rotation_from_vector([np.pi / 2, 0, 0]) @ rotation_about_z(0.5), [0.05, 0.0, 0.02])
    goal_tag = tag_lying_on_table(-0.05, 0.03, yaw=0.2)
    camera = look_at(np.array([0.0, -0.05, 0.35]), [0.0, 0.0, 0.0], np.array([0.0, 1.0, 0.0]))
    detections = detector.detect(scene.render(camera, [tipped], {24: goal_tag}))
    measured = measure_blocks(detections, camera, layout)[0]
    assert measured.face != "+z"  # its top face points sideways now
    assert np.degrees(rotation_angle(tipped[:3, :3].T @ measured.rotation)) < 2.0
    found_tag = measure_tag(detections, camera, 24)
    assert np.linalg.norm(found_tag[:3, 3] - goal_tag[:3, 3]) < 0.003
    assert np.degrees(rotation_angle(goal_tag[:3, :3].T @ found_tag[:3, :3])) < 2.0


def test_detected_poses_are_proper_rotations(one_block_scene):
    """IPPE never returns the reflections pupil-apriltags' own solver sometimes gives."""
    _, scene, detector = one_block_scene
    world_from_camera, _ = start_pose_camera()
    rng = np.random.default_rng(3)
    for _ in range(10):
        block = make_transform(rotation_about_z(rng.uniform(-np.pi, np.pi)), [*rng.uniform(0.0, 0.1, 2), 0.02])
        for detection in detector.detect(scene.render(world_from_camera, [block])):
            assert np.isclose(np.linalg.det(detection.camera_from_tag[:3, :3]), 1.0)
            assert detection.reprojection_error_px < 0.5


def test_perception_accuracy_over_50_random_placements():
    """Every top face found, within about twice the errors measured (seed 0: centre 0.18 mm mean,
    0.68 mm worst; yaw 0.030 degrees mean, 0.104 worst). The hardware's bar is 3 mm and 1 degree."""
    errors = measure_perception_errors(placements=50, seed=0)
    assert errors.top_faces_detected == 50
    assert errors.centre_error_mm_mean <= 0.4 and errors.centre_error_mm_max <= 1.4
    assert errors.yaw_error_deg_mean <= 0.06 and errors.yaw_error_deg_max <= 0.2


# -- tracking ---------------------------------------------------------------------------------
def _measurement(position, yaw) -> BlockMeasurement:
    return BlockMeasurement(0, make_transform(rotation_about_z(yaw), position), 0, "+z", 1.0)


def test_tracker_differentiates_position_and_yaw():
    tracker = BlockTracker(1, pose_smoothing=1.0, velocity_smoothing=1.0)
    velocity, spin, dt = np.array([0.1, -0.05, 0.0]), 0.5, 0.04
    for k in range(5):
        tracker.update({0: _measurement(np.array([0.0, 0.0, 0.02]) + velocity * k * dt, spin * k * dt)}, k * dt)
    row = tracker.observation_row(0)
    assert np.allclose(row[0:3], [0.016, -0.008, 0.02]) and np.isclose(row[5], 4 * dt * spin)
    assert np.allclose(row[6:9], velocity) and np.allclose(row[9:12], [0.0, 0.0, spin])


def test_tracker_counts_only_frames_that_should_have_shown_the_block():
    tracker = BlockTracker(1)
    assert not tracker.all_seen and tracker.frames_unseen[0] > 10**6
    tracker.update({0: _measurement([0.0, 0.0, 0.02], 0.0)}, 0.0)
    tracker.update({}, 0.04, expected=np.array([False]))
    tracker.update({}, 0.08, expected=np.array([True]))
    tracker.update({}, 0.12)
    assert tracker.frames_unseen[0] == 2
    assert np.allclose(tracker.observation_row(0)[6:], 0.0)  # unseen: still, where it was
    tracker.update({0: _measurement([0.05, 0.0, 0.02], 0.0)}, 0.16)  # seen again: no velocity across the gap
    assert tracker.frames_unseen[0] == 0 and np.allclose(tracker.observation_row(0)[6:], 0.0)


def test_a_hidden_block_by_the_hand_moves_with_it_and_one_away_from_it_stays():
    tracker = BlockTracker(2, follow_radius=0.05)
    hand = np.array([0.0, 0.0, 0.05])
    tracker.update({0: _measurement([0.0, 0.01, 0.02], 0.0), 1: _measurement([0.2, 0.0, 0.02], 0.0)}, 0.0, hand=hand)
    dt, step = 0.04, np.array([0.01, 0.0, -0.02])
    for k in range(1, 4):  # the hand drags block 0 along x and presses down; neither block is seen
        tracker.update({}, k * dt, hand=hand + k * step)
    assert np.allclose(tracker.positions()[0], [0.03, 0.01, 0.02])  # moved with the hand, not into the table
    assert np.allclose(tracker.observation_row(0)[6:9], [0.25, 0.0, 0.0])  # at the hand's speed, along x
    assert np.allclose(tracker.positions()[1], [0.2, 0.0, 0.02])  # out of reach: where it was
    assert tracker.frames_unseen.tolist() == [3, 3]  # still unseen: the safety count is unchanged
    still = BlockTracker(1)  # follow_radius 0: a hidden block keeps its last pose
    still.update({0: _measurement([0.0, 0.0, 0.02], 0.0)}, 0.0, hand=hand)
    still.update({}, dt, hand=hand + step)
    assert np.allclose(still.positions()[0], [0.0, 0.0, 0.02])
    with pytest.raises(ValueError, match="follow_radius must be >= 0"):
        BlockTracker(1, follow_radius=-0.1)
    with pytest.raises(ValueError, match="block_half_size must be > 0"):
        BlockTracker(1, block_half_size=0.0)


def test_a_hidden_block_moves_only_while_the_hand_touches_it():
    """A hand that lifts off a block's top leaves it; one that holds it between the fingers carries it up."""
    dt = 0.04
    dragged = BlockTracker(1, follow_radius=0.05)
    hand = np.array([0.0, 0.0, 0.047])  # the fingertips resting on the top of a block centred at 2 cm
    dragged.update({0: _measurement([0.0, 0.0, 0.02], 0.0)}, 0.0, hand=hand)
    dragged.update({}, dt, hand=hand + [0.01, 0.0, 0.0])  # dragged 1 cm along x
    lifted = hand + [0.01, 0.0, 0.03]
    dragged.update({}, 2 * dt, hand=lifted)  # the hand rises off the top ...
    dragged.update({}, 3 * dt, hand=lifted + [0.03, 0.02, 0.0])  # ... and moves on above it
    assert np.allclose(dragged.positions()[0], [0.01, 0.0, 0.02])  # where the drag let go of it
    carried = BlockTracker(1, follow_radius=0.05)
    hand = np.array([0.0, 0.0, 0.025])  # the block between the fingers
    carried.update({0: _measurement([0.0, 0.0, 0.02], 0.0)}, 0.0, hand=hand)
    for k in range(1, 4):
        carried.update({}, k * dt, hand=hand + k * np.array([0.01, 0.0, 0.02]))
    assert np.allclose(carried.positions()[0], [0.03, 0.0, 0.08])  # carried up with the hand


def test_euler_angles_match_the_sim():
    from torchrl_demoaug.perception.transforms import quat_from_rotation
    from torchrl_demoaug.sim.rotations import quat_to_euler

    rotation = rotation_from_vector([0.1, -0.2, 0.7])
    assert np.allclose(euler_from_rotation(rotation), quat_to_euler(quat_from_rotation(rotation)))


# -- calibration ------------------------------------------------------------------------------
def test_hand_eye_from_a_known_tag_recovers_the_camera(tmp_path):
    """Synthetic views of a tag at a known pose, corners with 0.2 px of noise: the fit finds the camera."""
    import cv2

    from torchrl_demoaug.perception.detection import TagDetection, tag_corners

    rng = np.random.default_rng(0)
    ee_from_camera = make_transform(rotation_from_vector([0.05, 0.02, 1.5]), [0.06, 0.0, -0.07])
    base_from_tag = make_transform(np.diag([1.0, -1.0, -1.0]), [0.62, 0.05, 0.0])
    solver = TagDetector(INTRINSICS, 0.032)
    ee_poses, views = [], []
    for dx, dy, z in [(0, 0, 0.2), (0.06, 0, 0.2), (-0.06, 0, 0.2), (0, 0.06, 0.26), (0, -0.06, 0.26), (0, 0, 0.26)]:
        base_from_ee = make_transform(np.diag([1.0, -1.0, -1.0]), [0.58 + dx, 0.05 + dy, z])
        camera_from_tag = invert_transform(base_from_ee @ ee_from_camera) @ base_from_tag
        rvec, _ = cv2.Rodrigues(camera_from_tag[:3, :3])
        pixels, _ = cv2.projectPoints(tag_corners(0.032), rvec, camera_from_tag[:3, 3], INTRINSICS.matrix, None)
        pixels = pixels.reshape(4, 2) + rng.normal(0, 0.2, (4, 2))
        pose, error = solver.solve_pose(pixels, 0.032)
        ee_poses.append(base_from_ee)
        views.append(TagDetection(0, pixels, 100.0, 0, pose, error))
    result = hand_eye_from_known_tag(ee_poses, views, base_from_tag, 0.032, INTRINSICS)
    error = invert_transform(ee_from_camera) @ result.ee_from_camera
    assert np.linalg.norm(error[:3, 3]) < 0.001 and np.degrees(rotation_angle(error[:3, :3])) < 0.2
    assert 0.0 < result.reprojection_rms_px < 0.5

    saved = CameraCalibration(INTRINSICS, result.ee_from_camera, {"views": 6}).save(tmp_path / "calibration.json")
    loaded = CameraCalibration.load(saved)
    assert loaded.intrinsics == INTRINSICS and np.allclose(loaded.ee_from_camera, result.ee_from_camera)
    (tmp_path / "other.json").write_text('{"format": "something else", "version": 1}')
    with pytest.raises(ValueError, match="not a camera calibration"):
        CameraCalibration.load(tmp_path / "other.json")


def test_realsense_intrinsics_convert():
    rs = pytest.importorskip("pyrealsense2", reason="pyrealsense2 is not installed")
    from torchrl_demoaug.hardware.realsense_camera import intrinsics_from_realsense

    device = rs.intrinsics()
    device.width, device.height, device.fx, device.fy, device.ppx, device.ppy = 640, 480, 615.0, 616.0, 321.5, 238.0
    device.model, device.coeffs = rs.distortion.inverse_brown_conrady, [0.0] * 5
    converted = intrinsics_from_realsense(device)
    assert (converted.fx, converted.cy, converted.distortion) == (615.0, 238.0, ())
    device.coeffs = [0.1, 0.0, 0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="no OpenCV"):
        intrinsics_from_realsense(device)
