"""The wheel-rail force law of the time loop: a compiled (numba) kernel and its plain numpy oracle.

For each wheel, given the wheelset's pose and velocity relative to the track, the kernel

1. interpolates the contact table at the wheelset's lateral displacement (cubic Hermite on a uniform grid);
2. for each zone of the wheel (tread, flange) computes the approach of the wheel into the rail from the rigid
   contact pose of the table: ``delta = -gap - yaw_gap yaw^2/2 - (d . n)``, where ``d`` is the displacement of
   the contact point due to the wheelset's height and roll differing from the table's rigid pose;
3. gives the normal force by Hertz, ``N = C delta^1.5 (1 + c d(delta)/dt)``, and the ellipse ``a, b``;
4. computes the creepages from the rigid-body velocity of the wheel material at the contact point, and the
   creep forces by Polach's method;
5. sums force and moment (about the axle centre) on the wheelset, in the track frame.

Rows of ``state`` (one per wheel, track frame, SI): ``y, height, roll, yaw, vx, vy, vz, wx, wy, wz``:
lateral displacement, height of the axle centre above the rail-top plane, roll, yaw, velocity of the axle
centre and angular velocity of the wheelset (including its spin about the axle, about +V/r about +y when
rolling forward). ``params``: ``mu, shear_modulus, v_min, normal_damping``.

Columns of the output (:data:`OUT`): force on the wheelset (``fx, fy, fz``) and moment about its axle centre
(``mx, my, mz``), both from this wheel's contacts; ``Q`` the vertical wheel force (up positive); ``Y`` the
lateral wheel force positive towards the track centre (the flange force of a flanging wheel is positive);
the normal forces of the two zones; the power dissipated by creep (W, >= 0); 1 if ``y`` was outside the
table and clamped.

Calling it from a time loop (no allocation per call)::

    values, slopes, y0, dy = table.kernel_arguments()
    params = np.array([mu, table.shear_modulus, v_min, normal_damping])
    out = np.empty((n_wheels, N_OUT))
    contact_forces(values, slopes, y0, dy, side, state, params, out)   # side: int64 (n,), state: float64 (n, 10)

The spin of the wheelset belongs in ``wx, wy, wz`` as a rotation about its own (rolled and yawed) axle; the
wheel material's velocity at each contact point follows from it and from the point's position.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy.interpolate import PchipInterpolator

from wagon_exudyn.wheel_rail.creep import polach

#: Per-point columns of a table, for each side (right, left) and zone (tread, flange), in this order.
POINT_COLUMNS = ("gap", "lever_y", "lever_z", "contact_angle", "rolling_radius", "yaw_lead", "yaw_gap",
                 "hertz_stiffness", "a_star", "b_star", "c11", "c22", "c23")
_NP = len(POINT_COLUMNS)
_NZ = 2
_NS = 2
#: All columns: the wheelset's rigid pose, then the point blocks side-major.
COLUMNS = ("height", "roll") + tuple(f"{c}[{s},{z}]" for s in range(_NS) for z in range(_NZ)
                                     for c in POINT_COLUMNS)
OUT = ("fx", "fy", "fz", "mx", "my", "mz", "Q", "Y", "N_tread", "N_flange", "dissipation", "clamped")
N_OUT = len(OUT)


def column(name: str, side: int | None = None, zone: int | None = None) -> int:
    """Index of a column: ``column("height")`` or ``column("gap", side, zone)``."""
    if side is None:
        return COLUMNS.index(name)
    return 2 + (side * _NZ + zone) * _NP + POINT_COLUMNS.index(name)


@numba.njit(cache=True)
def _polach(n, a, b, xi, eta, phi, mu, g, c11, c22, c23):
    """Polach's creep forces on the wheel along t1, t2 (same formulas as :func:`wagon_exudyn.wheel_rail.creep.polach`)."""
    s = math.hypot(xi, eta)
    eta_c = eta + phi * a
    if not abs(eta_c) > abs(eta):
        eta_c = eta
    s_c = math.hypot(xi, eta_c)
    if n <= 0.0 or s_c <= 0.0:
        return 0.0, 0.0
    if s > 0.0:
        c_jj = math.hypot(c11 * xi / s, c22 * eta / s)
    else:
        c_jj = c22
    eps = math.pi * g * a * b * c_jj * s_c / (4.0 * n * mu)
    f = 2.0 * n * mu / math.pi * (eps / (1.0 + eps * eps) + math.atan(eps))
    k_s = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
    eps_m = 8.0 / 3.0 * g * b * math.sqrt(a * b) / (n * mu) * c23 * abs(eta_c) / k_s
    d = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0)
    k_m = abs(eps_m) * (d * d * d / 3.0 - d * d / 2.0 + 1.0 / 6.0) - math.sqrt((1.0 - d * d) ** 3) / 3.0
    f1 = -f * xi / s_c
    f2 = -f * eta / s_c + 9.0 / 16.0 * a * n * mu * k_m * k_s * phi / s_c
    return f1, f2


@numba.njit(cache=True, inline="always")
def _hermite(values, slopes, k, c, h00, h10, h01, h11):
    return h00 * values[k, c] + h10 * slopes[k, c] + h01 * values[k + 1, c] + h11 * slopes[k + 1, c]


@numba.njit(cache=True)
def contact_forces(values, slopes, y0, dy, side, state, params, out):
    """Compiled force law for ``len(side)`` wheels; writes ``out`` (n, N_OUT). See the module docstring."""
    n_nodes = values.shape[0]
    mu, g, v_min, damping = params[0], params[1], params[2], params[3]
    for i in range(side.shape[0]):
        si = side[i]
        sgn = 1.0 if si == 1 else -1.0
        t = (state[i, 0] - y0) / dy
        clamped = 0.0
        if t < 0.0:
            t = 0.0
            clamped = 1.0
        elif t > n_nodes - 1:
            t = float(n_nodes - 1)
            clamped = 1.0
        k = int(t)
        if k > n_nodes - 2:
            k = n_nodes - 2
        tau = t - k
        # Cubic Hermite basis on the uniform grid (slopes are per metre, hence the factor dy).
        h00 = (1.0 + 2.0 * tau) * (1.0 - tau) ** 2
        h10 = tau * (1.0 - tau) ** 2 * dy
        h01 = tau * tau * (3.0 - 2.0 * tau)
        h11 = tau * tau * (tau - 1.0) * dy
        dz = state[i, 1] - _hermite(values, slopes, k, 0, h00, h10, h01, h11)
        dphi = state[i, 2] - _hermite(values, slopes, k, 1, h00, h10, h01, h11)
        yaw = state[i, 3]
        vx, vy, vz = state[i, 4], state[i, 5], state[i, 6]
        wx, wy, wz = state[i, 7], state[i, 8], state[i, 9]
        speed = max(abs(vx), v_min)
        dirx = 1.0 if vx >= 0.0 else -1.0
        fx = fy = fz = mx = my = mz = q = ylat = diss = n_tread = n_flange = 0.0
        for zi in range(_NZ):
            c = 2 + (si * _NZ + zi) * _NP
            gap = _hermite(values, slopes, k, c, h00, h10, h01, h11)
            delta = _hermite(values, slopes, k, c + 3, h00, h10, h01, h11)
            ly = _hermite(values, slopes, k, c + 1, h00, h10, h01, h11)
            lz = _hermite(values, slopes, k, c + 2, h00, h10, h01, h11)
            yaw2 = _hermite(values, slopes, k, c + 6, h00, h10, h01, h11)
            ny = -sgn * math.sin(delta)
            nz = math.cos(delta)
            # Displacement of the contact point when height and roll differ from the rigid pose of the table.
            disp_y = -dphi * lz
            disp_z = dz + dphi * ly
            pen = -gap - 0.5 * yaw2 * yaw * yaw - (disp_y * ny + disp_z * nz)
            if pen <= 0.0:
                continue
            lx = -_hermite(values, slopes, k, c + 5, h00, h10, h01, h11) * yaw
            # Velocity of the wheel material at the contact point, v + w x l.
            vpx = vx + wy * lz - wz * ly
            vpy = vy + wz * lx - wx * lz
            vpz = vz + wx * ly - wy * lx
            pen_rate = -(vpy * ny + vpz * nz)
            nf = _hermite(values, slopes, k, c + 7, h00, h10, h01, h11) * pen * math.sqrt(pen) \
                * (1.0 + damping * pen_rate)
            if nf <= 0.0:
                continue
            n13 = nf ** (1.0 / 3.0)
            a = _hermite(values, slopes, k, c + 8, h00, h10, h01, h11) * n13
            b = _hermite(values, slopes, k, c + 9, h00, h10, h01, h11) * n13
            c11 = _hermite(values, slopes, k, c + 10, h00, h10, h01, h11)
            c22 = _hermite(values, slopes, k, c + 11, h00, h10, h01, h11)
            c23 = _hermite(values, slopes, k, c + 12, h00, h10, h01, h11)
            t2y = dirx * nz
            t2z = -dirx * ny
            xi = vpx * dirx / speed
            eta = (vpy * t2y + vpz * t2z) / speed
            phi = (wy * ny + wz * nz) / speed
            f1, f2 = _polach(nf, a, b, xi, eta, phi, mu, g, c11, c22, c23)
            cx = f1 * dirx
            cy = nf * ny + f2 * t2y
            cz = nf * nz + f2 * t2z
            fx += cx
            fy += cy
            fz += cz
            mx += ly * cz - lz * cy
            my += lz * cx - lx * cz
            mz += lx * cy - ly * cx
            ylat += -sgn * cy
            diss += -(f1 * xi + f2 * eta) * speed
            if zi == 0:
                n_tread = nf
            else:
                n_flange = nf
        row = (fx, fy, fz, mx, my, mz, fz, ylat, n_tread, n_flange, diss, clamped)
        for j in range(N_OUT):
            out[i, j] = row[j]


def contact_forces_reference(table, side, state, params) -> np.ndarray:
    """Plain numpy implementation of :func:`contact_forces`: the test oracle (scipy's PCHIP, creep.polach)."""
    side = np.asarray(side)
    state = np.asarray(state, dtype=float)
    mu, g, v_min, damping = (float(v) for v in params)
    yq = state[:, 0]
    clamped = ((yq < table.y[0]) | (yq > table.y[-1])).astype(float)
    yq = np.clip(yq, table.y[0], table.y[-1])

    def at(col):
        return PchipInterpolator(table.y, table.values[:, col])(yq)

    dz = state[:, 1] - at(column("height"))
    dphi = state[:, 2] - at(column("roll"))
    yaw = state[:, 3]
    v = state[:, 4:7]
    w = state[:, 7:10]
    speed = np.maximum(np.abs(v[:, 0]), v_min)
    dirx = np.where(v[:, 0] >= 0.0, 1.0, -1.0)
    sgn = np.where(side == 1, 1.0, -1.0)
    out = np.zeros((side.size, N_OUT))
    out[:, 11] = clamped
    for zi in range(_NZ):
        p = {name: np.choose(side, [at(column(name, s, zi)) for s in range(_NS)]) for name in POINT_COLUMNS}
        n = np.stack([np.zeros(side.size), -sgn * np.sin(p["contact_angle"]), np.cos(p["contact_angle"])], axis=1)
        lever = np.stack([-p["yaw_lead"] * yaw, p["lever_y"], p["lever_z"]], axis=1)
        disp = np.stack([np.zeros(side.size), -dphi * p["lever_z"], dz + dphi * p["lever_y"]], axis=1)
        pen = -p["gap"] - 0.5 * p["yaw_gap"] * yaw ** 2 - np.sum(disp * n, axis=1)
        vp = v + np.cross(w, lever)
        pen_rate = -np.sum(vp * n, axis=1)
        pos = np.maximum(pen, 0.0)
        nf = p["hertz_stiffness"] * pos ** 1.5 * (1.0 + damping * pen_rate)
        nf = np.where(pen > 0, np.maximum(nf, 0.0), 0.0)
        n13 = np.cbrt(nf)
        a, b = p["a_star"] * n13, p["b_star"] * n13
        t1 = np.stack([dirx, np.zeros(side.size), np.zeros(side.size)], axis=1)
        t2 = np.cross(n, t1)
        xi = np.sum(vp * t1, axis=1) / speed
        eta = np.sum(vp * t2, axis=1) / speed
        phi = np.sum(w * n, axis=1) / speed
        f1, f2 = polach(nf, np.where(nf > 0, a, 1.0), np.where(nf > 0, b, 1.0), xi, eta, phi, mu, g,
                        p["c11"], p["c22"], p["c23"])
        force = nf[:, None] * n + f1[:, None] * t1 + f2[:, None] * t2
        force = np.where((nf > 0)[:, None], force, 0.0)
        out[:, 0:3] += force
        out[:, 3:6] += np.cross(lever, force)
        out[:, 6] += force[:, 2]
        out[:, 7] += -sgn * force[:, 1]
        out[:, 8 + zi] = nf
        out[:, 10] += np.where(nf > 0, -(f1 * xi + f2 * eta) * speed, 0.0)
    return out
