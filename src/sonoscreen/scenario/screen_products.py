"""The feed and the products of a screen run (``scenario.screen``), from its case and ledger.

- ``streams``: the undersize and the oversize as ``screening.streams.Stream``s by size class
  (coarse to fine; bounds from ``screen_build.class_bounds``): the solids' mean mass flow over
  the simulated time, the water of a wet screen (``product_water``: the case's water flow, split
  by ``pulp.water_to_oversize`` as the prescribed drainage field splits it) and the Fe grade by
  class from each particle's density (``class_grade``, through the case's ``ore_of``), None
  where a class is absent from a product or a density lies outside the ore's range;
- ``class_fractions``: the feed's class fractions, given, or from a size table (``feed.stream``);
- ``feed_account``: the feed's target mass and number per class by the end of the run beside
  what it fed, and which classes fell short beyond the scatter of the random draw; a sphere the
  feed region cannot place is dropped and the next event draws afresh (``dem.population``), so
  a crowded region feeds fewer of the coarse classes: ``warn_shortfall`` says so
  (``FeedShortfallWarning``, raised at the end of the run, from ``scenario.screen.run``).
"""

from __future__ import annotations

import math

import numpy as np

from sonoscreen.scenario.screen_build import class_bounds, feed_template, sorted_classes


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


def class_fractions(case) -> list[float]:
    """The feed's class fractions: ``fraction`` of each class, or with ``feed.stream`` the
    mass of the size table between each class's lower and upper size (``Stream.passing_at``:
    the cumulative curve linear in log size between sieves, linear in size in the pan), as a
    fraction of the classes' sum (mass basis). ``InputError`` naming ``feed.classes[k]`` for
    a class outside the table's sizes or with no mass in it, or classes that overlap."""
    f = case.feed
    if f.stream is None:
        return [c.fraction for c in f.classes]
    from sonoscreen.errors import InputError
    from sonoscreen.screening.tables import read_size_table

    table = read_size_table(f.stream, ore=ore_of(case), name="feed.stream")
    top, bottom = float(table.bounds[0]), float(table.bounds[-1])
    if class_bounds(f.classes) is None:
        raise InputError("feed.classes", "overlap: a size table's mass is shared by classes "
                         "that do not")  # fmt: skip
    out = []
    for k, c in enumerate(f.classes):
        if not bottom <= c.lower < c.upper <= top:
            raise InputError(
                f"feed.classes[{k}]", f"{1e6 * c.lower:g}-{1e6 * c.upper:g} um: with "
                f"feed.stream a class needs lower < upper within the table's sizes; allowed "
                f"range [{1e6 * bottom:g}, {1e6 * top:g}] um ({f.stream})"
            )  # fmt: skip
        w = table.passing_at(c.upper) - table.passing_at(c.lower)
        if not w > 0.0:
            raise InputError(f"feed.classes[{k}]", f"{1e6 * c.lower:g}-{1e6 * c.upper:g} um "
                             f"holds no mass of {f.stream}")  # fmt: skip
        out.append(w)
    total = math.fsum(out)
    return [w / total for w in out]


#: A class is short when its fed mass falls below its target by more than this many standard
#: deviations of the mass that the feed's random draws give (plus one particle).
SHORTFALL_SIGMAS = 3.0


class FeedShortfallWarning(UserWarning):
    """A size class was fed less than its share of the feed's mass: a sphere the feed region
    cannot place is dropped and the next event draws afresh, so a crowded region favours the
    fines."""


def feed_account(case, setup, ledger: dict, duration: float) -> dict:
    """What the feed was to feed per class by the end of the run and what it fed (``ledger``:
    ``screen._ledger``'s rows), in the case's class order.

    The target mass M = ṁ T_f, T_f = min(``duration``, M_total/ṁ) the feed's duration
    (``feed.mass_rate`` ṁ; M_total = the build's particle total × m̄, m̄ the mean particle
    mass), or M_total fed at once without a rate, or ṁ × ``duration`` without a total. Class k
    is to get M w_k (w_k its mass fraction: the number fractions p_k × E[d³ | k], normalised)
    and N p_k particles, N = M/m̄. The fed mass S_k of N draws scatters with variance
    N (p_k E[m² | k] − p_k² E[m | k]²) (the multinomial draw of classes, each particle's
    diameter and density independent; m = ρ π d³/6); the class is ``short`` when
    M w_k − S_k > ``SHORTFALL_SIGMAS`` σ_k + the mass of its largest particle (the count is
    whole). Fields: ``target_mass`` [kg], ``target_number``, ``fed_mass`` [kg], ``fed_number``,
    ``tolerance_mass`` [kg], ``short`` (per class), ``duration`` T_f [s] (None: all at once)."""
    f = case.feed
    m_bar = setup.mean_mass
    total = None if setup.fed_target is None else setup.fed_target * m_bar
    if f.mass_rate is None:
        mass, t_feed = total, None
    else:
        mass = f.mass_rate * duration if total is None else min(f.mass_rate * duration, total)
        t_feed = mass / f.mass_rate
    p = np.asarray(setup.class_probabilities, float)
    template = feed_template(case)  # the feed's distribution (``dem.population.Feed``)
    rho = template.density
    c6 = math.pi / 6.0
    m1 = np.array([rho.mean() * c6 * c.mean_power(3) for c in template.classes])  # E[m | k]
    m2 = np.array([rho.mean_square() * c6**2 * c.mean_power(6)
                   for c in template.classes])  # E[m² | k]  # fmt: skip
    w = p * m1 / float(p @ m1)
    n = mass / m_bar
    sigma = np.sqrt(np.maximum(n * (p * m2 - p**2 * m1**2), 0.0))
    largest = np.array([rho.largest() * c6 * c.upper**3 for c in template.classes])
    tol = SHORTFALL_SIGMAS * sigma + largest
    fed = np.array([ledger[str(k)]["fed_mass"] for k in range(len(f.classes))])
    target = mass * w
    return {
        "target_mass": target.tolist(),
        "target_number": (n * p).tolist(),
        "fed_mass": fed.tolist(),
        "fed_number": [ledger[str(k)]["fed_number"] for k in range(len(f.classes))],
        "tolerance_mass": tol.tolist(),
        "short": [bool(x) for x in target - fed > tol],
        "duration": t_feed,
    }


def warn_shortfall(case, feed: dict) -> None:
    """One ``FeedShortfallWarning`` naming the classes ``feed_account`` found short."""
    import warnings

    short = [k for k, s in enumerate(feed["short"]) if s]
    if not short:
        return
    parts = []
    for k in short:
        c, got, want = case.feed.classes[k], feed["fed_mass"][k], feed["target_mass"][k]
        parts.append(f"class {k} ({1e6 * c.lower:.4g}-{1e6 * c.upper:.4g} um) {1e3 * got:.4g} g "
                     f"of {1e3 * want:.4g} g ({100 * got / want:.3g} %)")  # fmt: skip
    warnings.warn(
        f"feed short: {'; '.join(parts)}, beyond {SHORTFALL_SIGMAS:g} standard deviations of "
        "the random draw plus one particle: the feed region could not place the spheres due "
        "(one that finds no place is dropped and the next event draws afresh, which favours "
        "the fines); enlarge feed.region_lo/region_hi, lower feed.mass_rate or raise "
        "feed.attempts",
        FeedShortfallWarning,
        stacklevel=4,
    )
