import importlib.util
import os
import sys
from pathlib import Path

import pytest

# Offscreen rendering without a display; wandb never reaches the network in tests.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("WANDB_MODE", "offline")


@pytest.fixture
def load_script():
    """Import ``scripts/<name>.py`` as a module (registered in sys.modules: dataclasses look their module up)."""

    def load(name: str):
        spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py")
        script = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = script
        spec.loader.exec_module(script)
        return script

    return load
