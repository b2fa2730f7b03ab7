"""Refeeds: the particles a sink removes fed again, the same spheres, on top of the bed.

A periodic patch of a screen deck (``scenario.patch_build``) keeps its bed steady so: each
particle that passes the deck (the ``undersize`` sink) is fed again with a new id (the ledger
holds both: removed by the sink, then fed by source len(feeds) + r for refeed r), with its
diameter, density, class, material and mass, in a band over the bed's top; a refeed with a
``material`` feeds it again as that material instead (a patch with flocs feeds the floc spheres
it takes back as free spheres of the ore: ``scenario.patch_build``). The population
event (``dem.population.population_event``) queues the removed particles in the ledger
(``Ledger.pending``, part of checkpoints) and places the queue, oldest first; a particle that
finds no place in ``attempts`` tries waits for the next event. The draws of queue entry i at
an event come from ``numpy.random.default_rng([seed, len(feeds) + r, step, i])``, so a resumed
run places what the uninterrupted one would have.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sonoscreen.dem.population import _vec, add_particle, find_place
from sonoscreen.errors import InputError, check_range


@dataclass(frozen=True)
class Refeed:
    """Feed again what sink ``sink`` (index in the population's sinks) removes.

    Each particle is placed, by random sequential addition without overlap, with its centre in
    x, y ∈ [lo, hi] (a periodic patch: the whole box) and z ∈ [top, top + band], ``top`` [m]
    the highest centre of the particles above z = ``floor`` (``floor`` itself if none); never
    above ``ceiling`` (the band is cut there). Starts with ``velocity`` [m/s]. ``material``:
    the material it is fed again as (index in the system's materials); None: its own.
    """

    sink: int
    lo: tuple[float, float]
    hi: tuple[float, float]
    floor: float
    band: float
    ceiling: float = math.inf
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    attempts: int = 200
    material: int | None = None

    def __post_init__(self) -> None:
        check_range("refeed.sink", self.sink, 0)
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        if lo.shape != (2,) or hi.shape != (2,) or np.any(hi <= lo):
            raise InputError("refeed.hi", f"{self.hi!r} is not above refeed.lo = {self.lo!r}")
        check_range("refeed.band", self.band, 0.0, low_open=True, unit="m")
        check_range("refeed.ceiling", self.ceiling, self.floor, low_open=True, unit="m")
        check_range("refeed.attempts", self.attempts, 1, 100_000)
        _vec("refeed.velocity", self.velocity)
        if self.material is not None:
            check_range("refeed.material", self.material, 0)

    def region(self, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The band's box (lo, hi) [m] over the particles at ``pos``."""
        above = pos[:, 2][pos[:, 2] > self.floor]
        top = float(above.max()) if above.size else self.floor
        z0 = min(top, self.ceiling)
        return (np.array([*self.lo, z0]), np.array([*self.hi, min(top + self.band, self.ceiling)]))


def place_pending(ctx, pos, rad, new) -> None:
    """Place the ledger's queue of particles to feed again (``Refeed``), oldest first; those
    that find no place stay queued. Appends to ``pos``, ``rad`` and ``new`` as the feeds do."""
    led, pop = ctx.ledger, ctx.system.population
    q = led.pending
    rows = np.searchsorted(led.id, q["id"])
    placed = np.zeros(q["id"].size, bool)
    regions = {}
    for i in range(q["id"].size):
        r_index = int(q["refeed"][i])
        refeed = pop.refeeds[r_index]
        if r_index not in regions:
            regions[r_index] = refeed.region(np.concatenate(pos))
        lo, hi = regions[r_index]
        rng = np.random.default_rng([int(pop.seed), len(pop.feeds) + r_index, ctx.step, i])
        r = float(q["radius"][i])
        x = find_place(ctx, rng, lo, hi, r, refeed.attempts, pos, rad)
        if x is None:
            continue  # no place: it waits for the next event
        material = int(q["material"][i]) if refeed.material is None else refeed.material
        add_particle(ctx, new, pos, rad, x, refeed.velocity, r, float(led.mass[rows[i]]),
                     material, int(led.size_class[rows[i]]), float(q["tag"][i]),
                     len(pop.feeds) + r_index)  # fmt: skip
        placed[i] = True
    led.pending = {key: v[~placed] for key, v in q.items()}
