"""A run's provenance: the package versions its numbers rest on, and no resume under other physics."""

import json

import mujoco
import pytest

from torchrl_demoaug.learner.provenance import FILE, RunProvenance


def test_the_physics_and_learning_packages_are_recorded(tmp_path):
    RunProvenance(tmp_path, "cpu", resuming=False, torch_threads=1).epoch_done(0)
    machine = json.loads((tmp_path / FILE).read_text())["segments"][0]["machine"]
    assert machine["mujoco"] == mujoco.__version__
    assert {"torch", "torchrl", "tensordict"} <= set(machine)
    assert machine["cpu_model"] and isinstance(machine["cpu_model"], str)


def test_a_resume_under_another_mujoco_is_refused_and_leaves_the_record_as_it_was(tmp_path):
    RunProvenance(tmp_path, "cpu", resuming=False, torch_threads=1).epoch_done(0)
    record = json.loads((tmp_path / FILE).read_text())
    record["segments"][0]["machine"]["mujoco"] = "4.2.0" if mujoco.__version__ != "4.2.0" else "4.1.0"
    (tmp_path / FILE).write_text(json.dumps(record))
    before = (tmp_path / FILE).read_text()
    with pytest.raises(RuntimeError, match=r"trained with mujoco 4\.[12]\.0, this process has mujoco"):
        RunProvenance(tmp_path, "cpu", resuming=True, torch_threads=1)
    assert (tmp_path / FILE).read_text() == before


def test_a_run_recorded_before_versions_were_kept_still_resumes(tmp_path):
    RunProvenance(tmp_path, "cpu", resuming=False, torch_threads=1).epoch_done(0)
    record = json.loads((tmp_path / FILE).read_text())
    del record["segments"][0]["machine"]["mujoco"]
    (tmp_path / FILE).write_text(json.dumps(record))
    RunProvenance(tmp_path, "cpu", resuming=True, torch_threads=1).epoch_done(1)
    assert len(json.loads((tmp_path / FILE).read_text())["segments"]) == 2
