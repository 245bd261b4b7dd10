"""Every failed augmented attempt gets a reason (demos/failures.py), told from the blocks' path."""

import numpy as np

from torchrl_demoaug.demos.failures import FailureReport, failure_reasons

T, Z = 10, 0.02  # steps, a block resting on the table


def path(start, end, lift=0.0, steps=T):
    """A block moved in a straight line from ``start`` to ``end``, raised by ``lift`` mid-way."""
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    points = (1 - s) * np.asarray(start, float) + s * np.asarray(end, float)
    points[:, 2] += lift * np.sin(np.pi * s[:, 0])
    return points


def reasons_of(*blocks, goals, unstable=False, later=None, threshold=0.05, tilts=None):
    positions = np.stack(blocks, axis=1)[None]  # [1, T+1, n_obj, 3]
    goals = np.asarray(goals, float)[None]
    final = np.linalg.norm(positions[0, -1] - goals[0], axis=-1)
    success = np.array([bool((final < threshold).all()) and not unstable])  # as the augmenter counts it
    tilts = None if tilts is None else np.asarray(tilts, float).reshape(1, -1, len(blocks))
    return failure_reasons(positions, goals, success, np.array([unstable]), threshold, later, tilts)


def test_each_failure_is_told_apart():
    goal = [0.1, 0.0, Z]
    assert reasons_of(path([0, 0, Z], goal), goals=[goal])[0] == []  # a success has no reason
    assert reasons_of(path([0, 0, Z], goal), goals=[goal], unstable=True)[0] == ["physics unstable"]
    assert reasons_of(path([0, 0, Z], [0, 0, Z]), goals=[goal])[0] == ["block never moved"]
    dropped, _ = reasons_of(path([0, 0, Z], [0.03, 0, Z], lift=0.1), goals=[[0.1, 0.0, 0.2]])
    assert dropped == ["block dropped"]
    pushed, _ = reasons_of(path([0, 0, Z], [0.03, 0, Z]), goals=[[0.1, 0.0, 0.2]])
    assert pushed == ["block never lifted"]  # its goal is in the air: the fingers missed it
    rolled = np.zeros(T + 1)
    rolled[4:] = np.pi / 2  # the drag rolled the block onto its side at step 4
    tipped, _ = reasons_of(path([0, 0, Z], [0.03, 0, Z]), goals=[goal], tilts=rolled)
    assert tipped == ["block tipped over"]
    assert reasons_of(path([0, 0, Z], goal), goals=[goal], tilts=rolled)[0] == []  # tipped but at its goal: a success
    missed, by = reasons_of(path([0, 0, Z], [0.18, 0, Z]), goals=[goal])
    assert missed == ["goal missed"] and np.isclose(by[0], 0.08 - 0.05)
    # Stack: the top block (served from step 5 on) pushed aside while the bottom one is carried.
    bottom, top = path([0, 0, Z], [0.2, 0, Z]), path([0.1, 0, Z], [0.1, 0.05, Z])
    hit, _ = reasons_of(bottom, top, goals=[[0.2, 0, Z], [0.2, 0, 3 * Z]], later=[0, 5])
    assert hit == ["other block hit"]
    # ... but the top block dropping 4 cm as the episode starts (panda-gym's start) is not a hit.
    falling = np.repeat([[0.1, 0.1, Z]], T + 1, axis=0)
    falling[0, 2] = 3 * Z
    assert reasons_of(bottom, falling, goals=[[0.2, 0, Z], [0.2, 0, 3 * Z]], later=[0, 5])[0] == ["block never moved"]
    # ... nor is that fall a lift: pushed along the table afterwards, the top block was never lifted.
    pushed = path([0.1, 0.1, Z], [0.13, 0.1, Z])
    pushed[0, 2] = 3 * Z
    assert reasons_of(bottom, pushed, goals=[[0.2, 0, Z], [0.2, 0, 3 * Z]], later=[0, 5])[0] == ["block never lifted"]


def test_the_report_sums_the_reasons():
    report = FailureReport()
    report.add(["goal missed", "other block hit", "goal missed"], np.array([0.01, 0.0, 0.03]))
    report.add(["other block hit"], np.array([0.0]))
    assert report.as_dict() == {"other block hit": 2, "goal missed": 2}
    assert report.summary() == "other block hit 2, goal missed 2 (median 2.0 cm beyond)"
    assert FailureReport().summary() == ""


def test_where_the_top_block_starts_is_told_from_the_bottom_blocks_carry():
    from torchrl_demoaug.demos.failures import TOP_BLOCK_PLACES, success_by_place, top_block_places

    bottom_start, bottom_goal = [0.0, 0.0, Z], [0.2, 0.0, Z]
    tops = {
        "away from the carry path": [0.1, 0.07, 3 * Z],  # 7 cm beside the middle of the path
        "beside the bottom block's goal": [0.23, 0.02, 3 * Z],
        "beside its start": [-0.03, -0.03, 3 * Z],
        "on the path between": [0.1, 0.05, 3 * Z],  # 5 cm beside it
    }
    starts = np.array([[bottom_start, top] for top in tops.values()])
    goals = np.array([[bottom_goal, [0.2, 0.0, 3 * Z]]] * len(tops))
    places = top_block_places(starts, goals)
    assert [TOP_BLOCK_PLACES[k] for k in places] == list(tops)
    assert top_block_places(starts[:, :, :2], goals[:, :, :2]).tolist() == places.tolist()  # x, y alone suffice
    # Beyond the path's end the distance is to the end itself: 6.5 cm past the goal along the path is away.
    beyond = np.array([[bottom_start, [0.265, 0.0, 3 * Z]]])
    assert TOP_BLOCK_PLACES[top_block_places(beyond, goals[:1])[0]] == "away from the carry path"
    summary = success_by_place(np.array([0, 0, 3, 0]), np.array([True, False, True, True]))
    assert summary == "away from the carry path 0.667 (3), on the path between 1.000 (1)"
