"""Which particles are near which wall: the force pass evaluates a wall for those alone.

A wall's geometry kernel (``dem.geometry``, ``dem.deck``) returns the signed distance from a
centre to the wall's surface: a distance function, which changes by no more than the centre's
displacement plus the wall's. Within one neighbour list no centre moves more than skin/2 from
its reference (``dem.neighbors``), so more than the skin s from any position it had under the
same list; a wall of peak speed v moves by at most v |t − t_c| from where it was at t_c. A
particle with distance − radius >= s + δ at (x_c, t_c) therefore cannot touch the wall while
the list lasts and v |t − t_c| <= δ: the pass skips it. The flags are re-derived (a *sweep*
of the wall: every particle evaluated) at the first pass after each rebuild or restore, and
whenever v |t − t_c| > δ, with δ = s/2 for a moving wall and 0 for one at rest (which is swept
only after rebuilds). A skipped wall adds nothing (a particle that does not touch a wall gets
no force from it and keeps a zero history), so a run with the flags is bit for bit one that
evaluates every wall for every particle. A wall without a ``peak_speed``, or whose
``skippable`` is false (its distance is not a distance function: ``dem.deck_sides``), is never
skipped.

The sweep row of a wall: [margin s + δ (with 1 % to spare) [m], peak speed v [m/s], δ [m],
t_c [s], due (1: sweep at the next pass)].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SWEEP_MARGIN, SWEEP_SPEED, SWEEP_DELTA, SWEEP_TIME, SWEEP_DUE = range(5)


def sweep_rows(walls, skin: float) -> np.ndarray:
    """(W, 5) sweep rows of ``walls`` for a neighbour list of skin ``skin`` [m]."""
    rows = np.zeros((len(walls), 5))
    for k, wall in enumerate(walls):
        known = hasattr(wall, "peak_speed") and getattr(wall, "skippable", True)
        speed = float(wall.peak_speed()) if known else math.inf
        delta = 0.5 * skin if speed > 0.0 else 0.0
        if not math.isfinite(speed):  # unknown motion: never skipped
            rows[k, SWEEP_MARGIN], speed, delta = math.inf, 0.0, 0.0
        else:
            rows[k, SWEEP_MARGIN] = 1.01 * (skin + delta)
        rows[k, SWEEP_SPEED] = speed
        rows[k, SWEEP_DELTA] = delta
    rows[:, SWEEP_DUE] = 1.0
    return rows


def reset(ctx) -> None:
    """Size ``ctx``'s (N, W) near flags to its particles and make every wall's sweep due
    (after a rebuild, a restore or a change of the histories)."""
    nw = ctx._wsweep.shape[0]
    if ctx._wnear.shape != (ctx.n, nw):
        ctx._wnear = np.zeros((ctx.n, nw), np.uint8)
    ctx._wsweep[:, SWEEP_DUE] = 1.0


@njit(cache=True)
def mark_due(sweep, time):
    """Make due the sweep of each wall that may have moved more than its δ since its last
    sweep at ``time`` [s]."""
    for w in range(sweep.shape[0]):
        if sweep[w, SWEEP_SPEED] * abs(time - sweep[w, SWEEP_TIME]) > sweep[w, SWEEP_DELTA]:
            sweep[w, SWEEP_DUE] = 1.0


@njit(cache=True)
def mark_swept(sweep, time):
    """Record the sweeps done at ``time`` [s]."""
    for w in range(sweep.shape[0]):
        if sweep[w, SWEEP_DUE] != 0.0:
            sweep[w, SWEEP_TIME] = time
            sweep[w, SWEEP_DUE] = 0.0
