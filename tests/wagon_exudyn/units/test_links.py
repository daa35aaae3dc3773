"""Kinematic input (wagon_exudyn.units.links): the connection forces of given neighbours, by hand."""
import dataclasses

import pytest

from ltd_core.connection_laws import ConnectionType, LinearSpring
from ltd_core.errors import ModelError
from wagon_exudyn.units.links import LinksState, NeighbourLinks

K, C, OFFSET, H = 1.0e7, 2.0e4, 8.0, 1e-3


def _spring(damping=0.0):
    return ConnectionType("spring", LinearSpring(K), gears_in_series=1, damping=damping)


def test_forces_are_the_laws_at_the_steps_end_with_tension_towards_each_neighbour():
    """Carbody at 100 m, 2 m/s; the front neighbour's coupling point 3 mm ahead of the own one at the step's
    end, the rear one 5 mm behind it: both connections stretched, the front pulls forward, the rear back."""
    links = NeighbourLinks(_spring(C), _spring(C), coupling_offset=OFFSET, step_size=H)
    s_c, v_c = 100.0, 2.0
    own_front, own_rear = s_c + v_c * H + OFFSET, s_c + v_c * H - OFFSET
    # given at t = 0.5 s, moving at 2.5 and 1.5 m/s: at the end of the step from 0.5 s they have moved on
    links.set_kinematics(0.5, front=(own_front + 0.003 - 2.5 * H, 2.5), rear=(own_rear - 0.005 - 1.5 * H, 1.5))
    (front, lat_f), (rear, lat_r) = links.forces(0.5, s_c, v_c)
    assert front == pytest.approx(K * 0.003 + C * 0.5, rel=1e-9)
    assert rear == pytest.approx(-(K * 0.005 + C * 0.5), rel=1e-9)
    assert lat_f == lat_r == 0.0


def test_a_free_end_gives_no_force_and_refuses_kinematics():
    links = NeighbourLinks(rear=_spring(), coupling_offset=OFFSET, step_size=H)
    assert links.connected and not NeighbourLinks().connected
    with pytest.raises(ModelError, match="the front end is not connected"):
        links.set_kinematics(0.0, front=(1.0, 0.0), rear=(0.0, 0.0))
    with pytest.raises(ModelError, match="the rear end is connected; give its"):
        links.set_kinematics(0.0)
    with pytest.raises(ModelError, match="no neighbour kinematics were set"):
        links.forces(0.0, 0.0, 0.0)
    links.set_kinematics(0.0, rear=(-OFFSET - 0.001, 0.0))
    assert links.forces(0.0, 0.0, 0.0) == [[0.0, 0.0], [pytest.approx(-K * 0.001), 0.0]]


def test_a_connection_that_is_not_a_connection_type_is_refused():
    with pytest.raises(ModelError, match=r"connect: str is not allowed for the front end"):
        NeighbourLinks(front="coupler")


def test_the_state_restores_the_neighbours_and_the_laws():
    links = NeighbourLinks(_spring(), coupling_offset=OFFSET, step_size=H)
    links.set_kinematics(0.0, front=(OFFSET + 0.002, 0.0))
    first = links.forces(0.0, 0.0, 0.0)
    saved = links.get_state()
    assert isinstance(saved, LinksState) and dataclasses.is_dataclass(saved)
    links.set_kinematics(1.0, front=(OFFSET + 0.004, 0.0))
    links.forces(1.0, 0.0, 0.0)
    links.set_state(saved)
    assert links.get_state() == saved and links.forces(0.0, 0.0, 0.0) == first
