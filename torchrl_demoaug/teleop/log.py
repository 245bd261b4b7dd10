"""The raw teleop stream as a timestamped JSONL log, and its deterministic replay into a recorder.

- line 1, the header: ``format``, ``version``, ``task``, ``seed``, ``device``,
  ``mapping`` (mapping.Mapping.as_dict) and ``started`` (UTC, ISO 8601);
- one line per message as it arrived: ``{"tick": k, "t": s, "raw": text}``:
  ``k`` is the recorder tick that consumed it, ``t`` the seconds since the
  session began, ``raw`` the message exactly as received (malformed ones
  too, so that the replay drops and counts them the same way); a binary
  frame is stored as ``{"tick", "t", "binary": base64}``;
- the last line: ``{"end": n_ticks, "reason": why the session ended}``.

The recorder is a pure function of its header and of which messages each
tick consumed, so replaying a log rebuilds the recording bit for bit.
"""

from __future__ import annotations

import base64
import json
from collections import defaultdict
from datetime import datetime, timezone
from pathlib import Path

from torchrl_demoaug.demos.format import DemoFormatError, read_lines
from torchrl_demoaug.teleop.mapping import Mapping
from torchrl_demoaug.teleop.recorder import DemoRecorder

LOG_FORMAT = "torchrl_demoaug.teleop_log"
LOG_VERSION = 1


class TeleopLog:
    """Appends one line per message, flushed at once: a crash keeps everything up to it."""

    def __init__(self, path: str | Path, recorder: DemoRecorder):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.file = self.path.open("w", encoding="utf-8")
        self.header = {
            "format": LOG_FORMAT,
            "version": LOG_VERSION,
            "task": recorder.task,
            "seed": recorder.seed,
            "device": recorder.device,
            "mapping": recorder.mapping.as_dict(),
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        }
        self._write(self.header)

    def _write(self, entry: dict) -> None:
        self.file.write(json.dumps(entry) + "\n")
        self.file.flush()

    def message(self, tick: int, t: float, raw: str | bytes) -> None:
        if isinstance(raw, bytes):
            self._write({"tick": tick, "t": round(t, 6), "binary": base64.b64encode(raw).decode("ascii")})
        else:
            self._write({"tick": tick, "t": round(t, 6), "raw": raw})

    def end(self, ticks: int, reason: str) -> None:
        self._write({"end": ticks, "reason": reason})
        self.file.close()


def read_log(path: str | Path) -> tuple[dict, dict[int, list[str | bytes]], int, str]:
    """``(header, raw messages by tick, number of ticks, end reason)``; ``DemoFormatError`` naming the line."""
    path = Path(path)
    lines = read_lines(path)
    entries = []
    for number, text in enumerate(lines, start=1):
        try:
            entries.append(json.loads(text))
        except ValueError as error:
            raise DemoFormatError(path, f"not valid JSON ({error})", number) from None
    if not entries or not isinstance(entries[0], dict) or entries[0].get("format") != LOG_FORMAT:
        raise DemoFormatError(path, f"not a teleop log (line 1 must be a {LOG_FORMAT!r} header)", 1)
    header = entries[0]
    if header.get("version") != LOG_VERSION:
        raise DemoFormatError(path, f"unsupported log version {header.get('version')!r} (this code reads 1)", 1)
    by_tick: dict[int, list[str | bytes]] = defaultdict(list)
    ticks, reason = 0, "the log ends without an end line (the session was killed)"
    for number, entry in enumerate(entries[1:], start=2):
        if isinstance(entry, dict) and isinstance(entry.get("end"), int):
            ticks, reason = entry["end"], str(entry.get("reason", ""))
            break
        if not isinstance(entry, dict) or not isinstance(entry.get("tick"), int) or entry["tick"] < 0:
            raise DemoFormatError(path, "a message line needs a non-negative integer 'tick'", number)
        if isinstance(entry.get("raw"), str):
            by_tick[entry["tick"]].append(entry["raw"])
        elif isinstance(entry.get("binary"), str):
            by_tick[entry["tick"]].append(base64.b64decode(entry["binary"]))
        else:
            raise DemoFormatError(path, "a message line needs 'raw' (text) or 'binary' (base64)", number)
        ticks = max(ticks, entry["tick"] + 1)
    return header, by_tick, ticks, reason


def replay(path: str | Path) -> DemoRecorder:
    """A new recorder fed the logged messages tick by tick: the session as it was recorded."""
    header, by_tick, ticks, _ = read_log(path)
    try:
        recorder = DemoRecorder(header["task"], Mapping.from_dict(header["mapping"]), header["seed"], header["device"])
    except (KeyError, TypeError, ValueError) as error:
        raise DemoFormatError(path, f"the header cannot configure a recorder ({error!r})", 1) from None
    for tick in range(ticks):
        recorder.tick(by_tick.get(tick, []))
    return recorder
