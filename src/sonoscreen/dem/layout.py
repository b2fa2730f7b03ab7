"""Where a running ``dem.engine.Context`` keeps its particles: the rows of its per-particle
arrays, the neighbour list over them with the pair histories stored per list slot, and the
blocks that split both among the threads.

:func:`rebuild` makes the list afresh (the histories follow their pairs into the new slots), first
putting the particles in cell order when asked (``dem.ordering``), or after a population change
mapping the old rows to the new, and sizes the step loop's contact records
(:func:`size_step_records`); :func:`resize` keeps some particles and appends others (the
sinks and feeds of ``dem.population``); :func:`allocate_buffers` and :func:`set_blocks` size the
per-thread buffers and split the particles into blocks of about equal work; :func:`derive_flags`
flags the pairs with a history and makes the walls' near sweeps due;
:func:`check_initial_overlaps` refuses a start with overlaps beyond the system's tolerance.
"""

from __future__ import annotations

import numpy as np

from sonoscreen.dem import wall_near
from sonoscreen.dem.forces import RECORD_COLUMNS
from sonoscreen.dem.neighbors import remap_list, transfer_history, wrap_positions
from sonoscreen.dem.ordering import WINDOW, best_order, far_fraction
from sonoscreen.errors import InputError

#: Per-particle arrays of a context, first axis the particle (re-made by :func:`resize`,
#: permuted by a sort).
PER_PARTICLE = ("position", "velocity", "angular_velocity", "radius", "mass", "inertia",
                "material", "size_class", "tag", "ids", "force", "torque", "_voidage",
                "_whist_t", "_whist_r", "_dose")  # fmt: skip


def locality(ctx) -> float:
    """The far-pair fraction of ``ctx``'s present list (``dem.ordering.far_fraction``)."""
    return float(far_fraction(ctx.nlist.off, ctx.nlist.nbj, WINDOW))


def rebuild(ctx, transfer: bool, new_of_old: np.ndarray | None, sort: bool) -> None:
    """Rebuild ``ctx``'s neighbour list, the pair histories following their pairs (unless not
    ``transfer``); after a population change ``new_of_old`` maps the old particle rows to the
    new ones (−1: removed). With ``sort`` the particles are first put in cell order
    (``dem.ordering.best_order``), every per-particle array permuted together."""
    wrap_positions(ctx.position, ctx._lo, ctx._length, ctx._periodic)
    old_off, old_nbj = ctx.nlist.off.copy(), ctx.nlist.nbj[: ctx.nlist.pairs].copy()
    old_t, old_r = ctx._hist_t, ctx._hist_r
    if new_of_old is not None:  # a population change: the old pairs in the new indices
        old_off, old_nbj, src, sign = remap_list(old_off, old_nbj, new_of_old, ctx.n)
        old_t, old_r = old_t[src] * sign[:, None], old_r[src] * sign[:, None]
    if sort:
        order = best_order(ctx.position, ctx._lo, ctx._length, ctx._ncell, old_off, old_nbj)
        for name in (*PER_PARTICLE, "inv_mass", "inv_inertia"):
            setattr(ctx, name, getattr(ctx, name)[order])
        rank = np.empty(ctx.n, np.int64)
        rank[order] = np.arange(ctx.n)
        old_off, old_nbj, src, sign = remap_list(old_off, old_nbj, rank, ctx.n)
        old_t, old_r = old_t[src] * sign[:, None], old_r[src] * sign[:, None]
    if sort or new_of_old is not None:
        ctx.nlist.off = np.zeros(ctx.n + 1, np.int64)
        ctx.nlist.reference = np.zeros((ctx.n, 3))
    ctx.nlist.build(ctx.position, ctx.radius, ctx._lo, ctx._length, ctx._periodic, ctx._ncell)
    cap = ctx.nlist.nbj.shape[0]
    hist_t = np.zeros((cap, 3))
    hist_r = np.zeros((cap, 3))
    if transfer:
        transfer_history(old_off, old_nbj, old_t, ctx.nlist.off, ctx.nlist.nbj, hist_t)
        transfer_history(old_off, old_nbj, old_r, ctx.nlist.off, ctx.nlist.nbj, hist_r)
    ctx._hist_t, ctx._hist_r = hist_t, hist_r
    derive_flags(ctx)
    set_blocks(ctx)
    size_step_records(ctx)
    if sort:
        ctx.sorts += 1
        ctx._sort_reference = locality(ctx)


def resize(ctx, keep: np.ndarray, add: dict[str, np.ndarray]) -> None:
    """Keep ``ctx``'s particles where ``keep`` (in order) and append ``add`` (arrays named as
    ``PER_PARTICLE``; missing ones zero, voidage one); rebuild the list, histories following."""
    m = len(add["radius"]) if add else 0
    for name in PER_PARTICLE:
        old = getattr(ctx, name)
        new = add.get(name) if add else None
        if new is None:
            new = np.full((m, *old.shape[1:]), 1.0 if name == "_voidage" else 0, old.dtype)
        setattr(ctx, name, np.concatenate([old[keep], np.asarray(new, old.dtype)]))
    ctx.inv_mass = 1.0 / ctx.mass
    ctx.inv_inertia = 1.0 / ctx.inertia
    new_of_old = np.where(keep, np.cumsum(keep) - 1, -1).astype(np.int64)
    ctx.n = int(ctx.position.shape[0])
    allocate_buffers(ctx)
    ctx._rebuild(new_of_old=new_of_old)


def allocate_buffers(ctx) -> None:
    """Per-thread force buffers and the particle blocks of the integration passes, for
    ``ctx``'s particle count."""
    t, n = ctx.threads, ctx.n
    ctx._fbuf = np.zeros((t, n, 3))
    ctx._tbuf = np.zeros((t, n, 3))
    ctx._pchunks = np.linspace(0, n, t + 1).round().astype(np.int64)


def size_step_records(ctx) -> None:
    """The contact records of the step loop (``forces``): one row per list slot and per
    particle and wall with the energy tally on (``dem.energy``), placeholders without."""
    nw = max(len(ctx.system.walls), 1)
    if ctx.system.energy_tally:
        ctx._step_rec = np.zeros((ctx.nlist.nbj.shape[0], RECORD_COLUMNS))
        ctx._step_wrec = np.zeros((ctx.n, nw, RECORD_COLUMNS))
    else:
        ctx._step_rec = np.zeros((1, RECORD_COLUMNS))
        ctx._step_wrec = np.zeros((1, nw, RECORD_COLUMNS))


def set_blocks(ctx) -> None:
    """Split the particles into ``ctx.threads`` blocks of the force pass, contiguous, of about
    equal work (pairs + walls)."""
    off = ctx.nlist.off
    work = off + np.arange(ctx.n + 1)  # pairs + particles (walls) before each particle
    targets = np.linspace(0, work[-1], ctx.threads + 1)
    chunks = np.searchsorted(work, targets).astype(np.int64)
    chunks[0], chunks[-1] = 0, ctx.n
    ctx._chunks = np.maximum.accumulate(chunks)


def derive_flags(ctx) -> None:
    """Flag the pairs with a nonzero history (the force pass zeroes those that separate), and
    make every wall's sweep of the particles near it due (``dem.wall_near``)."""
    touch = np.any(ctx._hist_t != 0.0, 1) | np.any(ctx._hist_r != 0.0, 1)
    ctx._touch = touch.astype(np.uint8)
    wall_near.reset(ctx)


def check_initial_overlaps(ctx, records) -> None:
    """``InputError`` if two particles, or a particle and a wall, overlap by more than the
    system's ``overlap_tolerance`` × the smaller radius (``records``: evaluated contacts)."""
    rec, wrec = records[0], records[1]
    off, nbj = ctx.nlist.off, ctx.nlist.nbj
    npairs = ctx.nlist.pairs
    i_of = np.repeat(np.arange(ctx.n), np.diff(off))
    ov = rec[:npairs, 0]
    rmin = np.minimum(ctx.radius[i_of], ctx.radius[nbj[:npairs]])
    tol = ctx.system.overlap_tolerance
    bad = np.flatnonzero(ov > tol * rmin)
    if bad.size:
        k = int(bad[np.argmax(ov[bad] / rmin[bad])])
        raise InputError(
            "state.position",
            f"particles {int(i_of[k])} and {int(nbj[k])} overlap by {ov[k]:.3g} m, more than "
            f"{tol:g} × the smaller radius",
        )
    walls = ctx.system.walls
    if walls:
        wov = wrec[:, : len(walls), 0]
        bad = np.argwhere(wov > tol * ctx.radius[:, None])
        if bad.size:
            i, w = (int(x) for x in bad[0])
            raise InputError(
                "state.position",
                f"particle {i} overlaps wall {walls[w].name} by {wov[i, w]:.3g} m",
            )
