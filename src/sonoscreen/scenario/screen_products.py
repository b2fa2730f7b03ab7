"""The products of a screen run (``scenario.screen``), from its ledger.

- ``streams``: the undersize and the oversize as ``screening.streams.Stream``s by size class
  (coarse to fine; bounds from ``screen_build.class_bounds``): the solids' mean mass flow over
  the simulated time, the water of a wet screen (``product_water``: the case's water flow, split
  by ``pulp.water_to_oversize`` as the prescribed drainage field splits it) and the Fe grade by
  class from each particle's density (``class_grade``, through the case's ``ore_of``), None
  where a class is absent from a product or a density lies outside the ore's range.
"""

from __future__ import annotations

import math

import numpy as np

from sonoscreen.scenario.screen_build import class_bounds, sorted_classes


def _fsum(a) -> float:
    return math.fsum(np.asarray(a, float))


def ore_of(case):
    """The ``materials.OreMix`` that turns the feed's densities into Fe grades: magnetite and
    the gangue ``feed.gangue_density`` (default quartz, its elastic constants either way)."""
    from sonoscreen.materials import QUARTZ, OreMix, Solid

    g = case.feed.gangue_density
    if g is None:
        return OreMix()
    return OreMix(gangue=Solid(g, QUARTZ.young_modulus, QUARTZ.poisson_ratio, "gangue"))


def class_grade(ore, density: np.ndarray, mass: np.ndarray) -> float | None:
    """Fe grade Σ m_i Fe(ρ_i) / Σ m_i [-] of particles of ``density`` [kg/m³] and ``mass``
    [kg], Fe(ρ) by ``ore.grade_from_density``; None (unknown) for no particles or where a
    density lies outside [ρ_gangue, ρ_mineral] (no mix of the two has it)."""
    if mass.size == 0 or not np.all(
        (density >= ore.gangue.density) & (density <= ore.mineral.density)
    ):
        return None
    fe = np.array([ore.grade_from_density(r) for r in density])
    return _fsum(mass * fe) / _fsum(mass)


def product_water(case, deck) -> tuple[float | None, float | None]:
    """(undersize, oversize) water flows [kg/s]: the case's water flow ρ_w Q_w (``[pulp]``
    ``water_rate``, or ``velocity`` × ``depth`` × the deck's width; ``dem.wet``), s_o =
    ``water_to_oversize`` of it over the end and the rest through the deck, as the prescribed
    drainage field carries it (``dem.fluid.DrainageFlow``: steady, so its mean over the run is
    itself); 0 in still water; (None, None) for a dry screen."""
    if case.pulp is None:
        return None, None
    from sonoscreen.dem.wet import _flow
    from sonoscreen.materials import water

    q_w, _ = _flow(case.pulp, deck)
    flow = water(case.pulp.temperature).density * q_w
    s_o = case.pulp.water_to_oversize
    return flow - s_o * flow, s_o * flow


def streams(case, deck, meter, led, duration):
    """Undersize and oversize ``Stream``s by class (None: classes that overlap, or no solids),
    their Fe grades by class coarse to fine (None: none of the class, or unknown) and whether
    every density gave a grade."""
    from sonoscreen.screening.streams import Stream

    cls = sorted_classes(case.feed.classes)
    bounds = class_bounds(case.feed.classes)
    if bounds is None:
        return None, None, None, False
    ore = ore_of(case)
    rho = meter.density[led.id]
    known = bool(np.all((rho >= ore.gangue.density) & (rho <= ore.mineral.density)))
    out, grades = [], {}
    for s, name, w in zip((0, 1), ("undersize", "oversize"), product_water(case, deck),
                          strict=True):  # fmt: skip
        sel = [(led.sink == s) & (led.size_class == k) for k in cls]
        solids = [_fsum(led.mass[m]) / duration for m in sel]
        grades[name] = [class_grade(ore, rho[m], led.mass[m]) for m in sel]
        if sum(solids) <= 0:
            out.append(None)
            continue
        # the Stream needs a finite grade per class: an empty or unknown one gets the gangue's
        # (weight 0 when empty); the record's ``fe_by_class`` and its JSON say None there
        fe = [ore.gangue_fe if g is None else g for g in grades[name]]
        out.append(Stream(bounds, solids, fe, water=w, name=name, ore=ore))
    return out[0], out[1], grades, known
