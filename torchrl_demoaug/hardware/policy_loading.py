"""Turn a policy file into the callable a TorchRL Collector runs: ``load_policy(path)``.

This is the one seam between the learner's checkpoints and the robot.
Accepted today, told apart by the file's contents:

- a ``torch.export`` program (``torch.export.save``, the format torch
  recommends; TorchScript is deprecated) or a TorchScript module
  (``torch.jit.save``), either called as
  ``module(observation, desired_goal) -> action``; it is wrapped in a
  ``TensorDictModule`` reading ``in_keys`` and writing ``"action"``;
- a whole module saved with ``torch.save(module)``: a ``TensorDictModuleBase``
  is used as it is, a plain ``nn.Module`` is wrapped as above. Unpickling
  runs code from the file: load only checkpoints you made.

- a training run directory (``scripts/train.py``'s output) or its
  ``checkpoint/state.pt``: the deterministic policy (normaliser + actor) of
  its last checkpoint (``learner.checkpoint.load_run_policy``, which also
  returns the run's config and epoch).
"""

from __future__ import annotations

import os
import zipfile
from collections.abc import Sequence

import torch
from tensordict.nn import TensorDictModule, TensorDictModuleBase

from torchrl_demoaug.learner import checkpoint as learner_checkpoint

DEFAULT_IN_KEYS = ("observation", "desired_goal")


def _archive_kind(path: str) -> str:
    """ "export", "torchscript" or "pickle": what wrote the file (all three are zip archives, with different entries)."""
    if zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as archive:
            names = archive.namelist()
        if any(name.endswith("/archive_format") for name in names):
            return "export"
        if any(name.endswith("/constants.pkl") for name in names):
            return "torchscript"
    return "pickle"


def load_policy(
    path: str | os.PathLike, in_keys: Sequence[str] = DEFAULT_IN_KEYS, device: str | torch.device = "cpu"
) -> TensorDictModuleBase:
    """A policy for the Collector from the file at ``path`` (see the module docstring for what it may hold)."""
    path = os.fspath(path)
    if os.path.isdir(path):
        return learner_checkpoint.load_run_policy(path, device)[0]
    kind = _archive_kind(path)
    if kind == "export":
        module = torch.export.load(path).module().to(device)
    elif kind == "torchscript":
        module = torch.jit.load(path, map_location=device)
    else:
        module = torch.load(path, map_location=device, weights_only=False)
    if isinstance(module, TensorDictModuleBase):
        return module.eval()
    if isinstance(module, torch.nn.Module):
        # An exported program's module has no train/eval switch (it is frozen); the others do.
        module = module if kind == "export" else module.eval()
        return TensorDictModule(module, in_keys=list(in_keys), out_keys=["action"])
    if isinstance(module, dict):
        try:
            return learner_checkpoint.policy_from_state(module, device)
        except KeyError as error:
            raise TypeError(f"{path} holds a dict (keys {sorted(module)}), not a policy module: {error}") from None
    raise TypeError(f"{path} holds a {type(module).__name__}, not a policy module")
