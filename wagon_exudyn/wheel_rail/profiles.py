"""Wheel and rail profiles: the S1002 and UIC60 generators, and readers and writers for profile files.

The profile frame
-----------------
Every :class:`Profile` is a curve ``z(y)`` in its own frame, in metres:

- ``y`` lateral, positive towards the **field side** (away from the track centre). A wheel's flange and a
  rail's gauge side are therefore at negative ``y``. The same profile serves the left and the right wheel
  (the contact code mirrors it).
- ``z`` vertical, positive **up**.
- Wheel origin: the nominal rolling point (taping line), 70 mm from the flange back for EN 13715 profiles
  (``flange_back_y = -0.070``), at ``z = 0``. The wheel radius at ``y`` is ``r0 - z(y)``, so the flange tip
  of S1002 is at ``z = -0.028``.
- Rail origin: for :func:`uic60`, the crown (the top of the rail on its centre line) of the upright rail; a
  profile generated with an inclination is rotated about that point. A rail read from a file keeps the file's
  origin (the Manchester benchmark rail has its origin at its highest point and is already inclined 1:40, so
  use it with ``rail_inclination=0``).

``y`` must increase strictly along the profile (``z(y)`` is single-valued); readers reverse files that list
their points the other way.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

import numpy as np

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail import profile_formats

#: Lateral coordinate of the flange back in EN 13715 wheel profiles (the taping line is 70 mm from it), m.
EN13715_FLANGE_BACK_Y = -0.070

_MIN_POINTS = 10
_MIN_WIDTH = {"wheel": 0.080, "rail": 0.040}  # m: narrower profiles cannot hold a tread and a flange / a head


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail profile ``z(y)`` in the profile frame described in the module docstring.

    Parameters
    ----------
    y, z : array_like
        Lateral and vertical coordinates, m; ``y`` strictly increasing.
    kind : {"wheel", "rail"}
    name : str
        A label for plots and messages.
    flange_back_y : float, optional
        Wheels only: lateral coordinate of the flange back (inner face of the wheel), m. Default -0.070 m
        (EN 13715 and SIMPACK convention).
    inclination : float
        Rails only: the inclination already built into the points (tan of the angle, e.g. 1/40), for
        information; the contact code applies its own ``rail_inclination`` on top.
    """

    y: np.ndarray
    z: np.ndarray
    kind: str
    name: str = ""
    flange_back_y: float | None = None
    inclination: float = 0.0

    def __post_init__(self):
        label = f"Profile '{self.name}'" if self.name else "Profile"
        if self.kind not in ("wheel", "rail"):
            raise ModelError(f"{label}.kind: '{self.kind}' is not allowed; it must be 'wheel' or 'rail'")
        y = np.array(self.y, dtype=float).ravel()
        z = np.array(self.z, dtype=float).ravel()
        if y.shape != z.shape:
            raise ModelError(f"{label}: y has {y.size} points and z {z.size}; they must have the same length")
        if y.size < _MIN_POINTS:
            raise ModelError(f"{label}: {y.size} points is not allowed; a profile needs at least {_MIN_POINTS}")
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise ModelError(f"{label}: the coordinates contain NaN or infinite values")
        steps = np.diff(y)
        if np.any(steps <= 0.0):
            i = int(np.argmax(steps <= 0.0))
            raise ModelError(f"{label}.y: not monotone at point {i + 1}: y goes from {y[i]:.6g} m to "
                             f"{y[i + 1]:.6g} m; y must increase strictly along the profile "
                             f"(a profile that folds back over itself cannot be used)")
        width = y[-1] - y[0]
        if width > 1.0:
            raise ModelError(f"{label}: width {width:.4g} m is not allowed; it must be < 1 m "
                             f"(are the coordinates in millimetres instead of metres?)")
        if width < _MIN_WIDTH[self.kind]:
            raise ModelError(f"{label}: width {1e3 * width:.1f} mm is too short to cover the contact zone; "
                             f"a {self.kind} profile must span at least {1e3 * _MIN_WIDTH[self.kind]:.0f} mm")
        fb = self.flange_back_y
        if self.kind == "wheel":
            fb = EN13715_FLANGE_BACK_Y if fb is None else float(fb)
            # The flange tip lies about 15 mm from the flange back on standard wheels: the profile must reach it.
            if y[0] > fb + 0.015:
                raise ModelError(f"{label}: the wheel profile starts at y = {1e3 * y[0]:.1f} mm, which misses "
                                 f"the flange; it must start at or below flange_back_y + 15 mm = "
                                 f"{1e3 * (fb + 0.015):.1f} mm")
            if y[-1] < 0.020:
                raise ModelError(f"{label}: the wheel profile ends at y = {1e3 * y[-1]:.1f} mm, which is too "
                                 f"short to cover the tread; it must reach at least 20 mm beyond the taping line")
        elif fb is not None:
            raise ModelError(f"{label}.flange_back_y: {fb} is not allowed for a rail; leave it None")
        y.setflags(write=False)
        z.setflags(write=False)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "flange_back_y", fb)

    def __repr__(self):
        return (f"Profile({self.kind} '{self.name}', {self.y.size} points, "
                f"y {1e3 * self.y[0]:.1f}..{1e3 * self.y[-1]:.1f} mm)")


# --------------------------------------------------------------------------------------------------------------
# S1002 (EN 13715)
# --------------------------------------------------------------------------------------------------------------
# The standard defines S1002 in its own coordinates: s (mm) lateral from the taping line, negative towards the
# flange, and f(s) (mm) positive downwards (towards larger radius). Sections from the field side to the flange
# back: A line, B polynomial of degree 8, C polynomial of degree 7, D arc R13, E line (the 70 deg flange flank),
# F arc R20, G arc R12 (the flange tip), H arc R20.5 (the flange back). The coefficients are those published in
# the standard; the section bounds are its tangency points.
_S1002_BOUNDS = (-70.0, -62.764705882, -49.662510381, -39.764473993, -38.426669071, -35.0, -26.0, 32.15796, 60.0)
_S1002_B = (0.0, -3.358537058e-02, 1.565681624e-03, -2.810427944e-05, 5.844240864e-08, -1.562379023e-08,
            5.309217349e-15, -5.957839843e-12, 2.646656573e-13)
_S1002_C = (-4.320221063e+03, -1.038384026e+03, -1.065501873e+02, -6.051367875, -2.054332446e-01,
            -4.169739389e-03, -4.687195829e-05, -2.252755540e-07)


def s1002_height(s_mm: np.ndarray) -> np.ndarray:
    """The S1002 profile function f(s) of EN 13715, in its own units and signs.

    Parameters
    ----------
    s_mm : array_like
        Lateral coordinate, mm, from the taping line, negative towards the flange; -70 <= s <= 60.

    Returns
    -------
    numpy.ndarray
        f(s), mm, positive downwards (the flange tip is at f = 28 mm).
    """
    s = np.asarray(s_mm, dtype=float)
    if np.any(s < -70.0 - 1e-9) or np.any(s > 60.0 + 1e-9):
        raise ModelError(f"s1002_height: s from {s.min():.3f} to {s.max():.3f} mm is not allowed; "
                         f"S1002 is defined for -70 <= s <= 60 mm")
    b = _S1002_BOUNDS
    conditions = [s < b[1], s < b[2], s < b[3], s < b[4], s < b[5], s < b[6], s < b[7]]
    with np.errstate(invalid="ignore"):
        values = [
            9.519259302 + np.sqrt(np.maximum(20.5 ** 2 - (s + 49.5) ** 2, 0.0)),     # H, flange back
            16.0 + np.sqrt(np.maximum(12.0 ** 2 - (s + 55.0) ** 2, 0.0)),            # G, flange tip
            8.834924130 + np.sqrt(np.maximum(20.0 ** 2 - (s + 58.558326413) ** 2, 0.0)),  # F
            -93.576667419 - 2.747477419 * s,                                          # E, flange flank
            16.446 - np.sqrt(np.maximum(13.0 ** 2 - (s + 26.210665) ** 2, 0.0)),     # D, flange root
            np.polynomial.polynomial.polyval(s, _S1002_C),                            # C
            np.polynomial.polynomial.polyval(s, _S1002_B),                            # B, tread
        ]
    return np.select(conditions, values, default=1.364323640 - 0.066666667 * s)   # A, field side


def s1002(spacing: float = 1e-4) -> Profile:
    """The S1002 wheel profile of EN 13715, sampled in the profile frame.

    Parameters
    ----------
    spacing : float
        Lateral spacing of the samples, m (the section bounds are always included).

    Returns
    -------
    Profile
        A wheel profile from the flange back (y = -70 mm) to the field side (y = +60 mm).
    """
    if not 1e-6 <= spacing <= 1e-3:
        raise ModelError(f"s1002.spacing: {spacing} m is not allowed; it must be between 1e-6 and 1e-3 m")
    s = np.unique(np.concatenate([np.arange(-70.0, 60.0, 1e3 * spacing), _S1002_BOUNDS]))
    # Near the flange back the profile turns vertical: sample it finely so that z(y) stays well resolved.
    s = np.unique(np.concatenate([s, -70.0 + np.geomspace(1e-4, 1.0, 40)]))
    s = s[np.r_[True, np.diff(s) > 1e-6]]   # the three sets share some abscissae up to rounding
    return Profile(y=s / 1e3, z=-s1002_height(s) / 1e3, kind="wheel", name="S1002",
                   flange_back_y=EN13715_FLANGE_BACK_Y)


# --------------------------------------------------------------------------------------------------------------
# UIC60 (60E1, EN 13674-1)
# --------------------------------------------------------------------------------------------------------------
# Head of the 60E1 rail, symmetric about its centre line (values in mm, upright rail, z up from the crown):
# arc R300 centred 300 mm below the crown out to |y| = 20.456/2, arc R80 tangent to it out to |y| = 52.053/2,
# arc R13 tangent to that until its tangent leans 1:20 from the vertical, the 1:20 head flank, an R3 fillet and
# the underside of the head, which falls 1:2.75 towards the web and passes 51 mm below the crown on the centre line.
_UIC60_R = (300.0, 80.0, 13.0, 3.0)
_UIC60_Y1, _UIC60_Y2 = 20.456 / 2.0, 52.053 / 2.0
_UIC60_FLANK = 20.0        # flank slope: 1 lateral per 20 vertical
_UIC60_UNDERSIDE = (2.75, 51.0)


def _uic60_half_head(n_per_mm: float) -> list[np.ndarray]:
    """Segments (mm, z up) of the field-side half of the upright 60E1 head, from the crown outwards."""
    r1, r2, r3, r4 = _UIC60_R
    c1 = np.array([0.0, -r1])
    a1 = np.arcsin(_UIC60_Y1 / r1)
    p1 = c1 + r1 * np.array([np.sin(a1), np.cos(a1)])
    c2 = p1 - r2 * (p1 - c1) / r1
    a2 = np.arcsin((_UIC60_Y2 - c2[0]) / r2)
    p2 = c2 + r2 * np.array([np.sin(a2), np.cos(a2)])
    c3 = p2 - r3 * (p2 - c2) / r2
    out_normal = np.array([_UIC60_FLANK, 1.0]) / np.hypot(_UIC60_FLANK, 1.0)   # outward normal of the flank
    a3 = np.arctan2(out_normal[0], out_normal[1])
    p3 = c3 + r3 * out_normal
    # R3 fillet between the flank and the underside line z = -51 + y/2.75: its centre lies 3 mm inside both.
    m1 = -out_normal
    d2 = np.array([_UIC60_UNDERSIDE[0], 1.0]) / np.hypot(_UIC60_UNDERSIDE[0], 1.0)
    m2 = np.array([-d2[1], d2[0]])
    q = np.array([0.0, -_UIC60_UNDERSIDE[1]])
    c4 = np.linalg.solve(np.array([m1, m2]), np.array([r4 + p3 @ m1, r4 + q @ m2]))
    t1, t2 = c4 - r4 * m1, c4 - r4 * m2

    def arc(c, r, a, b):
        n = max(8, int(np.ceil(abs(b - a) * r * n_per_mm)))
        t = np.linspace(a, b, n)
        return np.c_[c[0] + r * np.sin(t), c[1] + r * np.cos(t)]

    def line(p, q_, per_mm=n_per_mm):
        n = max(4, int(np.ceil(np.hypot(*(q_ - p)) * per_mm)))
        s = np.linspace(0.0, 1.0, n)[:, None]
        return p + s * (q_ - p)

    b0 = np.arctan2(-m1[0], -m1[1])
    b1 = np.arctan2(-m2[0], -m2[1])
    return [arc(c1, r1, 0.0, a1), arc(c2, r2, a1, a2), arc(c3, r3, a2, a3), line(p3, t1),
            arc(c4, r4, b0, b1), line(t2, t2 + 3.0 * (q - t2) / np.hypot(*(q - t2)))]


def uic60(inclination: float = 0.0, spacing: float = 1e-4) -> Profile:
    """The UIC60 (60E1, EN 13674-1) rail head profile.

    Parameters
    ----------
    inclination : float
        Inclination to build into the points, as a slope (1/40 for the usual 1:40); the rail tilts towards its
        gauge side (negative ``y``) about the crown. Default 0: upright, for use with the contact code's own
        ``rail_inclination``.
    spacing : float
        Approximate spacing of the samples along the profile, m.

    Returns
    -------
    Profile
        The head from the gauge-side to the field-side point where the profile turns vertical (on the R3
        fillets below the head flanks): the part of the head seen from above.
    """
    if not -0.2 <= inclination <= 0.2:
        raise ModelError(f"uic60.inclination: {inclination} is not allowed; it must be a slope between -0.2 "
                         f"and 0.2 (1/40 = 0.025)")
    if not 1e-6 <= spacing <= 1e-3:
        raise ModelError(f"uic60.spacing: {spacing} m is not allowed; it must be between 1e-6 and 1e-3 m")
    half = np.vstack(_uic60_half_head(n_per_mm=1e-3 / spacing))
    head = np.vstack([(half * [-1.0, 1.0])[::-1], half[1:]]) / 1e3
    head = head[np.r_[True, np.hypot(*np.diff(head, axis=0).T) > 1e-9]]   # segments share their end points
    alpha = np.arctan(inclination)
    c, s = np.cos(alpha), np.sin(alpha)
    # A positive rotation in the (y, z) plane turns the top towards negative y, the gauge side.
    y = c * head[:, 0] - s * head[:, 1]
    z = s * head[:, 0] + c * head[:, 1]
    y, z = monotone_part(y, z)
    return Profile(y=y, z=z, kind="rail", name="UIC60" if inclination == 0 else
                   f"UIC60 1:{1 / inclination:.0f}", inclination=float(inclination))


def monotone_part(y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The part of a curve around its highest point along which ``y`` increases, so that ``z(y)`` is single-valued.

    Used after rotating a profile: the ends of a rail head turn vertical on its fillets, and a rotation pushes
    one of them past the vertical.
    """
    # Walk from the top outwards and stop where the curve folds back.
    top = int(np.argmax(z))
    right = top
    while right + 1 < len(y) and y[right + 1] > y[right]:
        right += 1
    left = top
    while left > 0 and y[left - 1] < y[left]:
        left -= 1
    return y[left:right + 1].copy(), z[left:right + 1].copy()


# --------------------------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------------------------
_FORMATS = {".prw": "SIMPACK wheel", ".prr": "SIMPACK rail", ".ban": "MiniProf rail"}


def _format_of(path: pathlib.Path) -> str:
    ext = path.suffix.lower()
    if ext not in _FORMATS:
        allowed = ", ".join(f"{k} ({v})" for k, v in _FORMATS.items())
        raise ModelError(f"profile file '{path}': extension '{path.suffix}' is not a known profile format; "
                         f"allowed: {allowed}")
    return ext


def read_profile(path, *, name: str | None = None, flange_back_y: float | None = None) -> Profile:
    """Read a wheel or rail profile from a file.

    Parameters
    ----------
    path : str or pathlib.Path
        A SIMPACK wheel (``.prw``) or rail (``.prr``) file, or a MiniProf rail file (``.ban``).
    name : str, optional
        Label of the profile; default the file's stem.
    flange_back_y : float, optional
        Wheels: lateral coordinate of the flange back in the file's frame, m (default -0.070 m, SIMPACK's
        convention).

    Returns
    -------
    Profile
        In the profile frame of this module (SI units, ``z`` up, ``y`` towards the field side).
    """
    path = pathlib.Path(path)
    ext = _format_of(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ModelError(f"profile file '{path}': cannot be read ({exc.strerror})") from None
    name = path.stem if name is None else name
    if ext in (".prw", ".prr"):
        data = profile_formats.parse_simpack(text, str(path))
        kind = "wheel" if ext == ".prw" else "rail"
        if data["kind"] is not None and data["kind"] != kind:
            raise ModelError(f"profile file '{path}': its header says it is a {data['kind']} profile, "
                             f"but the extension '{ext}' is for a {kind} profile")
        y, z = data["y"], -data["z"]
    else:
        data = profile_formats.parse_miniprof(text, str(path))
        kind = "rail"
        y, z = -data["x"], -data["y"]
    if y.size >= 2 and y[0] > y[-1]:
        y, z = y[::-1], z[::-1]
    try:
        return Profile(y=y, z=z, kind=kind, name=name,
                       flange_back_y=flange_back_y if kind == "wheel" else None)
    except ModelError as exc:
        raise ModelError(f"profile file '{path}': {exc}") from None


def write_profile(profile: Profile, path) -> pathlib.Path:
    """Write a profile to a file whose format follows from its extension (``.prw``, ``.prr`` or ``.ban``).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = pathlib.Path(path)
    ext = _format_of(path)
    wanted = "wheel" if ext == ".prw" else "rail"
    if profile.kind != wanted:
        raise ModelError(f"write_profile: a {profile.kind} profile cannot be written as '{ext}' "
                         f"({_FORMATS[ext]}); use {'.prw' if profile.kind == 'wheel' else '.prr or .ban'}")
    if profile.kind == "wheel" and abs(profile.flange_back_y - EN13715_FLANGE_BACK_Y) > 1e-12:
        raise ModelError(f"write_profile: flange_back_y = {profile.flange_back_y} m cannot be stored in a SIMPACK "
                         f"file, which assumes {EN13715_FLANGE_BACK_Y} m; shift the profile first")
    if ext == ".ban":
        text = profile_formats.format_miniprof(-profile.y, -profile.z, path.name)
    else:
        text = profile_formats.format_simpack(profile.y, -profile.z, profile.kind, profile.name)
    path.write_text(text, encoding="utf-8")
    return path


def profile_by_name(spec) -> Profile:
    """A profile from a generator name (``"s1002"``, ``"uic60"``) or a file path."""
    if isinstance(spec, Profile):
        return spec
    key = str(spec).strip().lower()
    if key == "s1002":
        return s1002()
    if key == "uic60":
        return uic60()
    path = pathlib.Path(spec)
    if not path.exists():
        raise ModelError(f"profile '{spec}': not a known generator name (s1002, uic60) and no such file")
    return read_profile(path)
