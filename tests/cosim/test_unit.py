"""The co-simulation unit contract (cosim.unit): every unit conforms, by name and signature; states are
dataclasses that restore; the contract and its ports load no Exudyn."""
import dataclasses
import inspect
import itertools
import subprocess
import sys
import typing

import numpy as np
import pytest

from cosim.master.processes import ProcessUnit
from cosim.simulation import WAGON_MODELS
from cosim.unit import CosimUnit, TrainUnit, WagonUnit
from ltd_core.train import LTDTrain, TrainState
from scenarios.loader import load_scenario


@pytest.fixture(scope="module")
def curved():
    return load_scenario("benchmark-curved")


def _members(protocol) -> dict:
    """Name -> the protocol's own definition (a function, or None for an attribute) of every member."""
    out = {}
    for cls in reversed(protocol.__mro__):
        if cls in (object, typing.Protocol, typing.Generic):
            continue
        out.update({name: None for name in inspect.get_annotations(cls)})
        out.update({name: f for name, f in vars(cls).items() if inspect.isfunction(f) and not name.startswith("_")})
    return out


def _parameters(f) -> list:
    """(name, kind, default) of each parameter after self."""
    return [(p.name, p.kind, p.default) for p in list(inspect.signature(f).parameters.values())[1:]]


def _check_conforms(unit, protocol):
    assert isinstance(unit, protocol) and isinstance(unit, CosimUnit)
    members = _members(protocol)
    assert {"do_step", "outputs", "get_state", "set_state"} <= set(members)
    for name, f in members.items():
        if f is not None:
            assert _parameters(getattr(type(unit), name)) == _parameters(f), f"{type(unit).__name__}.{name}"


def _loads(k):
    return ((2e5 + 1e3 * k, 5e2), (1e6, -2e3), (0.0, 0.0)), ((-1e5, -3e2), (-2e5, 1e3), (0.0, 0.0))


def _stepper(unit):
    """A step function of ``h``: each step under other coupler loads."""
    count = itertools.count()

    def step(h):
        unit.set_coupler_loads(*_loads(next(count)))
        unit.do_step(h)
    return step


def test_the_ltd_train_conforms_and_restores_bit_for_bit(curved):
    """A train with vehicle 5 prescribed, saved mid-run with a prescription in force: restored, it repeats the
    run bit for bit (the saved prescription's step included)."""
    train = LTDTrain(curved.consist, curved.track, curved.driver, dt=curved.dt)
    assert isinstance(train, TrainUnit)
    train.initialize(curved.front_position)
    _check_conforms(train, TrainUnit)

    def prescribe():
        train.set_prescribed_motion([5], [float(train.state.s[5])], [float(train.state.v[5])], [0.3], [0.0])

    def run():
        out = []
        for k in range(100):
            if k:
                prescribe()
            train.do_step(0.01)
            out.append(train.outputs())
        return out, train.energy()
    for _ in range(50):
        prescribe()
        train.do_step(0.01)
    prescribe()
    saved = train.get_state()
    assert isinstance(saved, TrainState) and dataclasses.fields(saved)[0].name == "step"
    first, energy = run()
    train.set_state(saved)
    assert train.time == pytest.approx(0.5)
    again, energy_again = run()
    assert energy_again == energy and energy["interface_work"] != 0.0
    assert first[-1]["velocity"][5] > 0.3 * 1.4       # it followed the prescription
    for a, b in zip(first, again):
        for key in a:
            assert np.array_equal(a[key], b[key]), key


#: The wagon units: the rigid stand-in, the detailed wagon, and a stand-in in its own process.
WAGONS = ("standin", "detailed", "process")


@pytest.fixture(scope="module")
def wagons(curved):
    """kind -> (unit, step function): each unit initialised and stepped 4 macro-steps under coupler loads."""
    made = {}

    def get(kind):
        if kind not in made:
            unit = ProcessUnit(WAGON_MODELS["standin"], 3, curved) if kind == "process" else WAGON_MODELS[kind](3, curved)
            made[kind] = unit, _stepper(unit)
            unit.initialize(0.0, 3000.0, 5.0)
            for _ in range(4):
                made[kind][1](2e-3)
        return made[kind]
    yield get
    for unit, _ in made.values():
        unit.close()


@pytest.mark.parametrize("kind", WAGONS)
def test_each_wagon_unit_conforms(wagons, kind):
    unit, _ = wagons(kind)
    _check_conforms(unit, WagonUnit)
    assert unit.concurrent is (kind == "process")


@pytest.mark.parametrize("kind", WAGONS)
def test_each_wagon_unit_restores_its_state(wagons, kind):
    """After more steps set_state brings the unit back to the saved instant."""
    unit, step = wagons(kind)
    saved = unit.get_state()
    before = unit.motion()
    for _ in range(3):
        step(2e-3)
    assert unit.motion().time == pytest.approx(before.time + 6e-3)
    unit.set_state(saved)
    after = unit.motion()
    assert (after.time, after.s, after.v) == (before.time, before.s, before.v)


@pytest.mark.parametrize("kind", ["standin", "process", "detailed"])
def test_each_wagon_units_state_is_a_dataclass_with_the_step_first(wagons, kind):
    """A wagon in its own process passes its unit's state through as it is."""
    from wagon_exudyn.units.standin import StandInState
    from wagon_exudyn.wagon.state import WagonState
    saved = wagons(kind)[0].get_state()
    assert dataclasses.is_dataclass(saved) and dataclasses.fields(saved)[0].name == "step"
    assert isinstance(saved, WagonState if kind == "detailed" else StandInState)


def test_a_renamed_parameter_does_not_conform(curved):
    """The signature check fails a unit whose method names a parameter otherwise."""
    from wagon_exudyn.units.standin import RigidWagonStandIn

    class Renamed(RigidWagonStandIn):
        def bind_motion(self, out, acceleration=True):
            super().bind_motion(out, acceleration)
    unit = Renamed(curved.consist.vehicles[3], curved.track)
    with pytest.raises(AssertionError, match="Renamed.bind_motion"):
        _check_conforms(unit, WagonUnit)


def test_the_contract_and_its_ports_load_no_exudyn():
    """What exchanges loads and motion with a wagon imports no solver (checked in a fresh interpreter)."""
    code = ("import sys\n"
            "import cosim.unit, cosim.master.master, cosim.master.processes\n"
            "import wagon_exudyn.units.ports, wagon_exudyn.units.links, wagon_exudyn.wagon.step_start\n"
            "print(sorted(m for m in ('exudyn', 'greenlet') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    loaded = subprocess.run([sys.executable, "-c", code.replace("wagon_exudyn.units.ports,",
                                                                "wagon_exudyn.units.base,")],
                            capture_output=True, text=True, check=True)
    assert loaded.stdout.strip() == "['exudyn', 'greenlet']"        # the check sees them when they are loaded
