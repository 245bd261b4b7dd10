"""N independent MuJoCo worlds of one model, stepped together.

MuJoCo releases the GIL inside ``mj_step``, so a small thread pool steps
contiguous chunks of worlds in parallel. After each control step the
quantities the robot controller and the observations need (joint state,
end-effector pose and Jacobian) are gathered into batched numpy arrays, so
everything above this layer is vectorised over worlds.
"""

from __future__ import annotations

import copy
import itertools
import os
from concurrent.futures import ThreadPoolExecutor

import mujoco
import numpy as np

from torchrl_demoaug.sim.rendering import FrameRenderers

_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)
_BADQVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BADQPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)


class BatchedWorlds:
    """``num_worlds`` copies of ``model``; one ``step`` advances all by ``n_substeps``.

    Batched state, refreshed after every step and reset:
    ``qpos [N, nq]``, ``qvel [N, nv]``, ``site_pos [N, 3]``, ``site_mat [N, 3, 3]``
    and ``site_jac [N, 6, nv]`` (translational rows first) of ``tracked_site``, and the world
    orientation ``body_mat [N, len(tracked_bodies), 3, 3]`` of the ``tracked_bodies`` (ids).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        num_worlds: int,
        tracked_site: str,
        n_substeps: int,
        num_threads: int | None = None,
        tracked_bodies=(),
    ):
        if num_worlds < 1:
            raise ValueError(f"num_worlds must be >= 1, got {num_worlds}")
        self.model = model
        # World i steps models[i]: all the one shared model unless use_own_models() gave each its copy.
        self.models = [model] * num_worlds
        self.num_worlds = num_worlds
        self.n_substeps = n_substeps
        self.datas = [mujoco.MjData(model) for _ in range(num_worlds)]
        self._site_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, tracked_site)
        if self._site_id < 0:
            raise ValueError(f"site {tracked_site!r} is not in the model")
        n, nq, nv = num_worlds, model.nq, model.nv
        self.qpos = np.zeros((n, nq))
        self.qvel = np.zeros((n, nv))
        self.site_pos = np.zeros((n, 3))
        self.site_mat = np.zeros((n, 3, 3))
        self.site_jac = np.zeros((n, 6, nv))
        self._body_ids = np.asarray(tracked_bodies, dtype=int)
        self.body_mat = np.zeros((n, len(self._body_ids), 3, 3))
        self.unstable = np.zeros(n, dtype=bool)
        threads = num_threads if num_threads is not None else min(os.cpu_count() or 1, num_worlds)
        threads = max(1, min(threads, num_worlds))
        bounds = np.linspace(0, num_worlds, threads + 1).astype(int)
        self._chunks = [range(a, b) for a, b in itertools.pairwise(bounds)]
        self._pool = ThreadPoolExecutor(threads) if threads > 1 else None
        self._ctrl = np.zeros((n, model.nu))
        self._renderers = FrameRenderers(model)

    def use_own_models(self) -> None:
        """Give every world a copy of the model of its own, so per-world physics parameters
        (domain randomisation) can be written into ``models[i]``."""
        if all(m is self.model for m in self.models):
            self.models = [copy.copy(self.model) for _ in range(self.num_worlds)]

    # -- stepping -------------------------------------------------------------
    def step(self, ctrl: np.ndarray) -> np.ndarray:
        """Apply ``ctrl [N, nu]`` for one control step. Returns the mask of worlds
        that went unstable (non-finite state, or MuJoCo's own bad-state reset)."""
        self._ctrl = ctrl
        self._run(self._step_chunk)
        # One test per world: a row sum is non-finite if any entry is (inf - inf is nan), and
        # also if finite entries are so huge that it overflows, which is a blow-up too.
        self.unstable |= ~np.isfinite(self.qpos.sum(axis=1) + self.qvel.sum(axis=1))
        return self.unstable.copy()

    def _run(self, fn) -> None:
        if self._pool is None:
            fn(self._chunks[0])
        else:
            for future in [self._pool.submit(fn, chunk) for chunk in self._chunks]:
                future.result()

    def _step_chunk(self, indices: range) -> None:
        models, nstep = self.models, self.n_substeps
        for i in indices:
            data = self.datas[i]
            data.ctrl[:] = self._ctrl[i]
            mujoco.mj_step(models[i], data, nstep)
            # On a bad position, velocity or acceleration MuJoCo warns and resets the world.
            warnings = data.warning
            self.unstable[i] = warnings[_BADQACC].number + warnings[_BADQVEL].number + warnings[_BADQPOS].number > 0
            self._gather(i)

    def _gather(self, i: int) -> None:
        # mj_step leaves derived quantities one substep stale; recompute the
        # cheap position-dependent ones so observations match qpos exactly.
        model, data = self.models[i], self.datas[i]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_jacSite(model, data, self.site_jac[i, :3], self.site_jac[i, 3:], self._site_id)
        self.qpos[i] = data.qpos
        self.qvel[i] = data.qvel
        self.site_pos[i] = data.site_xpos[self._site_id]
        self.site_mat[i] = data.site_xmat[self._site_id].reshape(3, 3)
        self.body_mat[i] = data.xmat[self._body_ids].reshape(-1, 3, 3)

    # -- state ------------------------------------------------------------------
    def set_state(self, i: int, qpos: np.ndarray, ctrl: np.ndarray, mocap_pos: np.ndarray | None = None) -> None:
        """Start world ``i`` afresh at rest in configuration ``qpos``."""
        model, data = self.models[i], self.datas[i]
        mujoco.mj_resetData(model, data)  # also clears warnings and warm starts: resets are reproducible
        data.qpos[:] = qpos
        data.ctrl[:] = ctrl
        if mocap_pos is not None:
            data.mocap_pos[:] = mocap_pos
        mujoco.mj_forward(model, data)
        self.unstable[i] = False
        self._gather(i)

    # -- rendering ----------------------------------------------------------------
    def render(self, i: int = 0, camera: str = "front", width: int = 480, height: int = 360) -> np.ndarray:
        """RGB frame ``[height, width, 3]`` (uint8) of world ``i`` from ``camera`` (drawn with the
        shared model's geometry: a randomised cube size or table height does not show)."""
        return self._renderers.frame(self.datas[i], camera, width, height)

    def close(self) -> None:
        self._renderers.close()
        if self._pool is not None:
            self._pool.shutdown(wait=False)
            self._pool = None
            self._chunks = [range(self.num_worlds)]
