"""A driver model that derives a notch schedule from a target speed profile and the track's speed limits.

The driver runs the real LTD train in closed loop and moves the handle the way a driver does: one notch at a
time, at most once per ``handle_interval``, through notch 0 (held for ``changeover_hold``) when going from
power to dynamic braking or back. Its target at every moment is the lowest of

* the user's target speed profile (if any) at the leading vehicle,
* the lowest speed limit under the train (a restriction holds until the tail has cleared it),
* the braking curve ``sqrt(v_limit^2 + 2 b d)`` to every lower limit ahead at distance ``d``,

less a margin. The schedule it produces is stored in the scenario file, so that every run replays the same
driver actions: the schedule is an input, not a controller inside the simulation.
"""
from __future__ import annotations

import numpy as np

from ltd_core.constants import KMH
from ltd_core.errors import ModelError
from ltd_core.traction import N_NOTCHES, NotchSchedule
from ltd_core.train import Driver, LTDTrain


def target_speed(track, s_front, s_tail, margin, decel, profile=None, reaction=0.0):
    """Target speed [m/s] of a train spanning [s_tail, s_front] on ``track`` (see the module docstring).

    ``reaction`` [m] shortens the braking distance to every limit ahead: the distance covered while the
    handle is moved notch by notch and the brake effort builds up.
    """
    starts = np.append(track.section_starts, track.length)
    limits = np.array([sec.speed_limit for sec in track.sections])
    under = (starts[1:] > s_tail) & (starts[:-1] < s_front)
    v = limits[under].min()
    ahead = starts[:-1] >= s_front
    if np.any(ahead):
        d = np.maximum(starts[:-1][ahead] - s_front - reaction, 0.0)
        v = min(v, float(np.min(np.sqrt(limits[ahead] ** 2 + 2.0 * decel * d))))
    if profile is not None:
        v = min(v, float(np.interp(s_front, profile[0], profile[1])))
    return max(v - margin, 0.0)


def derive_schedule(consist, track, *, front_position=None, remote_delay=3.0, remote_locomotives=None,
                    dt=1e-3, t_end=7200.0, margin=3.0 / KMH, decel=0.05, profile=None,
                    handle_interval=4.0, changeover_hold=10.0, response_time=60.0, band=1.0 / KMH,
                    reaction_time=60.0) -> NotchSchedule:
    """Drive the train along the track and return the notch schedule that did it.

    Parameters
    ----------
    consist, track
        The train and the track (ltd_core objects).
    front_position : float or None
        Start position of the leading coupler face [m] (default: the tail at the track start).
    remote_delay, remote_locomotives
        As in :class:`ltd_core.train.Driver`.
    dt : float
        Integrator step [s].
    t_end : float
        Give up after this time [s] (the drive ends when the train reaches the end of the track).
    margin : float
        Speed margin below the target [m/s] (3 km/h).
    decel : float
        Planned deceleration [m/s^2] towards lower limits ahead (0.05 m/s^2: a gentle dynamic-brake application
        for a heavy freight train).
    profile : (s [m], v [m/s]) arrays or None
        Optional target speed profile along the track, applied at the leading vehicle.
    handle_interval : float
        Time [s] between two handle moves of one notch.
    changeover_hold : float
        Time [s] at notch 0 between power and dynamic braking (the locomotive's changeover).
    response_time : float
        Time [s] in which the driver wants to close a speed error: the demanded force is
        ``M (v_target - v) / response_time`` plus the running resistance.
    reaction_time : float
        Time [s] the driver allows, ahead of every braking curve, for moving the handle notch by notch and for
        the effort and the train to follow (60 s: through the changeover hold to a full brake notch).
    band : float
        The driver leaves the handle alone while the speed is within ``band`` [m/s] below the target, never
        adds power above the target and never cuts it below the band (no hunting between notches).
    """
    if not handle_interval > 0:
        raise ModelError(f"driver.handle_interval: {handle_interval} s is not allowed; it must be > 0")
    train = LTDTrain(consist, track, Driver(NotchSchedule((), ()), remote_delay, remote_locomotives), dt=dt)
    train.initialize(front_position)
    h = train.dt * train.steps_for(handle_interval)
    locos = consist.locomotive_indices
    if locos.size == 0:
        raise ModelError("consist: no locomotive to drive")
    traction = [consist.vehicles[i].traction for i in locos]
    mass = float(consist.array("mass").sum())
    lead_half = 0.5 * consist.vehicles[0].length
    tail_half = 0.5 * consist.vehicles[-1].length
    times, notches = [], []
    notch, zero_since, mode = 0, 0.0, 0     # mode: sign of the last notch before the handle reached 0
    while train.time < t_end:
        out = train.outputs()
        s_front = out["position"][0] + lead_half
        s_tail = out["position"][-1] - tail_half
        v = float(out["velocity"][0])
        target = target_speed(track, s_front, s_tail, margin, decel, profile, reaction=v * reaction_time)
        resistance = -float(np.sum(out["resistance_force"])) if train.outputs_valid else 0.0
        demand = mass * (target - v) / response_time + resistance
        effort = [np.array([tr.force(v, n) for n in range(-N_NOTCHES, N_NOTCHES + 1)]) for tr in traction]
        total = np.sum(effort, axis=0)                 # effort of all locomotives per notch -8..8
        if demand >= 0:
            cand = np.nonzero(total[N_NOTCHES:] >= demand)[0]
            want = int(cand[0]) if cand.size else N_NOTCHES
        else:
            cand = np.nonzero(total[:N_NOTCHES + 1][::-1] <= demand)[0]
            want = -int(cand[0]) if cand.size else -N_NOTCHES
        if v > target:
            want = min(want, notch)                     # above the target: never add power
        elif v < target - band:
            want = max(want, notch)                     # below the band: never cut power
        else:
            want = notch                                # inside the band: leave the handle alone
        new = notch
        if want > notch:
            new = notch + 1
        elif want < notch:
            new = notch - 1
        if notch == 0 and new != 0 and mode != 0 and np.sign(new) != mode \
                and train.time - zero_since < changeover_hold:
            new = 0                                     # changeover between power and braking: hold notch 0
        if new != notch:
            times.append(round(train.time, 9))
            notches.append(new)
            if new == 0:
                zero_since = train.time
                mode = int(np.sign(notch))
            notch = new
            train.set_schedule(NotchSchedule(tuple(times), tuple(notches)))
        if not train.do_step(h):
            break
    if not train.finished:
        raise ModelError(f"driver: the train did not reach the end of the track within t_end = {t_end} s")
    return NotchSchedule(tuple(times), tuple(notches))
