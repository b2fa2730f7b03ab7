"""Velocity Verlet for translation and rotation of spheres, body forces, and the time step.

One step (Allen & Tildesley 2017, §3.2; for spheres the rotation needs no orientation):

1. ``kick_drift``: v += ½ dt F/m, ω += ½ dt τ/I, x += dt v, in one pass that also zeroes the
   force buffers and measures the largest displacement since the neighbour list was built,
   the largest speed and any non-finite value;
2. the force pass (``forces.compute_forces``) at the new positions;
3. ``finish_step``: F = Σ buffers + body force, v += ½ dt F/m, ω += ½ dt τ/I.

The body forces (gravity, buoyancy, drag, Langevin) are the kernels of ``dem.bodyforces``,
evaluated in step 3 at the half-step velocity.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sonoscreen.contact.effective import rayleigh_time
from sonoscreen.dem.bodyforces import body_force
from sonoscreen.errors import InputError


@njit(cache=True, parallel=True)
def kick_drift(b, dt):
    """First half kick and drift of the ``bundle.Bundle`` ``b``; zeroes the force buffers;
    ``b.buffers.kd_out[t]`` = [max |x − x_ref|², max |v|², non-finite flag] of block t."""
    p = b.particles
    pos = p.pos
    vel = p.vel
    omg = p.omg
    force = p.force
    torque = p.torque
    inv_mass = p.inv_mass
    inv_inertia = p.inv_inertia
    reference = b.pairs.reference
    pchunks = b.buffers.pchunks
    fbuf = b.buffers.fbuf
    tbuf = b.buffers.tbuf
    out = b.buffers.kd_out
    nblocks = pchunks.shape[0] - 1
    nbuf = fbuf.shape[0]
    half = 0.5 * dt
    for t in prange(nblocks):
        disp2 = 0.0
        speed2 = 0.0
        bad = 0.0
        for i in range(pchunks[t], pchunks[t + 1]):
            im = inv_mass[i] * half
            ii = inv_inertia[i] * half
            d2 = 0.0
            s2 = 0.0
            for a in range(3):
                v = vel[i, a] + im * force[i, a]
                vel[i, a] = v
                x = pos[i, a] + dt * v
                pos[i, a] = x
                omg[i, a] += ii * torque[i, a]
                dr = x - reference[i, a]
                d2 += dr * dr
                s2 += v * v
                for k in range(nbuf):
                    fbuf[k, i, a] = 0.0
                    tbuf[k, i, a] = 0.0
            w2 = omg[i, 0] * omg[i, 0] + omg[i, 1] * omg[i, 1] + omg[i, 2] * omg[i, 2]
            if not (d2 + s2 + w2 < math.inf):
                bad = 1.0
            disp2 = max(disp2, d2)
            speed2 = max(speed2, s2)
        out[t, 0] = disp2
        out[t, 1] = speed2
        out[t, 2] = bad


@njit(cache=True)
def finish_step(b, dt, time, step):
    """Sum the buffers and the body force at ``time`` [s] (step number ``step``) into
    ``b.particles.force``/``torque``; second half kick (none for dt = 0)."""
    _finish_step(b.particles, b.body, b.buffers, dt, time, step)


@njit(cache=True, parallel=True)
def _finish_step(p, body, buffers, dt, time, step):
    # the body tuple is an argument: numba's parfors cannot capture a tuple taken from a
    # field of another tuple inside the parallel loop
    vel = p.vel
    omg = p.omg
    mass = p.mass
    inv_mass = p.inv_mass
    inv_inertia = p.inv_inertia
    force = p.force
    torque = p.torque
    pos = p.pos
    rad = p.rad
    fbuf = buffers.fbuf
    tbuf = buffers.tbuf
    pchunks = buffers.pchunks
    nblocks = pchunks.shape[0] - 1
    nbuf = fbuf.shape[0]
    half = 0.5 * dt
    for t in prange(nblocks):
        fb = np.empty(3)  # the body force on one particle
        for i in range(pchunks[t], pchunks[t + 1]):
            im = inv_mass[i] * half
            ii = inv_inertia[i] * half
            body_force(body, i, pos, vel, mass, rad, time, step, dt, fb)
            for a in range(3):
                f = fb[a]
                q = 0.0
                for k in range(nbuf):
                    f += fbuf[k, i, a]
                    q += tbuf[k, i, a]
                force[i, a] = f
                torque[i, a] = q
                vel[i, a] += im * f
                omg[i, a] += ii * q


@njit(cache=True)
def finish_kick_drift(b, dt, time, step):
    """``finish_step`` of one step fused with ``kick_drift`` of the next, in one pass.

    The arithmetic is the same, in the same order, as the two separate passes, so the result
    is identical bit for bit; only the second read of the particle arrays is saved.
    """
    _finish_kick_drift(b.particles, b.pairs.reference, b.body, b.buffers, dt, time, step)


@njit(cache=True, parallel=True)
def _finish_kick_drift(p, reference, body, buffers, dt, time, step):
    pos = p.pos
    vel = p.vel
    omg = p.omg
    mass = p.mass
    inv_mass = p.inv_mass
    inv_inertia = p.inv_inertia
    force = p.force
    torque = p.torque
    rad = p.rad
    fbuf = buffers.fbuf
    tbuf = buffers.tbuf
    pchunks = buffers.pchunks
    out = buffers.kd_out
    nblocks = pchunks.shape[0] - 1
    nbuf = fbuf.shape[0]
    half = 0.5 * dt
    for t in prange(nblocks):
        disp2 = 0.0
        speed2 = 0.0
        bad = 0.0
        fb = np.empty(3)  # the body force on one particle
        for i in range(pchunks[t], pchunks[t + 1]):
            im = inv_mass[i] * half
            ii = inv_inertia[i] * half
            d2 = 0.0
            s2 = 0.0
            w2 = 0.0
            body_force(body, i, pos, vel, mass, rad, time, step, dt, fb)
            for a in range(3):
                f = fb[a]
                q = 0.0
                for k in range(nbuf):
                    f += fbuf[k, i, a]
                    q += tbuf[k, i, a]
                    fbuf[k, i, a] = 0.0
                    tbuf[k, i, a] = 0.0
                force[i, a] = f
                torque[i, a] = q
                v = vel[i, a] + im * f
                v = v + im * f
                vel[i, a] = v
                w = omg[i, a] + ii * q
                w = w + ii * q
                omg[i, a] = w
                x = pos[i, a] + dt * v
                pos[i, a] = x
                dr = x - reference[i, a]
                d2 += dr * dr
                s2 += v * v
                w2 += w * w
            if not (d2 + s2 + w2 < math.inf):
                bad = 1.0
            disp2 = max(disp2, d2)
            speed2 = max(speed2, s2)
        out[t, 0] = disp2
        out[t, 1] = speed2
        out[t, 2] = bad


def rayleigh_step(
    radius: np.ndarray, mass: np.ndarray, young: np.ndarray, poisson: np.ndarray
) -> float:
    """Smallest Rayleigh time T_R = π r √(ρ/G)/(0.1631 ν + 0.8766) over the particles [s].

    Thornton, Cummins & Cleary (2013); ρ from each particle's mass and radius.
    """
    rho = mass / (4.0 / 3.0 * np.pi * radius**3)
    scale = radius * np.sqrt(rho * 2 * (1 + poisson) / young) / (0.1631 * poisson + 0.8766)
    k = int(np.argmin(scale))
    return rayleigh_time(float(radius[k]), float(rho[k]), float(young[k]), float(poisson[k]))


def hertz_frequency(e_star: float, r_star: float, m_star: float, speed: float) -> float:
    """Highest contact frequency ω = √(S_n,max/m*) of a Hertz impact at ``speed`` [rad/s].

    S_n,max = 2 E* √(R* δ_max), δ_max = (15 m* v²/(16 E* √R*))^{2/5} (Johnson 1985 §11.4).
    """
    dmax = (15.0 * m_star * speed**2 / (16.0 * e_star * math.sqrt(r_star))) ** 0.4
    return math.sqrt(2.0 * e_star * math.sqrt(r_star * dmax) / m_star)


def check_time_step(dt: float, rayleigh: float, omega: float) -> None:
    """Raise ``InputError`` if dt > T_R (Rayleigh) or ω dt > 1 for the stiffest Hertz impact.

    Velocity Verlet on an oscillator of frequency ω is unstable beyond ω dt = 2; the margin of 2
    covers the stiffening of the Hertz spring. DEM practice uses 0.1–0.3 T_R.
    """
    if not (dt > 0.0 and math.isfinite(dt)):
        raise InputError("integrator.dt", f"{dt!r} s is not > 0")
    if dt > rayleigh:
        raise InputError(
            "integrator.dt",
            f"{dt:.4g} s exceeds the Rayleigh time {rayleigh:.4g} s of the smallest particle "
            f"(unstable; use about 0.2 T_R = {0.2 * rayleigh:.4g} s)",
        )
    if omega * dt > 1.0:
        raise InputError(
            "integrator.dt",
            f"{dt:.4g} s gives ω dt = {omega * dt:.3g} > 1 for the stiffest Hertz contact "
            f"(ω = {omega:.4g} rad/s): unstable; use dt <= {0.2 / omega:.4g} s",
        )
