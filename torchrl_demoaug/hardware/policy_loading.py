"""Turn a policy file into the callable a TorchRL Collector runs: ``load_policy(path)``.

This is the one seam between the learner's checkpoints and the robot.
Accepted today:

- a TorchScript module (``torch.jit.save``) called as
  ``module(observation, desired_goal) -> action``; it is wrapped in a
  ``TensorDictModule`` reading ``in_keys`` and writing ``"action"``;
- a whole module saved with ``torch.save(module)``: a ``TensorDictModuleBase``
  is used as it is, a plain ``nn.Module`` is wrapped like a TorchScript one.
  Unpickling runs code from the file: load only checkpoints you made.

A learner checkpoint (a dict of state dicts and a config) is recognised and
refused with a clear message until the learner's format is wired in here.
"""

from __future__ import annotations

import os
import zipfile
from collections.abc import Sequence

import torch
from tensordict.nn import TensorDictModule, TensorDictModuleBase

DEFAULT_IN_KEYS = ("observation", "desired_goal")


def _is_torchscript(path: str | os.PathLike) -> bool:
    if not zipfile.is_zipfile(path):
        return False
    with zipfile.ZipFile(path) as archive:
        return any(name.endswith("constants.pkl") for name in archive.namelist())


def load_policy(
    path: str | os.PathLike, in_keys: Sequence[str] = DEFAULT_IN_KEYS, device: str | torch.device = "cpu"
) -> TensorDictModuleBase:
    """A policy for the Collector from the file at ``path`` (see the module docstring for what it may hold)."""
    path = os.fspath(path)
    if _is_torchscript(path):
        module = torch.jit.load(path, map_location=device)
    else:
        module = torch.load(path, map_location=device, weights_only=False)
    if isinstance(module, TensorDictModuleBase):
        return module.eval()
    if isinstance(module, torch.nn.Module):
        return TensorDictModule(module.eval(), in_keys=list(in_keys), out_keys=["action"])
    if isinstance(module, dict):
        raise ValueError(
            f"{path} holds a checkpoint dict (keys {sorted(module)}), not a module: the learner's checkpoint "
            "format is not wired into torchrl_demoaug.hardware.policy_loading.load_policy yet"
        )
    raise TypeError(f"{path} holds a {type(module).__name__}, not a policy module")
