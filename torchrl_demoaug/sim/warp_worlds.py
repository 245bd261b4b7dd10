"""N worlds of one model stepped by MuJoCo Warp: the ``BatchedWorlds`` face over batched Warp arrays.

One control step is one replay of a captured graph: ``n_substeps`` calls of ``mujoco_warp.step``
over all worlds, then the kinematics, centre-of-mass frames and the tracked site's Jacobian
(``mujoco_warp.jac``, the same quantities and frame as ``mujoco.mj_jacSite``). Graph replay matters
on the CPU too: Warp records the launches once (its API capture) and replays them in C++, which
took 0.12 ms per substep at one world here, against 27 to 51 ms launched one by one from Python.

Precision: MuJoCo Warp computes in float32, C MuJoCo in float64. The batched arrays here are
float64 numpy arrays like ``BatchedWorlds``'s, converted from the float32 state after every step;
how far trajectories drift from C MuJoCo is measured in tests/test_warp_backend.py and
docs/ENVIRONMENTS.md ("Physics backends").

Per-world physics (domain randomisation): ``use_own_models()`` gives the ``PER_WORLD_FIELDS`` a row
per world in the Warp model; ``set_state(i)`` copies ``models[i]``'s values into row i.

Devices: on Warp's ``cpu`` device the numpy face reads the Warp arrays through zero-copy views.
On a CUDA device the physics stays on the GPU, the numpy face is one device-to-host copy per step
(the controller and observations above this layer are numpy), and ``device_state`` holds torch
tensors over the Warp arrays (``wp.to_torch``, zero copy) for code that can stay on the device.
The CUDA path is written but has not been run or measured: no GPU was available (docs/BENCHMARKS.md).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import mujoco
import numpy as np

from torchrl_demoaug.sim.rendering import FrameRenderers

try:
    import warp as wp

    # Warp logs a line per compiled module at INFO; keep its warnings. Set before mujoco_warp starts Warp.
    wp.config.log_level = wp.LOG_WARNING
    import mujoco_warp as mjw
except ImportError as error:  # the optional extra: pyproject.toml [warp]
    raise ImportError(
        f"the warp physics backend needs mujoco-warp ({error.name} is not installed): pip install -e '.[warp]'"
    ) from None

# C MuJoCo's mjMAXVAL: a qpos or qvel entry beyond it (or non-finite) is a bad state there (mjWARN_BADQPOS/QVEL).
_MAXVAL = 1e10
# Overflow bits that mean the world's physics went wrong: a bad acceleration (C MuJoCo's mjWARN_BADQACC),
# or contacts or constraints dropped for want of room. The solver's iteration caps are not failures:
# C MuJoCo stops at its caps silently too.
_UNSTABLE_OVERFLOWS = int(
    mjw.OverflowType.ALL & ~mjw.OverflowType.ITERATIONS & ~mjw.OverflowType.LS_ITERATIONS
)
# Room per world: C MuJoCo's stack worlds reach 20 contacts and 81 constraint rows (64 worlds, oracle
# and random actions, read after every control step); about three times that, so no world overflows.
CONTACTS_PER_WORLD = 64
CONSTRAINTS_PER_WORLD = 256
# The model fields that differ between worlds after use_own_models(): what the physics randomisation
# writes (sim/modders.py PhysicsModder) and what its mj_setConst derives from them, leaving out what only
# rendering or sleeping reads. Each has a world dimension in MuJoCo Warp's Model.
PER_WORLD_FIELDS = (
    "geom_friction", "geom_size", "geom_rbound", "geom_aabb", "geom_pos",
    "body_mass", "body_inertia", "body_subtreemass", "body_invweight0", "dof_invweight0",
    "actuator_gainprm", "actuator_biasprm",
)


@wp.kernel(enable_backward=False)
def _copy_rows_where(mask: wp.array(dtype=wp.bool), source: wp.array2d(dtype=Any), destination: wp.array2d(dtype=Any)):
    world, column = wp.tid()
    if mask[world]:
        destination[world, column] = source[world, column]


@wp.kernel(enable_backward=False)
def _rotation_matrices(ids: wp.array(dtype=int), quats: wp.array2d(dtype=wp.quat), mats: wp.array2d(dtype=wp.mat33)):
    # MuJoCo Warp keeps orientations as quaternions in MuJoCo's (w, x, y, z) order; this is mju_quat2Mat.
    world, k = wp.tid()
    q = quats[world, ids[k]]
    w, x, y, z = q[0], q[1], q[2], q[3]
    mats[world, k] = wp.mat33(
        w * w + x * x - y * y - z * z, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
        2.0 * (x * y + w * z), w * w - x * x + y * y - z * z, 2.0 * (y * z - w * x),
        2.0 * (x * z - w * y), 2.0 * (y * z + w * x), w * w - x * x - y * y + z * z,
    )


class _WorldSnapshot(Sequence):
    """``datas[i]``: world i as a C ``MjData`` (state and kinematics), for the few readers of one
    world (rendering, a twin, a template). One MjData serves every index: a snapshot is valid until
    the next ``datas[...]`` access, and writing into it does not reach the Warp worlds."""

    def __init__(self, worlds: WarpWorlds):
        self._worlds = worlds
        self._data = mujoco.MjData(worlds.model)

    def __len__(self) -> int:
        return self._worlds.num_worlds

    def __getitem__(self, i: int) -> mujoco.MjData:
        if not -len(self) <= i < len(self):
            raise IndexError(f"world {i} out of range for {len(self)} worlds")
        w, data = self._worlds, self._data
        data.qpos[:] = w.qpos[i]
        data.qvel[:] = w.qvel[i]
        data.ctrl[:] = w.ctrl[i]
        data.mocap_pos[:] = w.mocap_pos[i]
        mujoco.mj_kinematics(w.model, data)
        return data


class WarpWorlds:
    """``num_worlds`` copies of ``model`` in MuJoCo Warp; one ``step`` advances all by ``n_substeps``.

    The same face as ``BatchedWorlds``: ``qpos [N, nq]``, ``qvel [N, nv]``, ``site_pos [N, 3]``,
    ``site_mat [N, 3, 3]`` and ``site_jac [N, 6, nv]`` (translational rows first) of ``tracked_site``,
    ``body_mat [N, len(tracked_bodies), 3, 3]`` and ``unstable [N]``, float64 numpy arrays refreshed
    after every step and reset. ``num_threads`` is accepted for the same signature and unused: Warp
    schedules its own kernels. ``device`` is a Warp device ("cpu", "cuda", "cuda:1").
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        num_worlds: int,
        tracked_site: str,
        n_substeps: int,
        num_threads: int | None = None,
        tracked_bodies=(),
        device: str | None = "cpu",
    ):
        if num_worlds < 1:
            raise ValueError(f"num_worlds must be >= 1, got {num_worlds}")
        self._site_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, tracked_site)
        if self._site_id < 0:
            raise ValueError(f"site {tracked_site!r} is not in the model")
        try:
            self.device = wp.get_device(device)
        except (RuntimeError, ValueError) as error:
            raise ValueError(f"warp device {device!r} is not available here ({error}); use device='cpu'") from None
        self.model = model
        self.models = [model] * num_worlds
        self.num_worlds = num_worlds
        self.n_substeps = n_substeps
        n, nq, nv = num_worlds, model.nq, model.nv
        self.qpos = np.zeros((n, nq))
        self.qvel = np.zeros((n, nv))
        self.site_pos = np.zeros((n, 3))
        self.site_mat = np.zeros((n, 3, 3))
        self.site_jac = np.zeros((n, 6, nv))
        self._body_ids = np.asarray(tracked_bodies, dtype=int)
        self.body_mat = np.zeros((n, len(self._body_ids), 3, 3))
        self.unstable = np.zeros(n, dtype=bool)
        # What each world was last sent (the snapshots read these rather than the Warp arrays).
        self.ctrl = np.zeros((n, model.nu))
        self._scratch = mujoco.MjData(model)  # set_state's forward pass, in float64 as BatchedWorlds's
        self.mocap_pos = np.tile(self._scratch.mocap_pos, (n, 1, 1))
        self._renderers = FrameRenderers(model)

        with wp.ScopedDevice(self.device):
            self._wdata = mjw.make_data(model, nworld=n, nconmax=CONTACTS_PER_WORLD, njmax=CONSTRAINTS_PER_WORLD)
            d = self._wdata
            self._site_point = wp.zeros(n, dtype=wp.vec3)
            self._site_body = wp.array(np.full(n, model.site_bodyid[self._site_id], dtype=np.int32), dtype=int)
            self._jacp = wp.zeros((n, 3, nv), dtype=float)
            self._jacr = wp.zeros((n, 3, nv), dtype=float)
            self._site_ids = wp.array([self._site_id], dtype=int)
            self._site_mat = wp.zeros((n, 1), dtype=wp.mat33)
            self._body_ids_device = wp.array(self._body_ids.astype(np.int32), dtype=int)
            self._body_mat = wp.zeros((n, len(self._body_ids)), dtype=wp.mat33)
            # set_state stages its worlds here; the next step applies them in one masked pass.
            self._reset_mask = wp.zeros(n, dtype=wp.bool)
            self._staged_qpos = wp.zeros_like(d.qpos)
            self._staged_mocap_pos = wp.zeros_like(d.mocap_pos)
        self._pending = np.zeros(n, dtype=bool)
        self._own_models = False
        self._put_model_and_record()
        self.device_state = {
            "qpos": wp.to_torch(d.qpos),
            "qvel": wp.to_torch(d.qvel),
            "ctrl": wp.to_torch(d.ctrl),
            "site_xpos": wp.to_torch(d.site_xpos),
            "site_mat": wp.to_torch(self._site_mat),
            "body_mat": wp.to_torch(self._body_mat),
            "site_jacp": wp.to_torch(self._jacp),
            "site_jacr": wp.to_torch(self._jacr),
        }
        self.datas = _WorldSnapshot(self)

    def use_own_models(self) -> None:
        """Give every world a copy of the model of its own, as ``BatchedWorlds`` does: what is written
        into ``models[i]``'s ``PER_WORLD_FIELDS`` before ``set_state(i)`` becomes world i's physics."""
        if self._own_models:
            return
        self.models = [copy.copy(self.model) for _ in range(self.num_worlds)]
        self._own_models = True
        self._put_model_and_record({name: self.num_worlds for name in PER_WORLD_FIELDS})

    def _put_model_and_record(self, batch_sizes: dict[str, int] | None = None) -> None:
        """The model on the device (``batch_sizes``: the fields with a row per world), and the two graphs,
        which hold the model's arrays and so are recorded again with it."""
        d = self._wdata
        with wp.ScopedDevice(self.device):
            self._wmodel = mjw.put_model(self.model, batch_sizes)
            self._wmodel.opt.warn_overflow = 0  # overflows are read from d.overflow into `unstable`, not printed
            # Compile every kernel once outside a capture (a capture records launches; it does not build
            # modules), then record the two graphs.
            self._apply_resets()
            self._substeps_and_readout()
            mjw.reset_data(self._wmodel, d)
            with wp.ScopedCapture() as capture:
                self._apply_resets()
            self._reset_graph = capture.graph
            with wp.ScopedCapture() as capture:
                self._substeps_and_readout()
            self._step_graph = capture.graph

    # -- the two recorded graphs ----------------------------------------------------
    def _apply_resets(self) -> None:
        m, d, mask = self._wmodel, self._wdata, self._reset_mask
        mjw.reset_data(m, d, reset=mask)  # every field as mj_resetData leaves it, the overflow bits too
        # The control is written before every step, so only the configuration and the goal markers.
        for source, destination in (
            (self._staged_qpos, d.qpos),
            (self._staged_mocap_pos, d.mocap_pos),
        ):
            wp.launch(_copy_rows_where, dim=destination.shape, inputs=[mask, source, destination])

    def _substeps_and_readout(self) -> None:
        m, d = self._wmodel, self._wdata
        for _ in range(self.n_substeps):
            mjw.step(m, d)
        # mjw.step, like mj_step, leaves the derived quantities one substep stale; recompute the
        # position-dependent ones the face reports, as BatchedWorlds does with mj_kinematics/mj_comPos.
        mjw.kinematics(m, d)
        mjw.com_pos(m, d)
        wp.copy(self._site_point, d.site_xpos[:, self._site_id])
        mjw.jac(m, d, self._jacp, self._jacr, self._site_point, self._site_body)
        wp.launch(_rotation_matrices, dim=self._site_mat.shape, inputs=[self._site_ids, d.site_xquat, self._site_mat])
        if len(self._body_ids):
            wp.launch(_rotation_matrices, dim=self._body_mat.shape, inputs=[self._body_ids_device, d.xquat, self._body_mat])

    # -- stepping -------------------------------------------------------------
    def step(self, ctrl: np.ndarray) -> np.ndarray:
        """Apply ``ctrl [N, nu]`` for one control step. Returns the mask of worlds that went unstable
        (a non-finite or huge qpos/qvel, a bad acceleration, or contacts dropped for want of room)."""
        self.ctrl[:] = ctrl
        with wp.ScopedDevice(self.device):
            if self._pending.any():
                self._reset_mask.assign(self._pending)
                wp.capture_launch(self._reset_graph)
                self._pending[:] = False
            self._wdata.ctrl.assign(self.ctrl.astype(np.float32))
            wp.capture_launch(self._step_graph)
            self._read_out()
        return self.unstable.copy()

    def _read_out(self) -> None:
        # On the CPU device numpy() is a view of the Warp array; on a GPU it is a copy to the host.
        d = self._wdata
        self.qpos[:] = d.qpos.numpy()
        self.qvel[:] = d.qvel.numpy()
        self.site_pos[:] = d.site_xpos.numpy()[:, self._site_id]
        self.site_mat[:] = self._site_mat.numpy()[:, 0]
        self.site_jac[:, :3] = self._jacp.numpy()
        self.site_jac[:, 3:] = self._jacr.numpy()
        self.body_mat[:] = self._body_mat.numpy()
        bad_state = ~((np.abs(self.qpos) <= _MAXVAL).all(axis=1) & (np.abs(self.qvel) <= _MAXVAL).all(axis=1))
        self.unstable |= bad_state | (d.overflow.numpy() & _UNSTABLE_OVERFLOWS != 0)

    # -- state ------------------------------------------------------------------
    def set_state(self, i: int, qpos: np.ndarray, ctrl: np.ndarray, mocap_pos: np.ndarray | None = None) -> None:
        """Start world ``i`` afresh at rest in configuration ``qpos``. The Warp world is reset at the
        next ``step`` (all worlds reset since the last one in one pass); the face reports it now,
        from the same forward pass in C MuJoCo."""
        if not np.isfinite(qpos).all():  # C MuJoCo's forward pass below would crash on it
            raise ValueError(f"world {i}: qpos has non-finite entries at {np.flatnonzero(~np.isfinite(qpos)).tolist()}")
        model, data = self.models[i], self._scratch
        if self._own_models:
            self._write_model_row(i)
        mujoco.mj_resetData(model, data)
        data.qpos[:] = qpos
        data.ctrl[:] = ctrl
        if mocap_pos is not None:
            data.mocap_pos[:] = mocap_pos
        mujoco.mj_forward(model, data)
        self._stage(i, data)
        self.unstable[i] = False
        self.qpos[i] = data.qpos
        self.qvel[i] = data.qvel
        self.ctrl[i] = data.ctrl
        self.mocap_pos[i] = data.mocap_pos
        self.site_pos[i] = data.site_xpos[self._site_id]
        self.site_mat[i] = data.site_xmat[self._site_id].reshape(3, 3)
        mujoco.mj_jacSite(model, data, self.site_jac[i, :3], self.site_jac[i, 3:], self._site_id)
        self.body_mat[i] = data.xmat[self._body_ids].reshape(-1, 3, 3)

    def _write_model_row(self, i: int) -> None:
        for name in PER_WORLD_FIELDS:
            field = getattr(self._wmodel, name)
            # C MuJoCo's row as the Warp row's scalars (a vec3 field's row is [n, 3]; geom_aabb's [n, 2, 3]).
            row = np.asarray(getattr(self.models[i], name), dtype=np.float32).reshape(
                1, *field.shape[1:], *getattr(field.dtype, "_shape_", ())
            )
            if self.device.is_cpu:
                field.numpy()[i : i + 1] = row
            else:
                field[i : i + 1].assign(row)

    def _stage(self, i: int, data: mujoco.MjData) -> None:
        for staged, value in (
            (self._staged_qpos, data.qpos),
            (self._staged_mocap_pos, data.mocap_pos),
        ):
            if self.device.is_cpu:
                staged.numpy()[i] = value
            else:
                staged[i : i + 1].assign(np.asarray(value, dtype=np.float32)[None])
        self._pending[i] = True

    # -- rendering ----------------------------------------------------------------
    def render(self, i: int = 0, camera: str = "front", width: int = 480, height: int = 360) -> np.ndarray:
        """RGB frame ``[height, width, 3]`` (uint8) of world ``i`` from ``camera``, drawn by C MuJoCo's
        renderer from the world's state."""
        return self._renderers.frame(self.datas[i], camera, width, height)

    def close(self) -> None:
        self._renderers.close()
