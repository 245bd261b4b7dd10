"""The recorder: teleop messages in, a demonstration out, with the sim driven at its own rate.

Each ``tick`` consumes the messages that arrived since the last one (in
order: button presses are edges between consecutive messages), maps the last
controller pose to an end-effector target (mapping.py), and steps the sim one
control step with the augmenter's proportional controller toward it. The
recording starts at the first message with the clutch held (idle time before
it is not part of the demonstration) and ends on the finish button. Every
tick after the start records one waypoint: the end effector and the gripper
width as the sim measured them, evenly spaced at the sim rate.
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.demos.format import REQUIRED_SEGMENTS, Demonstration
from torchrl_demoaug.demos.tracking import Tracking, track
from torchrl_demoaug.envs.core import CONTROL_PERIOD, TaskSimulation
from torchrl_demoaug.envs.layout import ee_position_and_width
from torchrl_demoaug.robot import ACTION_DIM
from torchrl_demoaug.tasks import make_task
from torchrl_demoaug.teleop.geometry import DECIMALS, PageGeometry
from torchrl_demoaug.teleop.mapping import Clutch, Mapping, gripper_width
from torchrl_demoaug.teleop.messages import MessageStats, TeleopMessage

# The page shows the last dropped message's reason in one line; a hostile peer's long one must not make the
# scene outgrow the message cap.
SHOWN_ERROR_CHARACTERS = 160


class DemoRecorder:
    """One recording session of ``task`` in a one-world sim seeded with ``seed`` (which fixes the scene)."""

    def __init__(self, task: str, mapping: Mapping, seed: int = 0, device: str = ""):
        if task not in REQUIRED_SEGMENTS:
            raise ValueError(f"demonstrations are recorded for {', '.join(REQUIRED_SEGMENTS)}; got task {task!r}")
        self.task = task
        self.mapping = mapping
        self.seed = seed
        self.device = device
        self.gains = Tracking().gains  # the hand is tracked as augmentation tracks a path
        # One physics thread: the same messages then always give the same demonstration (replay.py relies on it).
        self.sim = TaskSimulation(make_task(task), num_worlds=1, seed=seed, num_threads=1)
        self.geometry = PageGeometry(self.sim.worlds.models[0])
        self.obs = self.sim.observe()
        self.object_starts = self.sim.object_positions()[0].copy()
        self.goals = self.sim.goals[0].copy()
        self.required_segments = REQUIRED_SEGMENTS[task]
        self.target = self._measured()
        self.clutch = Clutch()
        self.buttons: frozenset[str] = frozenset()
        self.stats = MessageStats()
        self.waypoints: list[list[float]] = []
        self.segments: dict[str, int] = {}
        self.ignored_marks = 0
        self.ticks = 0
        self.finished = False

    @property
    def recording(self) -> bool:
        return bool(self.waypoints)

    @property
    def next_segment(self) -> str | None:
        pending = [s for s in self.required_segments if s not in self.segments]
        return pending[0] if pending else None

    def _measured(self) -> np.ndarray:
        """[ee x, y, z, gripper width] as the sim measures them now."""
        return ee_position_and_width(self.obs.observation[0].astype(np.float64))

    # -- input --------------------------------------------------------------------
    def tick(self, raw_messages: list[str | bytes]) -> None:
        """Consume one batch of raw messages, then (unless finished) step the sim once and record."""
        self.ticks += 1
        for raw in raw_messages:
            message = self.stats.parse(raw)
            if message is not None and not self.finished:
                self._apply(message)
        if self.finished:
            return
        action = track(self.target[None], self.obs.observation, np.zeros((1, ACTION_DIM)), self.gains)
        result = self.sim.step(action)
        if result.unstable[0]:
            raise RuntimeError(f"the simulation became unstable at tick {self.ticks}; the recording is lost")
        self.obs = result.obs
        if self.recording:
            self.waypoints.append(self._measured().tolist())

    def _apply(self, message: TeleopMessage) -> None:
        pressed = message.buttons - self.buttons
        self.buttons = message.buttons
        held = "clutch" in message.buttons
        self.clutch, position = self.mapping.step(self.clutch, held, message.pos, self.target[:3])
        self.target = np.concatenate([position, [gripper_width(message.grip)]])
        if held and not self.recording:
            self.waypoints.append(self._measured().tolist())
        if "mark" in pressed:
            self._mark()
        if "finish" in pressed:
            self.finished = True

    def _mark(self) -> None:
        name = self.next_segment
        if name is None or not self.recording:  # nothing left to mark, or nothing recorded yet
            self.ignored_marks += 1
            return
        self.segments[name] = len(self.waypoints) - 1

    # -- output -------------------------------------------------------------------
    def demonstration(self, source: dict | None = None) -> Demonstration:
        """The recording as a Demonstration; ``ValueError`` saying what the user has to do when it is unusable."""
        if len(self.waypoints) < 2:
            raise ValueError(
                f"the recording has {len(self.waypoints)} waypoint(s): hold the clutch and move before finishing"
            )
        if self.next_segment is not None:
            raise ValueError(
                f"task {self.task!r} needs the segment marker {self.next_segment!r}: press mark at that point"
            )
        return Demonstration(
            task=self.task,
            waypoints=np.array(self.waypoints),
            object_starts=self.object_starts,
            goals=self.goals,
            segments=self.segments,
            source={
                "kind": "teleoperation",
                "device": self.device,
                "seed": self.seed,
                "sim_rate_hz": round(1.0 / self.control_period, 6),
                "mapping": self.mapping.as_dict(),
                "messages": self.stats.as_dict(),
                "ignored_marks": self.ignored_marks,
                **(source or {}),
            },
        )

    @property
    def control_period(self) -> float:
        """Seconds of simulated time per tick."""
        return CONTROL_PERIOD

    def hello(self) -> dict:
        """What a viewer needs once: the geometry of the model (geometry.py) and the device calibration."""
        return {
            "type": "hello",
            "task": self.task,
            "calibration": np.asarray(self.mapping.rotation).tolist(),
            "geoms": self.geometry.descriptions,
            "required_segments": list(self.required_segments),
            "sim_rate_hz": round(1.0 / self.control_period, 6),
        }

    def scene(self) -> dict:
        """The poses a viewer draws this tick (``geoms``: one per hello geom), and the counters it shows."""
        measured = np.round(self._measured(), DECIMALS)
        messages = self.stats.as_dict()
        messages["last_error"] = messages["last_error"][:SHOWN_ERROR_CHARACTERS]
        return {
            "type": "scene",
            "tick": self.ticks,
            "geoms": self.geometry.poses(self.sim.worlds.datas[0]),
            "ee": measured[:3].tolist(),
            "width": float(measured[3]),
            "target": np.round(self.target[:3], DECIMALS).tolist(),
            "clutch": self.clutch.engaged,
            "recording": self.recording,
            "waypoints": len(self.waypoints),
            "segments": self.segments,
            "next_segment": self.next_segment,
            "finished": self.finished,
            "messages": messages,
        }
