"""The compiled force pass: particle–particle contacts over the half list, and wall contacts.

One parallel region per call. The particles are split into ``len(chunks) − 1`` contiguous
blocks of about equal pair count; block t writes only into its own force and torque buffers
``fbuf[t]``, ``tbuf[t]`` (a half list touches both i and j), which ``integrate.finish_step``
sums in a fixed order. The result therefore depends on the number of blocks but not on thread
scheduling: a run is reproducible bit for bit at a given block count.

The geometry of each contact (overlap, normal, lever arms, relative velocity at the contact
point) is computed once here; the contact law comes from ``sonoscreen.contact.kernels``. Each
particle's list is run twice: a branch-free distance test that gathers the touching pairs (about
half of a list with skin touch, so a branch there is mispredicted half the time), then the
contact law over those, in list order.
"""

from __future__ import annotations

import math
import types
from collections.abc import Callable

import numpy as np
from numba import njit, prange

from sonoscreen._numba import select_layer
from sonoscreen.contact.kernels import (
    COHESION_NONE,
    DAMPING_VISCOELASTIC,
    NORMAL_HERTZ,
    TWISTING_NONE,
    contact_law,
    sjkr_area,
    sjkr_wall_area,
)
from sonoscreen.dem.cohesion import bond_strength
from sonoscreen.dem.geometry import analytic_walls
from sonoscreen.dem.materials import (
    PAIR_BETA,
    PAIR_E_STAR,
    PAIR_G_STAR,
    PAIR_K_N,
    PAIR_MU_ROLLING,
    PAIR_MU_SLIDING,
)
from sonoscreen.dem.neighbors import minimum_image
from sonoscreen.dem.wall_near import SWEEP_DUE, SWEEP_MARGIN, mark_due, mark_swept

select_layer()

#: The wall geometry kernel called by ``_force_pass`` (a global, so that the pass is cached).
_geometry = analytic_walls
#: The normal, damping and twisting laws of ``_force_pass``: globals, so compile-time constants
#: (the dead branches of ``contact_law`` vanish); the cached pass has the default laws (Hertz,
#: viscoelastic, no twisting), ``force_kernel`` binds others.
_NORMAL = NORMAL_HERTZ
_DAMPING = DAMPING_VISCOELASTIC
_TWISTING = TWISTING_NONE
#: The cohesion law (``contact.kernels.COHESION_*``), a compile-time constant like the above:
#: off in the cached pass, whose arithmetic is then that of the pass before the slot existed.
_COHESION = COHESION_NONE


def _force_pass(b, time, dt, record):
    """Accumulate contact forces and torques into the (zeroed) per-block buffers.

    Parameters
    ----------
    b : the ``bundle.Bundle`` of the run; reads the particles, the neighbour list
        (``pairs.off``, ``pairs.nbj``) and histories (capacity, 3), the wall rows and their
        (N, W, 3) histories, the near flags and sweep rows of ``dem.wall_near`` (a wall is
        evaluated only for the particles near it; updated here), the pair table and slot
        ids, the box, the block boundaries
        ``pairs.chunks`` (T + 1,); ``pairs.touch`` (capacity,) uint8 is 1 where the pair
        touched at the last pass (its history is zeroed when it separates; a pair with
        nonzero history must be flagged); writes ``buffers.fbuf``/``buffers.tbuf`` (T, N, 3)
        [N], [N m] and ``buffers.wall_power`` (T,), the power of the wall forces on the
        particles [W]
    time, dt : time of the positions [s], step [s]
    record : store each contact's overlap, normal force, tangential force, elastic energies
        in ``buffers.rec`` (capacity, 18) / ``buffers.wrec`` (N, W, 18): [δ, F_n (3),
        F_t (3), U_n, U_t, n (3), rolling and twisting torque (3), wall velocity (3)] (forces
        and torque on i; the wall velocity zero for pairs), δ = 0 for pairs in the list that do
        not touch
    """
    pt = b.particles
    pr = b.pairs
    wl = b.walls
    md = b.model
    bf = b.buffers
    pos = pt.pos
    vel = pt.vel
    omg = pt.omg
    rad = pt.rad
    mass = pt.mass
    inv_inertia = pt.inv_inertia
    mat = pt.mat
    pair_tab = md.table
    tangential_model = md.tangential
    rolling_model = md.rolling
    length = md.length
    periodic = md.periodic
    off = pr.off
    nbj = pr.nbj
    hist_t = pr.hist_t
    hist_r = pr.hist_r
    touch = pr.touch
    chunks = pr.chunks
    wall_kind = wl.kind
    wall_params = wl.params
    wall_mat = wl.mat
    whist_t = wl.hist_t
    whist_r = wl.hist_r
    near = wl.near
    sweep = wl.sweep
    fbuf = bf.fbuf
    tbuf = bf.tbuf
    wall_power = bf.wall_power
    rec_pair = bf.rec
    rec_wall = bf.wrec
    nblocks = chunks.shape[0] - 1
    nwall = wall_kind.shape[0]
    coh_tab = b.cohesion.table
    coh_row = b.cohesion.row
    dose = b.cohesion.dose
    half0 = 0.5 * length[0]
    half1 = 0.5 * length[1]
    half2 = 0.5 * length[2]
    mark_due(sweep, time)
    for t in prange(nblocks):
        f = fbuf[t]
        q = tbuf[t]
        power = 0.0
        longest = 0
        for i in range(chunks[t], chunks[t + 1]):
            longest = max(longest, off[i + 1] - off[i])
        # the touching pairs of one particle: list slot and separation (filled branch-free)
        tk = np.empty(longest + 1, np.int64)
        tx = np.empty((longest + 1, 4))
        for i in range(chunks[t], chunks[t + 1]):
            xi = pos[i, 0]
            yi = pos[i, 1]
            zi = pos[i, 2]
            ri = rad[i]
            mi = mass[i]
            mati = mat[i]
            # pass 1, the distance test: about half the pairs of the list touch, a branch on
            # it would be mispredicted half the time; the slot is written, the count moves on
            # only for a touching pair
            ntouch = 0
            for k in range(off[i], off[i + 1]):
                j = nbj[k]
                dx = minimum_image(pos[j, 0] - xi, length[0], half0, periodic[0])
                dy = minimum_image(pos[j, 1] - yi, length[1], half1, periodic[1])
                dz = minimum_image(pos[j, 2] - zi, length[2], half2, periodic[2])
                rsum = ri + rad[j]
                d2 = dx * dx + dy * dy + dz * dz
                flag = np.uint8(d2 < rsum * rsum)
                if touch[k] > flag:  # separated since the last pass: forget the history
                    for c in range(3):
                        hist_t[k, c] = 0.0
                        hist_r[k, c] = 0.0
                touch[k] = flag
                if record:
                    rec_pair[k, 0] = 0.0
                tk[ntouch] = k
                tx[ntouch, 0] = dx
                tx[ntouch, 1] = dy
                tx[ntouch, 2] = dz
                tx[ntouch, 3] = d2
                ntouch += flag
            # pass 2: the contact law of the touching pairs, in list order
            for c in range(ntouch):
                k = tk[c]
                j = nbj[k]
                dx = tx[c, 0]
                dy = tx[c, 1]
                dz = tx[c, 2]
                d2 = tx[c, 3]
                rj = rad[j]
                rsum = ri + rj
                d = math.sqrt(d2)
                overlap = rsum - d
                inv_d = 1.0 / d
                nx = dx * inv_d
                ny = dy * inv_d
                nz = dz * inv_d
                ci = ri - 0.5 * overlap
                cj = rj - 0.5 * overlap
                # velocity of i relative to j at the contact: v_i − v_j + (c_i ω_i + c_j ω_j) × n
                ax = ci * omg[i, 0] + cj * omg[j, 0]
                ay = ci * omg[i, 1] + cj * omg[j, 1]
                az = ci * omg[i, 2] + cj * omg[j, 2]
                vx = vel[i, 0] - vel[j, 0] + ay * nz - az * ny
                vy = vel[i, 1] - vel[j, 1] + az * nx - ax * nz
                vz = vel[i, 2] - vel[j, 2] + ax * ny - ay * nx
                p = pair_tab[mati, mat[j]]
                mj = mass[j]
                fnx, fny, fnz, ftx, fty, ftz, mrx, mry, mrz, e_n, e_t = contact_law(
                    _NORMAL, _DAMPING, tangential_model, rolling_model, _TWISTING,
                    p[PAIR_E_STAR], p[PAIR_G_STAR], p[PAIR_BETA],
                    p[PAIR_MU_SLIDING], p[PAIR_MU_ROLLING], p[PAIR_K_N],
                    ri * rj / rsum, mi * mj / (mi + mj),
                    1.0 / (inv_inertia[i] + inv_inertia[j]), overlap,
                    nx, ny, nz, vx, vy, vz,
                    omg[i, 0] - omg[j, 0], omg[i, 1] - omg[j, 1], omg[i, 2] - omg[j, 2],
                    dt, hist_t, hist_r, k,
                )  # fmt: skip
                if _COHESION:  # SJKR: k_c A along n (towards j), weakened by the dose
                    kc = coh_tab[mati, mat[j]]
                    if kc > 0.0:
                        pull = kc * bond_strength(coh_row, 0.5 * (dose[i] + dose[j]))
                        pull *= sjkr_area(ri, rj, d)
                        fnx += pull * nx
                        fny += pull * ny
                        fnz += pull * nz
                fx = fnx + ftx
                fy = fny + fty
                fz = fnz + ftz
                f[i, 0] += fx
                f[i, 1] += fy
                f[i, 2] += fz
                f[j, 0] -= fx
                f[j, 1] -= fy
                f[j, 2] -= fz
                # n × F_t
                cx = ny * ftz - nz * fty
                cy = nz * ftx - nx * ftz
                cz = nx * fty - ny * ftx
                q[i, 0] += ci * cx + mrx
                q[i, 1] += ci * cy + mry
                q[i, 2] += ci * cz + mrz
                q[j, 0] += cj * cx - mrx
                q[j, 1] += cj * cy - mry
                q[j, 2] += cj * cz - mrz
                if record:
                    r = rec_pair[k]
                    r[0] = overlap
                    r[1] = fnx
                    r[2] = fny
                    r[3] = fnz
                    r[4] = ftx
                    r[5] = fty
                    r[6] = ftz
                    r[7] = e_n
                    r[8] = e_t
                    r[9] = nx
                    r[10] = ny
                    r[11] = nz
                    r[12] = mrx
                    r[13] = mry
                    r[14] = mrz
            for w in range(nwall):
                swept = sweep[w, SWEEP_DUE] != 0.0
                if near[i, w] == 0 and not swept:  # cannot touch (``dem.wall_near``)
                    if record:
                        rec_wall[i, w, 0] = 0.0
                    continue
                dist, wnx, wny, wnz, wvx, wvy, wvz = _geometry(
                    wall_kind[w], wall_params[w], time, xi, yi, zi
                )
                if swept:
                    near[i, w] = 1 if dist - ri < sweep[w, SWEEP_MARGIN] else 0
                if dist >= ri:
                    for c in range(3):
                        whist_t[i, w, c] = 0.0
                        whist_r[i, w, c] = 0.0
                    if record:
                        rec_wall[i, w, 0] = 0.0
                    continue
                overlap = ri - dist
                nx = -wnx
                ny = -wny
                nz = -wnz
                ci = dist
                vx = vel[i, 0] - wvx + ci * (omg[i, 1] * nz - omg[i, 2] * ny)
                vy = vel[i, 1] - wvy + ci * (omg[i, 2] * nx - omg[i, 0] * nz)
                vz = vel[i, 2] - wvz + ci * (omg[i, 0] * ny - omg[i, 1] * nx)
                p = pair_tab[mati, wall_mat[w]]
                fnx, fny, fnz, ftx, fty, ftz, mrx, mry, mrz, e_n, e_t = contact_law(
                    _NORMAL, _DAMPING, tangential_model, rolling_model, _TWISTING,
                    p[PAIR_E_STAR], p[PAIR_G_STAR], p[PAIR_BETA],
                    p[PAIR_MU_SLIDING], p[PAIR_MU_ROLLING], p[PAIR_K_N],
                    ri, mi, 1.0 / inv_inertia[i], overlap,
                    nx, ny, nz, vx, vy, vz,
                    omg[i, 0], omg[i, 1], omg[i, 2],
                    dt, whist_t[i], whist_r[i], w,
                )  # fmt: skip
                if _COHESION:
                    kc = coh_tab[mati, wall_mat[w]]
                    if kc > 0.0:
                        pull = kc * bond_strength(coh_row, dose[i]) * sjkr_wall_area(ri, dist)
                        fnx += pull * nx
                        fny += pull * ny
                        fnz += pull * nz
                fx = fnx + ftx
                fy = fny + fty
                fz = fnz + ftz
                f[i, 0] += fx
                f[i, 1] += fy
                f[i, 2] += fz
                q[i, 0] += ci * (ny * ftz - nz * fty) + mrx
                q[i, 1] += ci * (nz * ftx - nx * ftz) + mry
                q[i, 2] += ci * (nx * fty - ny * ftx) + mrz
                power += fx * wvx + fy * wvy + fz * wvz
                if record:
                    r = rec_wall[i, w]
                    r[0] = overlap
                    r[1] = fnx
                    r[2] = fny
                    r[3] = fnz
                    r[4] = ftx
                    r[5] = fty
                    r[6] = ftz
                    r[7] = e_n
                    r[8] = e_t
                    r[9] = nx
                    r[10] = ny
                    r[11] = nz
                    r[12] = mrx
                    r[13] = mry
                    r[14] = mrz
                    r[15] = wvx
                    r[16] = wvy
                    r[17] = wvz
        wall_power[t] = power
    mark_swept(sweep, time)


#: Columns of a contact record (``record``).
RECORD_COLUMNS = 18

#: Compiler options of the pass. ``fastmath`` (reassociation, fused multiply–add, no NaN/inf
#: cases) changes only the round-off (the kernels still equal the NumPy reference to 1e-12, a
#: run stays reproducible bit for bit) and gains 5–8 % on the issue-4 benchmark; non-finite
#: values are caught by the integration pass, compiled without it.
_OPTIONS = dict(parallel=True, error_model="numpy", fastmath=True)

#: The force pass with the built-in walls (``geometry.analytic_walls``), cached on disk.
compute_forces = njit(cache=True, **_OPTIONS)(_force_pass)

_custom: dict = {}


def force_kernel(
    geometry,
    normal: int = NORMAL_HERTZ,
    damping: int = DAMPING_VISCOELASTIC,
    twisting: int = TWISTING_NONE,
    cohesion: int = COHESION_NONE,
) -> Callable:
    """The compiled force pass calling the wall geometry kernel ``geometry``, with the normal,
    damping, twisting and cohesion laws of the given ids (``contact.kernels.SLOTS``).

    The built-in ``analytic_walls`` with Hertz, viscoelastic damping and no twisting gives
    ``compute_forces``; other laws with the built-in walls get a copy of the same pass with its
    own name (``_force_pass_<normal><damping><twisting>``, ``c<cohesion>`` appended when the
    cohesion is on), cached on disk like it; a pass
    bound to another wall kernel is compiled once per process (numba cannot cache a function
    that receives or closes over another compiled function).
    """
    key = (geometry, int(normal), int(damping), int(twisting), int(cohesion))
    if key == DEFAULT_KEY:
        return compute_forces
    if key not in _custom:
        glb = dict(_force_pass.__globals__, _geometry=geometry, _NORMAL=key[1], _DAMPING=key[2],
                   _TWISTING=key[3], _COHESION=key[4])  # fmt: skip
        cached = geometry is analytic_walls
        name = f"_force_pass_{key[1]}{key[2]}{key[3]}" if cached else "_force_pass_custom"
        name += f"c{key[4]}" if key[4] != COHESION_NONE else ""
        fn = types.FunctionType(_force_pass.__code__, glb, name)
        fn.__qualname__ = name
        _custom[key] = njit(cache=cached, **_OPTIONS)(fn)
    return _custom[key]


#: The (geometry, normal, damping, twisting, cohesion) of the cached passes.
DEFAULT_KEY = (analytic_walls, NORMAL_HERTZ, DAMPING_VISCOELASTIC, TWISTING_NONE, COHESION_NONE)
