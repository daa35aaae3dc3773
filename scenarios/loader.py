"""Load and validate scenario files (TOML) into the model objects of ``ltd_core``.

A scenario is a name of a file in ``scenarios/data`` (``benchmark-straight``) or a path to a TOML file. A file
may start from another with ``extends = "<name or path>"``: its tables are merged over the base key by key
(lists are replaced whole). Every key is checked; unknown keys, wrong types and unphysical values raise
:class:`ScenarioError` naming the key, the value and what is allowed.
"""
from __future__ import annotations

import copy
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ltd_core.connection_laws import ConnectionType, FrictionDraftGear, LinearSpring, PiecewiseLinearSpring
from ltd_core.consist import Consist, VehicleType
from ltd_core.constants import KMH, TONNE
from ltd_core.errors import ModelError
from ltd_core.resistance import CURVING_RESISTANCE_SOURCES
from ltd_core.track import Section, Track, mirror_sections
from ltd_core.traction import N_NOTCHES, ConstantEffort, NotchSchedule, TractionCharacteristic
from ltd_core.train import Driver
from scenarios.schema import ScenarioError, Table

DATA_DIR = Path(__file__).parent / "data"


def list_scenarios() -> list[tuple[str, str]]:
    """(name, description) of every named scenario."""
    out = []
    for p in sorted(DATA_DIR.glob("*.toml")):
        data = _read_resolved(p)
        out.append((p.stem, data.get("scenario", {}).get("description", "")))
    return out


def _locate(name_or_path, relative_to: Path | None = None) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml":
        if not p.is_absolute() and relative_to is not None and not p.exists():
            p = relative_to / p
        if not p.exists():
            raise ScenarioError(f"scenario: file {str(name_or_path)!r} does not exist")
        return p
    named = DATA_DIR / f"{name_or_path}.toml"
    if not named.exists():
        names = [q.stem for q in sorted(DATA_DIR.glob("*.toml"))]
        raise ScenarioError(f"scenario: {str(name_or_path)!r} is neither a named scenario {names} nor a .toml file")
    return named


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _read_resolved(path: Path, _chain=()) -> dict:
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    base = data.pop("extends", None)
    if base is not None:
        if not isinstance(base, str):
            raise ScenarioError(f"{path}: extends: {base!r} is not allowed; it must be a scenario name or path")
        bp = _locate(base, path.parent)
        if bp.resolve() in _chain:
            raise ScenarioError(f"{path}: extends: {base!r} makes a cycle")
        data = _merge(_read_resolved(bp, _chain + (bp.resolve(),)), data)
    return data


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: the resolved data (for the results file) and the model objects built from it."""

    name: str
    description: str
    data: dict
    consist: Consist
    track: Track
    driver: Driver
    dt: float
    output_interval: float
    t_end: float
    force_limit: float
    front_position: float
    #: where the detailed wagons' curving resistance comes from: "eq3" or "contact" (see
    #: wagon_exudyn.wagon.model.DetailedWagon); the scenario key ``detailed_wagon.curving_resistance``
    detailed_curving_resistance: str = "eq3"

    def with_values(self, changes: dict) -> "Scenario":
        """A new, re-validated scenario with values changed by dotted key, e.g. ``{"simulation.t_end_s": 600}``."""
        data = copy.deepcopy(self.data)
        for key, value in changes.items():
            parts = key.split(".")
            node = data
            for p in parts[:-1]:
                if not isinstance(node.get(p), dict):
                    raise ScenarioError(f"{key}: {p!r} is not a table of this scenario")
                node = node[p]
            node[parts[-1]] = value
        return scenario_from_dict(data)

    def to_json(self) -> str:
        return json.dumps(self.data, sort_keys=True, default=_json_default)


def _json_default(o):
    if isinstance(o, float) and math.isinf(o):
        return "inf"
    raise TypeError(repr(o))


def load_scenario(name_or_path, overrides: dict | None = None) -> Scenario:
    """Load a named scenario or a TOML file, optionally changing values by dotted key (see Scenario.with_values)."""
    path = _locate(name_or_path)
    data = _read_resolved(path)
    if "scenario" in data and isinstance(data["scenario"], dict) and "name" not in data["scenario"]:
        data["scenario"]["name"] = path.stem
    sc = scenario_from_dict(data)
    return sc.with_values(overrides) if overrides else sc


def _model(path: str, build):
    """Run a model constructor, reporting its ModelError under the scenario key ``path``."""
    try:
        return build()
    except ModelError as exc:
        raise ScenarioError(f"{path}: {exc}") from None


def _curve_mm_kN(t: Table, key: str):
    pts = t.raw(key)
    name = f"{t.path}.{key}"
    if not isinstance(pts, list) or not all(isinstance(p, list) and len(p) == 2 for p in pts):
        raise ScenarioError(f"{name}: {pts!r} is not allowed; it must be a list of [deflection_mm, force_kN] pairs")
    for p in pts:
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in p):
            raise ScenarioError(f"{name}: {p!r} is not allowed; each pair must be two numbers")
    return tuple((x / 1000.0, f * 1000.0) for x, f in pts)


def _gear(t: Table):
    law = t.string("law", allowed={"friction", "piecewise_linear", "linear"})
    if law == "friction":
        g = _model(t.path, lambda: FrictionDraftGear(
            loading=_curve_mm_kN(t, "loading_mm_kN"), unloading=_curve_mm_kN(t, "unloading_mm_kN"),
            locked_stiffness=t.number("locked_stiffness_MN_per_m", min=0, min_open=True) * 1e6,
            name=t.path))
    elif law == "piecewise_linear":
        g = _model(t.path, lambda: PiecewiseLinearSpring(points=_curve_mm_kN(t, "points_mm_kN"), name=t.path))
    else:
        g = _model(t.path, lambda: LinearSpring(stiffness=t.number("stiffness_MN_per_m", min=0, min_open=True) * 1e6,
                                                name=t.path))
    t.done()
    return g


def _traction(t: Table):
    model = t.string("model", "notch_curves", allowed={"notch_curves", "constant"})
    if model == "constant":
        tc = _model(t.path, lambda: ConstantEffort(effort=t.number("effort_kN", min=0, min_open=True) * 1e3,
                                                   notch_ramp=t.number("notch_ramp_s", 2.0, min=0, min_open=True),
                                                   name=t.path))
        t.done()
        return tc
    fr = t.raw("notch_fraction", [(n + 1) / N_NOTCHES for n in range(N_NOTCHES)])
    tc = _model(t.path, lambda: TractionCharacteristic(
        max_tractive_effort=t.number("max_tractive_effort_kN", min=0, min_open=True) * 1e3,
        power=t.number("power_kW", min=0, min_open=True) * 1e3,
        max_brake_effort=t.number("max_brake_effort_kN", min=0, min_open=True) * 1e3,
        brake_power=t.number("brake_power_kW", min=0, min_open=True) * 1e3,
        brake_full_speed=t.number("brake_full_speed_kmh", min=0, min_open=True) / KMH,
        notch_fraction=tuple(fr) if isinstance(fr, list) else fr,
        notch_ramp=t.number("notch_ramp_s", 2.0, min=0, min_open=True),
        name=t.path))
    t.done()
    return tc


def _section(t: Table) -> Section:
    kind = t.string("type", allowed={"straight", "clothoid", "arc"})
    length = t.number("length_m", min=0, min_open=True)
    limit = t.number("speed_limit_kmh", min=0, min_open=True) / KMH
    if kind == "straight":
        sec = _model(t.path, lambda: Section.straight(length, limit, cant=t.number("cant_m", 0.0, min=0)))
    elif kind == "arc":
        direction = t.number("direction", integer=True)
        sec = _model(t.path, lambda: Section.arc(length, t.number("radius_m", min=0, min_open=True), limit,
                                                 t.number("cant_m", 0.0, min=0), direction=direction))
    else:
        direction = t.number("direction", integer=True)
        sec = _model(t.path, lambda: Section.clothoid(
            length, t.number("radius_start_m", min=0, min_open=True, allow_inf=True),
            t.number("radius_end_m", min=0, min_open=True, allow_inf=True), limit,
            t.number("cant_start_m", 0.0, min=0), t.number("cant_end_m", 0.0, min=0), direction=direction))
    if kind != "straight" and direction not in (-1, 1):
        raise ScenarioError(f"{t.path}.direction: {direction} is not allowed; it must be 1 (left) or -1 (right)")
    t.done()
    return sec


def _track(t: Table, name: str) -> Track:
    planar = t.boolean("planar")
    grid = t.number("grid_step_m", 1.0, min=0, min_open=True)
    sections = [_section(s) for s in t.tables("sections")]
    if not sections:
        raise ScenarioError(f"{t.path}.sections: the track has no sections; it needs at least one")
    if t.boolean("then_mirrored", False):
        sections = sections + mirror_sections(sections)
    sections += [_section(s) for s in t.tables("final_sections", [])]
    gs, gv = None, None
    if t.has("gradient"):
        g = t.table("gradient")
        s_km = g.raw("s_km")
        gp = g.raw("gradient_permille")
        for key, val in (("s_km", s_km), ("gradient_permille", gp)):
            if not isinstance(val, list) or not val or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in val):
                raise ScenarioError(f"{g.path}.{key}: {val!r} is not allowed; it must be a non-empty list of numbers")
        if len(s_km) != len(gp):
            raise ScenarioError(f"{g.path}: s_km has {len(s_km)} values but gradient_permille has {len(gp)}; they must match")
        if any(abs(x) > 60 for x in gp):
            raise ScenarioError(f"{g.path}.gradient_permille: {max(gp, key=abs)} is not allowed; |gradient| must be <= 60 per mille")
        gs, gv = [x * 1000.0 for x in s_km], [x / 1000.0 for x in gp]
        g.done()
    track = _model(t.path, lambda: Track(sections, gradient_s=gs, gradient=gv, planar=planar, grid_step=grid, name=name))
    t.done()
    return track


def scenario_from_dict(data: dict) -> Scenario:
    """Validate a resolved scenario dict and build its model objects."""
    root = Table(copy.deepcopy(data), "")
    meta = root.table("scenario")
    name = meta.string("name", "unnamed")
    description = meta.string("description", "")
    meta.done()

    sim = root.table("simulation")
    dt = sim.number("dt_s", min=0, min_open=True, max=0.1)
    out = sim.number("output_interval_s", min=0, min_open=True)
    ratio = out / dt
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise ScenarioError(f"simulation.output_interval_s: {out} s is not allowed; it must be a whole multiple of "
                            f"simulation.dt_s = {dt} s")
    t_end = sim.number("t_end_s", min=0, min_open=True)
    force_limit = sim.number("force_limit_MN", 20.0, min=0, min_open=True) * 1e6
    sim.done()

    gears = {k: _gear(g) for k, g in root.table("draft_gears").items()}
    ctypes = {}
    for k, c in root.table("connection_types").items():
        gear = c.string("draft_gear", allowed=set(gears))
        ctypes[k] = _model(c.path, lambda: ConnectionType(
            name=k, gear=gears[gear], gears_in_series=c.number("gears_in_series", 2, integer=True, min=1),
            slack=c.number("slack_mm", min=0) / 1000.0, damping=c.number("damping_kNs_per_m", 0.0, min=0) * 1000.0))
        c.done()

    tractions = {k: _traction(t) for k, t in root.table("traction", {}).items()}
    vtypes = {}
    for k, v in root.table("vehicle_types").items():
        tr = v.string("traction", "none", allowed=set(tractions) | {"none"})
        vtypes[k] = _model(v.path, lambda: VehicleType(
            name=k, mass=v.number("mass_t", min=0, min_open=True) * TONNE, axles=v.number("axles", integer=True, min=1),
            length=v.number("length_m", min=0, min_open=True), bogie_centres=v.number("bogie_centres_m", min=0, min_open=True),
            coupling_offset=v.number("coupling_offset_m", min=0, min_open=True),
            traction=None if tr == "none" else tractions[tr]))
        v.done()

    con = root.table("consist")
    units = []
    for u in con.tables("units"):
        vehicles = u.raw("vehicles")
        if not isinstance(vehicles, list) or not vehicles:
            raise ScenarioError(f"{u.path}.vehicles: {vehicles!r} is not allowed; it must be a non-empty list of vehicle type names")
        for vn in vehicles:
            if vn not in vtypes:
                raise ScenarioError(f"{u.path}.vehicles: {vn!r} is not a vehicle type; known types are {sorted(vtypes)}")
        count = u.number("count", 1, integer=True, min=0)
        u.done()
        units += [[vtypes[vn] for vn in vehicles]] * count
    if not units:
        raise ScenarioError("consist.units: the consist is empty; it needs at least one vehicle")
    within = con.string("within_unit", allowed=set(ctypes))
    between = con.string("between_units", allowed=set(ctypes))
    consist = _model("consist", lambda: Consist.from_units(
        units, ctypes[within], ctypes[between], con.number("leading_resistance_factor", 3.2, min=0, min_open=True)))
    front = con.number("front_position_m", consist.length, min=0, min_open=True)
    con.done()

    drv = root.table("driver")
    sched = drv.raw("schedule")
    if not isinstance(sched, list) or not all(isinstance(p, list) and len(p) == 2 for p in sched):
        raise ScenarioError(f"driver.schedule: {sched!r} is not allowed; it must be a list of [t_s, notch] pairs")
    for t_s, notch in sched:
        if isinstance(notch, bool) or not isinstance(notch, int) or not -N_NOTCHES <= notch <= N_NOTCHES:
            raise ScenarioError(f"driver.schedule: notch {notch!r} at t = {t_s} s is not allowed; notches are "
                                f"integers in [-8, 8] (positive traction, negative dynamic braking)")
    schedule = _model("driver.schedule", lambda: NotchSchedule(tuple(float(p[0]) for p in sched), tuple(p[1] for p in sched)))
    remote = drv.raw("remote_locomotives", None)
    if remote is not None and (not isinstance(remote, list) or not all(isinstance(i, int) for i in remote)):
        raise ScenarioError(f"driver.remote_locomotives: {remote!r} is not allowed; it must be a list of vehicle indices")
    driver = _model("driver", lambda: Driver(schedule, drv.number("remote_delay_s", 3.0, min=0),
                                             None if remote is None else tuple(remote)))
    drv.done()

    det = root.table("detailed_wagon", {})
    curving = det.string("curving_resistance", "eq3", allowed=set(CURVING_RESISTANCE_SOURCES))
    det.done()

    track = _track(root.table("track"), name)
    if consist.length > track.length:
        raise ScenarioError(f"track: its length {track.length:.1f} m is shorter than the train ({consist.length:.1f} m); "
                            "the track must be longer than the consist")
    if front > track.length or front < consist.length:
        raise ScenarioError(f"consist.front_position_m: {front} m is not allowed; the train ({consist.length:.1f} m) "
                            f"must stand on the track (front in [{consist.length:.1f}, {track.length:.1f}] m)")
    root.done()
    return Scenario(name=name, description=description, data=copy.deepcopy(data), consist=consist, track=track,
                    driver=driver, dt=dt, output_interval=out, t_end=t_end, force_limit=force_limit,
                    front_position=front, detailed_curving_resistance=curving)
