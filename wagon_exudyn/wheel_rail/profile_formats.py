"""Text formats engineers exchange wheel and rail profiles in: SIMPACK ``.prw``/``.prr`` and MiniProf ``.ban``.

This module only turns text into point lists and back; :mod:`wagon_exudyn.wheel_rail.profiles` turns the points into a
:class:`~wagon_exudyn.wheel_rail.profiles.Profile` in the project's frame.

Coordinates as the formats hold them (all in millimetres unless the file says otherwise):

- SIMPACK, after the file's own processing options (shift, bounds, mirroring, inversion, unit factor) are
  applied: ``y`` lateral, positive towards the field side (away from the track centre; the flange and the
  rail's gauge side are at negative ``y``), ``z`` vertical, positive *downwards*. Wheels are listed from the
  field side to the flange (descending ``y``), rails from the gauge side to the field side (ascending ``y``).
  This is what the Manchester contact benchmark files hold (``MBench_S1002_v3.prw`` has its flange back at
  ``y = -70`` mm once ``mirror.y`` is applied).
- MiniProf ``.ban`` (rail): ``X`` lateral, positive towards the *gauge* side, ``Y`` vertical, positive
  downwards, as in the benchmark's ``MBench_UIC60_v3.ban``, which holds the same rail as its ``.prr`` with
  ``X = -y``.
"""
from __future__ import annotations

import math
import re

import numpy as np

from ltd_core.errors import ModelError

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_POINT_LINE = re.compile(rf"^\s*({_NUMBER})[\s,;]+({_NUMBER})(?:[\s,;]+({_NUMBER}))?\s*$")


def _parse_value(text: str):
    """A SIMPACK keyword value: a quoted string, an integer or a float."""
    text = text.strip()
    if text.startswith("'") or text.startswith('"'):
        return text.strip("'\"")
    try:
        return int(text)
    except ValueError:
        return float(text)


def parse_simpack(text: str, source: str) -> dict:
    """Parse a SIMPACK profile file (``.prw`` or ``.prr``).

    Parameters
    ----------
    text : str
        The file's content.
    source : str
        The file name, used in error messages.

    Returns
    -------
    dict
        ``y``, ``z`` (numpy arrays, metres, processed as described in the module docstring, in file order),
        ``kind`` (``"wheel"`` or ``"rail"`` from the header's ``type``, or ``None`` if absent) and
        ``comment``.
    """
    section = []
    settings: dict = {}
    header: dict = {}
    points = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("!", 1)[0].strip()
        if not line:
            continue
        low = line.lower()
        if low.endswith(".begin") and "=" not in line:
            section.append(low[: -len(".begin")])
            continue
        if low.endswith(".end") and "=" not in line:
            name = low[: -len(".end")]
            if not section or section[-1] != name:
                raise ModelError(f"{source}: line {lineno}: '{line}' closes a section that was not opened; "
                                 f"the SIMPACK sections must nest (header, spline, point)")
            section.pop()
            continue
        if section and section[-1] == "point":
            match = _POINT_LINE.match(line)
            if not match:
                raise ModelError(f"{source}: line {lineno}: '{line}' is not a profile point; "
                                 f"a point line holds y, z and an optional weight")
            points.append((float(match.group(1)), float(match.group(2))))
            continue
        if "=" in line:
            key, value = line.split("=", 1)
            target = header if section and section[-1] == "header" else settings
            try:
                target[key.strip().lower()] = _parse_value(value)
            except ValueError:
                raise ModelError(f"{source}: line {lineno}: the value of '{key.strip()}' is '{value.strip()}', "
                                 f"which is neither a number nor a quoted string") from None
            continue
        raise ModelError(f"{source}: line {lineno}: '{line}' is neither a keyword, a section nor a point; "
                         f"this does not look like a SIMPACK profile")
    if section:
        raise ModelError(f"{source}: section '{section[-1]}' is not closed; the file is truncated")
    if not points:
        raise ModelError(f"{source}: no profile points between point.begin and point.end")

    pts = np.asarray(points, dtype=float)
    length_factor = float(settings.get("units.len.f", 1.0e3))
    if not length_factor > 0:
        raise ModelError(f"{source}: units.len.f = {length_factor} is not allowed; it must be > 0")
    if float(settings.get("rotate", 0.0)) != 0.0:
        raise ModelError(f"{source}: rotate = {settings['rotate']} is not supported; only 0 is allowed "
                         f"(rotate the profile with the rail inclination instead)")
    # SIMPACK applies its processing options in the order they are numbered in its files.
    min_dist = float(settings.get("point.dist.min", 0.0))
    if min_dist > 0.0:
        keep = [0]
        for i in range(1, len(pts)):
            if math.hypot(*(pts[i] - pts[keep[-1]])) >= min_dist:
                keep.append(i)
        pts = pts[keep]
    pts = pts + [float(settings.get("shift.y", 0.0)), float(settings.get("shift.z", 0.0))]
    for axis, name in ((0, "y"), (1, "z")):
        lo = float(settings.get(f"bound.{name}.min", 1.0))
        hi = float(settings.get(f"bound.{name}.max", 0.0))
        if lo < hi:  # SIMPACK's convention: min > max switches the bound off
            pts = pts[(pts[:, axis] >= lo) & (pts[:, axis] <= hi)]
    if int(settings.get("mirror.y", 0)) == 1:
        pts[:, 0] = -pts[:, 0]
    if int(settings.get("mirror.z", 0)) == 1:
        pts[:, 1] = -pts[:, 1]
    if int(settings.get("inversion", 0)) == 1:
        pts = pts[::-1]
    pts = pts / length_factor

    kind = None
    if "type" in header:
        kinds = {0: "rail", 1: "wheel"}
        if header["type"] not in kinds:
            raise ModelError(f"{source}: header type = {header['type']} is not allowed; "
                             f"it must be 0 (rail) or 1 (wheel)")
        kind = kinds[header["type"]]
    return {"y": pts[:, 0].copy(), "z": pts[:, 1].copy(), "kind": kind,
            "comment": str(settings.get("comment", ""))}


def format_simpack(y: np.ndarray, z_down: np.ndarray, kind: str, comment: str = "") -> str:
    """Write points (metres; ``y`` towards the field side, ``z`` downwards) as a SIMPACK profile file.

    Wheels are written from the field side to the flange, rails from the gauge side to the field side, in
    millimetres, with no processing options (no shift, mirroring or inversion).
    """
    order = np.argsort(y)
    if kind == "wheel":
        order = order[::-1]
    comment = comment.replace("'", "")
    lines = [
        "! SIMPACK rail-wheel profile written by wagon_exudyn",
        "  header.begin",
        "    version       =  1",
        f"    type          =  {1 if kind == 'wheel' else 0}                       ! 0=rail profile, 1=wheel profile",
        "  header.end",
        "  spline.begin",
        "    approx.smooth  = +0.000000000000000e+00",
        f"    comment        = '{comment}'",
        "    shift.y        = +0.000000000000000e+00",
        "    shift.z        = +0.000000000000000e+00",
        "    rotate         = +0.000000000000000e+00",
        "    mirror.y       =  0",
        "    mirror.z       =  0",
        "    inversion      =  0",
        "    units.len.f    = +1.000000000000000e+03   ! lengths in mm",
        "    units.ang.f    = +1.000000000000000e+00",
        "    point.begin",
    ]
    lines += [f"{1e3 * y[i]:+.15e}  {1e3 * z_down[i]:+.15e}" for i in order]
    lines += ["    point.end", "  spline.end", ""]
    return "\n".join(lines)


def parse_miniprof(text: str, source: str) -> dict:
    """Parse a MiniProf profile file (``.ban``).

    Returns
    -------
    dict
        ``x``, ``y`` (numpy arrays, metres, as in the file: ``x`` towards the gauge side, ``y`` downwards)
        and the header fields as strings.
    """
    fields: dict = {}
    points = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        # A leading double quote marks a point joined to the previous one; it carries no coordinate.
        body = line.lstrip('"').strip()
        match = _POINT_LINE.match(body)
        if match:
            points.append((float(match.group(1)), float(match.group(2))))
            continue
        if "=" in line and not points:
            key, value = line.split("=", 1)
            fields[key.strip()] = value.strip()
            continue
        if "=" in line:
            raise ModelError(f"{source}: line {lineno}: keyword '{line}' after the profile points; "
                             f"a MiniProf file holds its header before its points")
        raise ModelError(f"{source}: line {lineno}: '{line}' is neither a header field nor a point; "
                         f"this does not look like a MiniProf profile")
    if not points:
        raise ModelError(f"{source}: no profile points found")
    columns = fields.get("ColumnDef", "X,Y").replace(" ", "").upper()
    if columns not in ("X,Y", "X,Y,"):
        raise ModelError(f"{source}: ColumnDef={fields.get('ColumnDef')} is not supported; only X,Y is allowed")
    if "XYPoints" in fields:
        try:
            declared = int(fields["XYPoints"])
        except ValueError:
            raise ModelError(f"{source}: XYPoints={fields['XYPoints']} is not an integer") from None
        if declared != len(points):
            raise ModelError(f"{source}: XYPoints={declared} but the file holds {len(points)} points; "
                             f"the file is truncated or corrupt")
    pts = np.asarray(points, dtype=float) / 1e3
    return {"x": pts[:, 0].copy(), "y": pts[:, 1].copy(), "fields": fields}


def format_miniprof(x: np.ndarray, y_down: np.ndarray, name: str) -> str:
    """Write points (metres; ``x`` towards the gauge side, ``y`` downwards) as a MiniProf ``.ban`` file."""
    header = [f"Filename={name}", "ProgramName=wagon_exudyn", f"XYPoints={len(x)}", "XOffset=0.0000",
              "YOffset=0.0000", "ColumnDef=X,Y", ""]
    body = []
    for i in range(len(x)):
        mark = " " if i == 0 else '"'
        body.append(f"{mark}{1e3 * x[i]:+.15e}\t{1e3 * y_down[i]:+.15e}")
    return "\n".join(header + body) + "\n"
