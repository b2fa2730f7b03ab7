"""A ``ScreenCase`` with ``[patch]`` -> the engine's periodic patch of the deck, checked first.

The patch (``config.screen.PatchModel``) is n_u × n_v whole aperture pitches of the case's
deck, periodic along (x) and across (y) the flow, simulated in the deck's own frame: x down
the slope, y across, z the deck's upward normal, the webs' top at z = 0. Gravity is tilted by
the deck angle α, g = g (sin α, 0, −cos α); the deck (``dem.deck.Deck``, unbounded, angle 0,
an aperture centred at the origin) vibrates as the case says (the throw angle is to the deck
surface, so the motion is the same in this frame). The box is x ∈ [0, n_u p_u),
y ∈ [−n_v p_v/2, n_v p_v/2), so the lattice repeats exactly across the periodic seams.

- **Bed**: N₀ = round(``bed_load`` × area / m̄) particles of the feed's distribution (m̄ its mean
  particle mass), placed at the start without overlap over the whole area, from the deck's
  top at the start up, at the solids fraction ``fill_fraction`` (the largest first,
  ``dem.population.Feed.largest_first``); the deck's motion then shakes them.
  As on a whole deck (``scenario.screen_build``) the run starts with one of them at the
  region's centre (source −1 in the ledger).
- **Sinks**: ``undersize`` (``dem.population.DeckSink``), a sphere wholly below the moving deck's
  bottom surface (passed, as the screen meter counts a passage); ``escaped``, centres outside
  the box's height (20 r_max over the fill or the pulp's water layer, whichever is higher):
  thrown out of the bed (the ultrasound's strongest kicks do), it is fed again too.
- **Refeed** (``dem.refeed.Refeed``): each undersize (and escaped) particle is fed again, the
  same sphere, in a band 4 r_max high over the bed's highest centre: the bed stays at N₀ (less
  the queue).
- **Flocs** (``[flocs]``, ``scenario.floc_build``): the initial fill forms flocs by the case's
  ``FlocRule`` (X₀ of the fine spheres, their members of the cohesive material ``floc``), and
  the refeed feeds every sphere it takes back as a free sphere of the ore (``Refeed.material``:
  no re-flocculation), so the bed's mass and size distribution stay steady while the bound
  fraction of its fines falls; the cavitation dose is the whole deck's at ``position``
  (``floc_setup`` with the whole deck laid in this frame). The meter is then
  ``dem.floc_meter.FlocMeter`` (the bound fraction of the fines at its samples).
- **Wet pulp and ultrasound**: the body forces of ``dem.wet.body_forces`` placed by the case's
  whole deck laid in this frame (angle 0, its upper edge at x = −``position``): the patch sees
  the water flow, its drainage through the panel and the sound at the distance ``position``
  down the deck (default the middle). Over the patch's short length the fields are those of
  the whole deck there; across its periodic seam along x they jump by their change over one
  patch length (``docs/screen.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sonoscreen.config.screen import MAX_FED, ScreenCase
from sonoscreen.errors import InputError
from sonoscreen.scenario.screen_build import (
    body_of,
    contacts_of,
    deck_contacts,
    deck_of,
    feed_template,
    first_particle,
    kick_resolution,
    largest_kick,
    mean_particle_mass,
    run_steps,
    time_step_of,
)

#: Sink names of a patch, in the population's order (the ledger's sink index).
PATCH_SINKS = ("undersize", "escaped")


@dataclass(frozen=True)
class PatchView:
    """The patch as the screen meter sees it (``dem.screen_reporters.ScreenMeter``): a deck of
    the patch's length and width in its own frame, moving with the deck (a periodic one)."""

    deck: object  #: the unbounded ``dem.deck.Deck`` of the run
    length: float  #: [m]
    width: float  #: [m]
    angle: float = 0.0
    periodic: bool = True

    @property
    def origin(self):
        return self.deck.origin

    @property
    def thickness(self) -> float:
        return self.deck.thickness

    def offset(self, t: float) -> np.ndarray:
        return self.deck.offset(t)

    def velocity(self, t: float) -> np.ndarray:
        return self.deck.velocity(t)


@dataclass(frozen=True, eq=False)
class PatchSetup:
    """What ``build_patch`` makes (the fields of ``ScreenSetup`` and the patch's own)."""

    system: object  #: ``dem.system.System``
    integrator: object  #: ``dem.system.VelocityVerlet``
    deck: PatchView
    steps: int
    dt: float  #: [s]
    fed_target: int  #: N₀, the bed's particles
    mean_mass: float  #: m̄ [kg]
    class_probabilities: np.ndarray
    area: float  #: the patch's deck area [m²]
    position: float  #: where on the whole deck it stands [m]
    gravity: tuple  #: in the patch's frame [m/s²]
    #: ``scenario.screen_build.kick_resolution`` (None: no agitation)
    kick: dict | None = None
    #: the meter's class (``ScreenMeter``'s arguments): ``dem.floc_meter.FlocMeter`` with the
    #: floc material and the fines' bound for a patch with flocs; None: ``ScreenMeter``
    meter: object = None
    flocs: object = None  #: ``scenario.floc_build.FlocSetup`` (None: no flocs)


def _decks(case: ScreenCase, position: float):
    """(the patch's unbounded deck, the whole deck laid in the patch's frame)."""
    d = case.deck
    deck = deck_of(case, math.inf, math.inf, 0.0, (0.0, 0.0, 0.0))
    return deck, deck_of(case, d.length, d.width, 0.0, (-position, 0.0, 0.0))


def build_patch(case: ScreenCase) -> PatchSetup:
    """The engine's objects of the patch ``case`` (deterministic for a given seed);
    ``InputError`` naming the field for what the case model alone cannot check."""
    from sonoscreen.dem.deck import deck_walls
    from sonoscreen.dem.engine import System
    from sonoscreen.dem.population import BoxSink, DeckSink, Population
    from sonoscreen.dem.refeed import Refeed
    from sonoscreen.dem.state import Domain
    from sonoscreen.scenario.floc_build import floc_setup

    p, d, f = case.patch, case.deck, case.feed
    position = 0.5 * d.length if p.position is None else p.position
    deck, whole = _decks(case, position)
    pu, pv = deck.pitch
    length, width = p.apertures_along * pu, p.apertures_across * pv
    area = length * width
    stroke = max(case.vibration.amplitude, case.vibration.minor_amplitude or 0.0)
    probe_template = feed_template(case, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    r_max = probe_template.largest_radius()
    skin = case.skin or 0.5 * min(c.lower for c in f.classes)
    cut = 2.0 * (2.0 * r_max + skin)  # a periodic side must exceed twice the list's cut-off
    for key, span, pitch in (("apertures_along", length, pu), ("apertures_across", width, pv)):
        if span <= cut:
            raise InputError(
                f"patch.{key}", f"{getattr(p, key)} pitches = {span:.4g} m; allowed: more than "
                f"2 (2 r_max + skin) = {cut:.4g} m, i.e. at least {math.floor(cut / pitch) + 1}"
            )  # fmt: skip
    # the bed: N0 of the feed's distribution, filled at fill_fraction from the deck up
    mean_mass = mean_particle_mass(probe_template)
    n0 = max(1, round(p.bed_load * area / mean_mass))
    if n0 > MAX_FED:
        raise InputError(
            "patch.bed_load", f"{p.bed_load:g} kg/m2 is {n0} particles on the patch; allowed "
            f"at most {MAX_FED} (a smaller bed_load or fewer apertures)"
        )  # fmt: skip
    solids = n0 * mean_mass / probe_template.density.mean()
    fill = solids / (p.fill_fraction * area) + 2.0 * r_max
    base = max(0.0, float(deck.offset(0.0)[2]))  # the deck's top at the start
    lo = (0.0, -0.5 * width, base)
    hi = (length, 0.5 * width, base + fill)
    template = feed_template(case, lo, hi)
    state = first_particle(case, template, 0.5 * (np.array(lo) + np.array(hi)))
    z_under = -d.thickness - stroke - 2.0 * r_max
    layer = case.pulp.depth if case.pulp is not None else 0.0  # the water layer over the deck
    top = max(hi[2], layer) + 20.0 * r_max
    box_lo = np.array([0.0, -0.5 * width, z_under - 4.0 * r_max])
    box_hi = np.array([length, 0.5 * width, top])
    box = ((-length, -width, z_under - 8.0 * r_max), (2.0 * length, width, top))
    sinks = (
        DeckSink(PATCH_SINKS[0], deck),
        BoxSink(PATCH_SINKS[1], *box, inside=False),
    )
    alpha = d.angle
    gravity = (case.gravity * math.sin(alpha), 0.0, -case.gravity * math.cos(alpha))
    ore, wall, pairs, model = contacts_of(case, template)
    materials, dose, body, meter = [ore, wall], None, None, None
    flocs = floc_setup(case, whole, template, r_max, ore, wall, pairs, model, gravity)
    if flocs is not None:  # the fill's fines in flocs, fed again as free ore spheres
        from functools import partial

        from sonoscreen.dem.floc_meter import FlocMeter

        template, materials, pairs = flocs.template, flocs.materials, flocs.pairs
        model, dose, body = flocs.model, flocs.dose, flocs.body
        meter = partial(FlocMeter, floc_material=template.floc.material,
                        below=template.floc.below)  # fmt: skip
    if body is None:
        body = body_of(case, whole, template, r_max, gravity)
    feeds = (replace(template, count=n0 - 1, largest_first=True),) if n0 > 1 else ()
    refeed = Refeed(0, (0.0, -0.5 * width), (length, 0.5 * width), floor=0.0, band=4.0 * r_max,
                    ceiling=top - 2.0 * r_max, velocity=tuple(f.velocity), attempts=f.attempts,
                    material=None if flocs is None else 0)  # fmt: skip
    refeeds = (refeed, replace(refeed, sink=1))  # what escaped returns to the bed too
    interval = case.event_interval

    def system_of(fs):
        return System(state, Domain(box_lo, box_hi, (True, True, False)), materials, pairs,
                      walls=deck_contacts(case, deck), contact_model=model, body=body,
                      wall_geometry=deck_walls, skin=skin, dose=dose,
                      population=Population(fs, sinks, interval, case.seed,
                                            refeeds=refeeds))  # fmt: skip

    integrator = time_step_of(case, system_of((replace(template, count=1),)), body, template)
    dt = integrator.dt
    steps = run_steps(case, dt)
    if case.measure.average_from >= steps * dt:
        raise InputError(
            "measure.average_from", f"{case.measure.average_from:g} s leaves no steady window "
            f"for the passage rates; allowed range [0, duration = {steps * dt:.4g}) s"
        )  # fmt: skip
    view = PatchView(deck, length, width)
    system = system_of(feeds)
    kick = kick_resolution(case, system, template, largest_kick(body, template), dt)
    return PatchSetup(system, integrator, view, steps, dt, n0, mean_mass,
                      template.class_probabilities(), area, position, gravity, kick, meter,
                      flocs)  # fmt: skip
