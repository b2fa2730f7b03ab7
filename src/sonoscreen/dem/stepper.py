"""The compiled step loop: many velocity-Verlet steps in one call, without Python in between.

``_advance_block`` runs up to ``nsteps`` steps of an already drifted state (the first half
kick and the drift of the first step done): check the drift, forces, then the final kick fused
with the next kick–drift, the last step ending on the final kick alone (a state at an integer
step). It stops early, with a status, when the drift of the coming step left a non-finite
value, a particle above the speed limit, or a displacement beyond half the skin (the caller
rebuilds the neighbour list and calls again). The arithmetic is that of the separate passes
in ``integrate`` and ``forces``, in the same order, so the results do not depend on where the
loop was split.
"""

from __future__ import annotations

import types
from collections.abc import Callable

from numba import njit

from sonoscreen.dem.bodyforces import prepare
from sonoscreen.dem.cohesion import accumulate_dose
from sonoscreen.dem.forces import DEFAULT_KEY, compute_forces, force_kernel
from sonoscreen.dem.integrate import finish_kick_drift, finish_step
from sonoscreen.dem.tally import tally_step

STATUS_DONE = 0
STATUS_NONFINITE = 1
STATUS_TOO_FAST = 2
STATUS_REBUILD = 3

#: The force pass called by ``_advance_block`` (a global, so that the loop is cached).
_force_pass = compute_forces
#: The energy tally (``dem.tally.tally_step`` after each step, on the contacts the force pass
#: records): off in the cached loop; the normal law of the pass (the tally's elastic force).
_TALLY = False
_NORMAL = DEFAULT_KEY[1]
#: The cavitation dose of the cohesive slot (``dem.cohesion``): accumulated when it is on.
_COHESION = DEFAULT_KEY[4]


def _advance_block(nsteps, step0, dt, half_skin2, limit2, b):
    """Run at most ``nsteps`` steps from step ``step0`` of the ``bundle.Bundle`` ``b``; return
    (steps done, status).

    ``b.buffers.work[0]`` accumulates the work of the walls [J]; ``b.buffers.kd_out`` holds the
    drift's [max displacement², max speed², non-finite flag] per block
    (``integrate.kick_drift``).
    """
    kd_out = b.buffers.kd_out
    wall_power = b.buffers.wall_power
    work = b.buffers.work
    for k in range(nsteps):
        bad = 0.0
        speed2 = 0.0
        disp2 = 0.0
        for blk in range(kd_out.shape[0]):
            bad = max(bad, kd_out[blk, 2])
            speed2 = max(speed2, kd_out[blk, 1])
            disp2 = max(disp2, kd_out[blk, 0])
        if bad != 0.0:
            return k, STATUS_NONFINITE
        if speed2 > limit2:
            return k, STATUS_TOO_FAST
        if disp2 > half_skin2:
            return k, STATUS_REBUILD
        step = step0 + k + 1
        time = step * dt
        if _COHESION:
            accumulate_dose(b.cohesion.row, b.particles.pos, b.cohesion.dose, dt)
        _force_pass(b, time, dt, _TALLY)
        prepare(b.body, b.particles.pos, b.particles.rad, b.model.length)
        power = 0.0
        for blk in range(wall_power.shape[0]):
            power += wall_power[blk]
        work[0] += dt * power
        if k == nsteps - 1:
            finish_step(b, dt, time, step)
            if _TALLY:
                tally_step(b, dt, False, _NORMAL)
        else:
            finish_kick_drift(b, dt, time, step)
            if _TALLY:
                tally_step(b, dt, True, _NORMAL)
    return nsteps, STATUS_DONE


#: The step loop with the built-in walls, cached on disk.
advance_block = njit(cache=True)(_advance_block)

_custom: dict = {}


def block_kernel(geometry, *laws: int, tally: bool = False) -> Callable:
    """The compiled step loop whose force pass is ``forces.force_kernel(geometry, *laws)``
    (laws: normal, damping, twisting, cohesion ids; with the cohesion on, the loop accumulates
    the cavitation dose of ``dem.cohesion`` before each force pass), with ``tally`` the
    energy tally of ``dem.energy`` after each step (the pass then records every contact);
    cached on disk under its own name with the built-in walls, compiled once per process with
    another wall kernel."""
    key = (geometry, *(int(x) for x in laws))
    key = key + DEFAULT_KEY[len(key) :]
    if key == DEFAULT_KEY and not tally:
        return advance_block
    key = (*key, bool(tally))
    if key not in _custom:
        glb = dict(_advance_block.__globals__, _force_pass=force_kernel(*key[:5]),
                   _TALLY=key[5], _NORMAL=key[1], _COHESION=key[4])  # fmt: skip
        cached = key[0] is DEFAULT_KEY[0]  # the built-in walls: cached under its own name
        name = f"_advance_block_{key[1]}{key[2]}{key[3]}" if cached else "_advance_block_custom"
        name += f"c{key[4]}" if key[4] != DEFAULT_KEY[4] else ""
        name += "_tally" if tally else ""
        fn = types.FunctionType(_advance_block.__code__, glb, name)
        fn.__qualname__ = name
        _custom[key] = njit(cache=cached)(fn)
    return _custom[key]
