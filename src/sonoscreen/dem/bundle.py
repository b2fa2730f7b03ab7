"""The one place where the arrays of the compiled DEM kernels are gathered: a ``Bundle`` of named
tuples, built from a running ``Context`` by :func:`bundle`.

Every compiled pass (``integrate.kick_drift``, ``integrate.finish_step``,
``integrate.finish_kick_drift``, ``forces.compute_forces``, ``stepper.advance_block``) takes
one ``Bundle`` instead of 30–40 arrays. A new per-particle array, history, slot id or
body-force parameter is a field here and a line in :func:`bundle`; the kernels that need it read
it, the others do not change. numba passes a named tuple of arrays by value (a struct of
pointers), so the fields cost nothing to read, and the types are module-level classes, so the
kernels stay cached on disk.

The fields are the ``Context``'s own arrays (not copies): a kernel that writes ``vel`` moves
the context's particles. The context builds a bundle at each call of a compiled pass (a few µs
per call; a call runs many steps), so it always holds the current arrays, also after a list
rebuild regrew the histories or a restore replaced everything.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Particles(NamedTuple):
    """Per-particle arrays, (N, 3) or (N,) [SI]; ``force``/``torque`` are the totals of the last
    force pass (contacts + body forces), ``inv_mass``/``inv_inertia`` 1/m [1/kg], 1/I."""

    pos: np.ndarray
    vel: np.ndarray
    omg: np.ndarray
    rad: np.ndarray
    mass: np.ndarray
    inv_mass: np.ndarray
    inv_inertia: np.ndarray
    mat: np.ndarray
    force: np.ndarray
    torque: np.ndarray


class Pairs(NamedTuple):
    """The half neighbour list (``off``, ``nbj``), its reference positions, the pair histories
    (tangential ξ [m], rolling torque [N m]), the touch flags and the block boundaries over
    particles of the force pass."""

    off: np.ndarray
    nbj: np.ndarray
    reference: np.ndarray
    hist_t: np.ndarray
    hist_r: np.ndarray
    touch: np.ndarray
    chunks: np.ndarray


class Walls(NamedTuple):
    """One row per wall: geometry ``kind``, parameter row, material; (N, W, 3) histories; the
    (N, W) flags of the particles near each wall and each wall's (W, 5) sweep row
    ``dem.wall_near``."""

    kind: np.ndarray
    params: np.ndarray
    mat: np.ndarray
    hist_t: np.ndarray
    hist_r: np.ndarray
    near: np.ndarray
    sweep: np.ndarray


class Model(NamedTuple):
    """The tangential and rolling slot ids, the (M, M, K) pair table and the periodic box (the
    normal, damping and twisting laws are compile-time choices: ``forces.force_kernel``)."""

    table: np.ndarray
    tangential: int
    rolling: int
    length: np.ndarray
    periodic: np.ndarray


class Body(NamedTuple):
    """The body-force slot (``dem.bodyforces``): ``kind`` (``BODY_*`` flags), gravity (3,)
    [m/s²], the fluid row [ρ_f, μ, drag law, voidage on, field kind] and the field's
    parameter row, the per-particle voidage (N,) and the cell edge [m] it is binned on (0: not
    used) from the box corner ``lo``, the Langevin row [γ 1/s, k_B T J], its seed and the
    particles' permanent ids (N,) that key its random numbers."""

    kind: int
    gravity: np.ndarray
    fluid: np.ndarray
    field: np.ndarray
    voidage: np.ndarray
    cell: float
    lo: np.ndarray
    langevin: np.ndarray
    seed: np.uint64
    ids: np.ndarray


class Cohesion(NamedTuple):
    """The cohesive slot (``dem.cohesion``): the (M, M) cohesion energy densities k_c of the
    material pairs [J/m³], the dose row (``dem.cohesion.Dose.row``) and the particles'
    cavitation doses (N,) [J/m³] (placeholders when the slot is off)."""

    table: np.ndarray
    row: np.ndarray
    dose: np.ndarray


class Buffers(NamedTuple):
    """Work arrays: per-block force/torque buffers (T, N, 3), wall power (T,) [W], the block
    boundaries of the particle passes, the drift's per-block [max displacement², max speed²,
    non-finite flag], the cumulative wall work ``work[0]`` [J], the contact records of the step
    loop (``forces``; placeholders unless the energy tally is on) and the tally's sums
    (``dem.energy``)."""

    fbuf: np.ndarray
    tbuf: np.ndarray
    wall_power: np.ndarray
    pchunks: np.ndarray
    kd_out: np.ndarray
    work: np.ndarray
    rec: np.ndarray
    wrec: np.ndarray
    energy: np.ndarray


class Bundle(NamedTuple):
    """Everything the compiled passes read or write."""

    particles: Particles
    pairs: Pairs
    walls: Walls
    model: Model
    body: Body
    buffers: Buffers
    cohesion: Cohesion


def bundle(ctx) -> Bundle:
    """The ``Bundle`` of the arrays of ``ctx`` (a ``dem.engine.Context``), not copied."""
    s = ctx.system
    nl = ctx.nlist
    return Bundle(
        Particles(ctx.position, ctx.velocity, ctx.angular_velocity, ctx.radius, ctx.mass,
                  ctx.inv_mass, ctx.inv_inertia, ctx.material, ctx.force, ctx.torque),
        Pairs(nl.off, nl.nbj, nl.reference, ctx._hist_t, ctx._hist_r, ctx._touch, ctx._chunks),
        Walls(ctx._wall_kind, ctx._wall_params, s.wall_material, ctx._whist_t, ctx._whist_r,
              ctx._wnear, ctx._wsweep),
        Model(s.table, *s.slot_ids[2:4], ctx._length, ctx._periodic),
        Body(ctx._body_kind, ctx._gravity, ctx._fluid_row, ctx._field_params, ctx._voidage,
             ctx._voidage_cell, ctx._lo, ctx._langevin, ctx._seed, ctx.ids),
        Buffers(ctx._fbuf, ctx._tbuf, ctx._wall_power, ctx._pchunks, ctx._kd_out, ctx._work,
                ctx._step_rec, ctx._step_wrec, ctx._energy),
        Cohesion(s.cohesion_table, ctx._dose_row, ctx._dose),
    )  # fmt: skip
