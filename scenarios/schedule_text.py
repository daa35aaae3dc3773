"""Write a notch schedule into a scenario file, keeping the rest of the file (and its comments) as it is.

The file is edited as TOML (tomlkit keeps every comment, blank line and layout it does not touch), never as
text, and the result is read back before it is written: it must parse, hold the new schedule and every other
value unchanged, or the file is left as it was.
"""
from __future__ import annotations

import os
import tomllib
from pathlib import Path

import tomlkit
from tomlkit.exceptions import TOMLKitError

from scenarios.loader import read_toml
from scenarios.schema import ScenarioError


def _time_text(t) -> str:
    """A schedule time as TOML: whole seconds without a fraction, others exactly (the shortest repr)."""
    t = float(t)
    return str(int(t)) if t.is_integer() else repr(t)


def format_schedule(schedule, per_line: int = 8) -> str:
    """TOML text ``schedule = [[t_s, notch], ...]`` of a NotchSchedule, a few moves per line."""
    pairs = [f"[{_time_text(t)}, {int(n)}]" for t, n in zip(schedule.times, schedule.notches)]
    if not pairs:
        return "schedule = []"
    lines = [", ".join(pairs[i:i + per_line]) for i in range(0, len(pairs), per_line)]
    return "schedule = [\n  " + ",\n  ".join(lines) + ",\n]"


def check_schedule_target(path) -> dict:
    """Check that ``path`` is a writable TOML file with a ``[driver]`` table; return its tables.

    Called before a schedule is derived (which takes a while), so that a wrong target fails at once.
    """
    path = Path(path)
    if not path.exists():
        raise ScenarioError(f"{path}: does not exist; the schedule is written into an existing scenario file "
                            "with a [driver] table")
    if path.is_dir():
        raise ScenarioError(f"{path}: is a directory; the schedule is written into a scenario file (.toml)")
    data = read_toml(path)
    if not isinstance(data.get("driver"), dict):
        raise ScenarioError(f"{path}: has no [driver] table to write the schedule into")
    if not os.access(path, os.W_OK):
        raise ScenarioError(f"{path}: is not writable")
    return data


def write_schedule(path, schedule) -> None:
    """Set the ``schedule`` of the ``[driver]`` table of a TOML file (added at the table's end if missing)."""
    path = Path(path)
    data = check_schedule_target(path)
    try:
        doc = tomlkit.parse(path.read_text(encoding="utf-8"))
        doc["driver"]["schedule"] = tomlkit.parse(format_schedule(schedule))["schedule"]
        text = tomlkit.dumps(doc)
    except TOMLKitError as exc:
        raise ScenarioError(f"{path}: the schedule could not be written into it ({exc}); the file is unchanged") from None
    # The edited file must read back as the old one with the new schedule and nothing else changed.
    expected = dict(data, driver=dict(data["driver"], schedule=[[t, n] for t, n in zip(schedule.times,
                                                                                       schedule.notches)]))
    try:
        back = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        back = None
    if back != expected:
        raise ScenarioError(f"{path}: writing the schedule would change more than [driver].schedule; the file is "
                            "unchanged")
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot be written ({exc.strerror})") from None

