"""A screen case's ``[flocs]`` -> the engine's cohesive floc-forming material, the feed's floc
rule and the cavitation dose (``scenario.screen_build.build`` calls :func:`floc_setup`).

- a material ``floc`` with the ore's elastic constants for the members of flocs; its pair with
  itself carries the cohesion energy density k_c, its pairs with the ore and the walls none
  (the contact constants of the case's ``[contact]``); the contact model's cohesion slot SJKR;
- k_c: the SJKR pull-off of two fines of the fines' mean diameter d̄ (R* = d̄/4) at the run's
  E* equals the JKR pull-off (3/2)π W R* of grains of work of adhesion W (Johnson, Kendall &
  Roberts 1971): the soft contacts of a DEM keep the real bond's strength, not its overlap;
- the feed's ``dem.flocs.FlocRule`` (X₀, the fines' bound, n);
- with the ultrasound on (and ``ultrasound.breakup``), the absorbed power along the deck
  p(u) = 2α I(u) where the bubbles collapse (``dem.sonication.BedAcoustics``), as the
  ``dem.cohesion.Dose`` with the section's E_b; the body forces of the wet sections are then
  taken from the same ``dem.wet.wet_medium`` (the sound field is computed once).

On a periodic patch (``scenario.patch_build``) ``deck`` is the case's whole deck laid in the
patch's frame (angle 0, its upper edge at x = −``position``) and ``gravity`` the patch's tilted
one: the Dose's u = x + position is the whole deck's distance down the slope, so the patch's
spheres absorb the whole deck's p at the patch's place.

Off (no section, or ``enabled = false``): None, and the run is the one without flocs bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from sonoscreen.errors import InputError


@dataclass(frozen=True, eq=False)
class FlocSetup:
    """What :func:`floc_setup` makes for ``build``."""

    template: object  #: the feed template with its ``FlocRule``
    materials: list  #: ore, wall, floc
    pairs: list  #: the case's pairs and the floc's three
    model: object  #: the ``ContactModel`` with ``cohesion = "sjkr"``
    dose: object  #: ``dem.cohesion.Dose`` or None (no ultrasound, or no break-up)
    body: object  #: the wet body forces (None: ``body_of``'s)
    cohesion: float  #: k_c [J/m³]
    breakup_energy: float = 0.0  #: E_b of the section [J/m³]
    medium: object = None  #: the ``dem.wet.WetMedium`` of the dose (None: no dose)


def fines_mean_diameter(template, below: float) -> float:
    """d̄ [m]: the number-mean diameter of the feed's draws finer than ``below``."""
    probs = template.class_probabilities()
    mids = np.array([0.5 * (c.lower + c.upper) for c in template.classes])
    fine = mids < below
    if not fine.any():
        raise InputError("flocs.below", f"{below:g} m: no size class of the feed is finer; "
                         f"allowed above the finest class's middle {mids.min():g} m")  # fmt: skip
    return float(probs[fine] @ mids[fine] / probs[fine].sum())


def cohesion_for(work_of_adhesion: float, e_star: float, r_star: float) -> float:
    """k_c [J/m³] whose SJKR–Hertz pull-off (``dem.cohesion.pull_off_force``) is the JKR
    pull-off (3/2)π W R* [N] of two spheres of reduced radius R* [m] at E* [Pa]."""
    from sonoscreen.dem.cohesion import pull_off_force

    target = 1.5 * math.pi * work_of_adhesion * r_star
    guess = (3.0 * target * e_star**2 / (2.0 * math.pi**3 * r_star**2)) ** (1.0 / 3.0)
    return brentq(lambda k: pull_off_force(k, e_star, r_star) - target, 0.5 * guess, 2 * guess,
                  xtol=1e-12 * guess)  # fmt: skip


def deck_dose(power_density, breakup_energy: float, deck):
    """The ``dem.cohesion.Dose`` of p [W/m³] tabulated along ``deck`` (its upper edge, angle
    and length: u the distance down its slope), at E_b [J/m³]."""
    from sonoscreen.dem.cohesion import Dose

    length = deck.length if math.isfinite(deck.length) else 1.0
    return Dose(tuple(power_density), breakup_energy, tuple(deck.origin), deck.angle, length)


def floc_setup(case, deck, template, r_max: float, ore, wall, pairs, model,
               gravity=None) -> FlocSetup | None:  # fmt: skip
    """The floc parts of ``case`` (module docstring); None when it has none. ``gravity``
    [m/s²] of the wet body (default (0, 0, −g))."""
    from sonoscreen.contact.effective import effective_modulus
    from sonoscreen.dem.flocs import FlocRule
    from sonoscreen.dem.materials import Material, MaterialPair

    sec = case.flocs
    if sec is None or not sec.enabled:
        return None
    x0 = sec.fraction
    if x0 is None:
        x0 = case.pulp.floc_fraction if case.pulp is not None else 0.0
        if not x0 > 0.0:
            raise InputError("flocs.fraction", "is missing (pulp.floc_fraction is 0); allowed "
                             "range (0, 1]")  # fmt: skip
    below = sec.below if sec.below is not None else case.deck.aperture
    e_star = effective_modulus(ore.young_modulus, ore.poisson_ratio, ore.young_modulus,
                               ore.poisson_ratio)  # fmt: skip
    k_c = cohesion_for(sec.work_of_adhesion, e_star, 0.25 * fines_mean_diameter(template, below))
    floc = Material("floc", ore.young_modulus, ore.poisson_ratio, ore.density)
    cc = case.contact
    extra = [MaterialPair("floc", b, cc.restitution, cc.sliding_friction, cc.rolling_friction,
                          cc.normal_stiffness, k_c if b == "floc" else 0.0)
             for b in ("floc", "ore", "wall")]  # fmt: skip
    rule = FlocRule(x0, below, sec.spheres, 2, k_c, e_star)
    dose, body, medium = None, None, None
    us = case.ultrasound
    if us is not None and us.enabled and us.breakup:
        medium = _medium(case, deck, template, r_max, gravity)
        ac = medium.acoustics
        p = np.where(ac.collapse_rate > 0.0, 2.0 * ac.attenuation * ac.intensity, 0.0)
        dose = deck_dose(p, sec.breakup_energy, deck)
        body = medium.body
    return FlocSetup(replace(template, floc=rule), [ore, wall, floc], [*pairs, *extra],
                     replace(model, cohesion="sjkr"), dose, body, k_c, sec.breakup_energy,
                     medium)  # fmt: skip


def _medium(case, deck, template, r_max, gravity=None):
    """``dem.wet.wet_medium`` of the case, as ``screen_build.body_of`` asks for its body."""
    from sonoscreen.dem.wet import wet_medium
    from sonoscreen.scenario.screen_build import wet_classes

    bounds, fractions = wet_classes(template)
    gravity = (0.0, 0.0, -case.gravity) if gravity is None else tuple(gravity)
    return wet_medium(case.pulp, case.ultrasound, deck, gravity=gravity,
                      largest_radius=r_max, size_edges=bounds,
                      mass_fractions=fractions)  # fmt: skip
