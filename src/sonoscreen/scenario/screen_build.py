"""A ``ScreenCase`` -> the engine's ``System`` and integrator, checked before anything runs.

The deck (``dem.deck.Deck``, origin at the middle of its upper edge, (0, W/2, 0) in the lab
frame of ``config.screen``), still side walls at y = 0 and y = W and a back wall at
x = ``walls.back_x`` (``dem.geometry.Plane``), all on the deck's wall-geometry kernel
(``deck_walls``); the feed and the sinks as a ``dem.population.Population``:

- a feed with a total (``mass`` or ``count``) at a ``mass_rate`` becomes one count feed per
  population event, each of the particles due by then (batches of rate × interval × dt / m̄,
  m̄ the mean particle mass of the feed's distribution; a mass is fed as round(M/m̄) particles,
  as LIGGGHTS's ``insert/rate/region``); what of a batch the region cannot take at once waits
  for the next event (the sphere that found no place is dropped and the next event draws
  afresh: a crowded region favours the fines, ``screen_products.feed_account`` measures it);
  a ``mass_rate`` alone is one rate feed; a total alone one count feed at step 0;
- the engine needs a particle to start with: the run starts with the feed's first particle
  (drawn from its distribution, seeded) at the centre of the feed region, with the feed's
  velocity; it is one of the total (the first batch is one smaller) and is in the ledger as
  fed at step 0 (source −1);
- sinks ``undersize`` (centre below the plane z = ``sinks.undersize_z``), ``oversize`` (centre
  beyond x = ``sinks.oversize_x``) and ``escaped`` (centre outside the simulation box).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from sonoscreen.config.screen import ScreenCase
from sonoscreen.errors import InputError
from sonoscreen.scenario.floc_build import floc_setup

#: Largest solids volume fraction a feed event may ask of its region (random sequential
#: addition of spheres jams near 0.38 for one size; below 0.3 it places them quickly).
MAX_REGION_FILL = 0.3
#: Most count batches a feed may be split into (one per population event).
MAX_BATCHES = 20_000
#: Sink names, in the population's order (the ledger's sink index).
SINKS = ("undersize", "oversize", "escaped")


@dataclass(frozen=True, eq=False)
class ScreenSetup:
    """What ``build`` makes: the system, integrator, step count and the deck's geometry."""

    system: object  #: ``dem.system.System``
    integrator: object  #: ``dem.system.VelocityVerlet``
    deck: object  #: ``dem.deck.Deck``
    steps: int  #: steps of the whole run: the duration rounded up to whole population events
    dt: float  #: [s]
    fed_target: int | None  #: particles the case feeds in all (None: a rate without end)
    mean_mass: float  #: m̄ of the feed's distribution [kg]
    class_probabilities: np.ndarray  #: per drawn particle
    #: ``kick_resolution``: the agitation's largest kick against the deck (None: no agitation)
    kick: dict | None = None


def deck_of(case: ScreenCase, length: float, width: float, angle: float, origin):
    """The case's deck (``dem.deck.Deck``, its lattice and motion) of the given outline [m],
    angle [rad] and origin [m]; its errors name the case's ``deck.`` fields."""
    from sonoscreen.dem.deck import Deck, Vibration

    d, v = case.deck, case.vibration
    motion = Vibration(v.kind, v.amplitude, v.frequency, v.throw_angle, v.minor_amplitude,
                       v.rotation, v.phase)  # fmt: skip
    try:
        return Deck("deck", "wall", length, width, angle, d.aperture, d.web_width, d.thickness,
                    d.shape, d.slot_length, d.slot_orientation, origin=origin,
                    motion=motion)  # fmt: skip
    except InputError as exc:  # "deck deck.length: ..." -> "deck.length: ..."
        field, _, message = str(exc).partition(": ")
        raise InputError(field.replace("deck deck.", "deck."), message) from None


def deck_contacts(case: ScreenCase, deck) -> list:
    """The deck's walls for the engine: itself, one contact with its nearest point
    (``deck.contacts = "nearest"``), or its four sides, one contact each (``"sides"``:
    ``dem.deck_sides``)."""
    return deck.sides() if case.deck.contacts == "sides" else [deck]


def first_particle(case: ScreenCase, template, centre):
    """The run's first particle (the engine needs one to start) as a ``ParticleState``: one
    draw of the feed's distribution (seeded by the case) at ``centre`` [m] with the feed's
    velocity."""
    from sonoscreen.dem.state import ParticleState

    rng = np.random.default_rng([case.seed, 1 << 40])
    dia, rho, k = template.draw(rng, 1)
    return ParticleState.spheres(np.asarray(centre, float)[None, :], 0.5 * dia, rho,
                                 velocity=[case.feed.velocity], size_class=k,
                                 tag=rho)  # fmt: skip


def mean_particle_mass(template) -> float:
    """m̄, the mean particle mass of the feed's distribution [kg]."""
    probs = template.class_probabilities()
    mean_cube = np.array([c.mean_cube() for c in template.classes])
    return float(template.density.mean() * math.pi / 6.0 * probs @ mean_cube)


def run_steps(case: ScreenCase, dt: float) -> int:
    """The run's steps: its duration rounded up to whole population events."""
    interval = case.event_interval
    return interval * max(1, math.ceil(case.duration / (dt * interval) - 1e-9))


def feed_template(case: ScreenCase, lo=None, hi=None):
    """The feed's distribution as a ``dem.population.Feed`` (count 1: a template) in the
    region [lo, hi] [m] (default the case's feed region)."""
    from sonoscreen.dem.population import DiscreteDensity, Feed, SizeClass, UniformDensity

    f = case.feed
    rho = (
        UniformDensity(f.density.low, f.density.high)
        if f.density.kind == "uniform"
        else DiscreteDensity(tuple(f.density.values), tuple(f.density.weights))
    )
    from sonoscreen.scenario.screen_products import class_fractions

    fractions = class_fractions(case)
    classes = tuple(SizeClass(c.lower, c.upper, w) for c, w in zip(f.classes, fractions,
                                                                    strict=True))  # fmt: skip
    lo = f.region_lo if lo is None else lo
    hi = f.region_hi if hi is None else hi
    return Feed(tuple(lo), tuple(hi), classes, rho, count=1, basis=f.basis,
                velocity=tuple(f.velocity), attempts=f.attempts)  # fmt: skip


def _check_geometry(case: ScreenCase, deck, r_max: float) -> None:
    """The feed region over the deck, between the walls."""
    f, d = case.feed, case.deck
    lo, hi = np.array(f.region_lo), np.array(f.region_hi)
    if np.any(hi - lo < 2 * r_max):
        raise InputError(
            "feed.region_hi", f"the region {hi - lo} m is narrower than the largest sphere "
            f"{2 * r_max:g} m along some axis"
        )  # fmt: skip
    if case.walls.sides and (lo[1] < 0.0 or hi[1] > d.width):
        raise InputError(
            "feed.region_lo", f"y from {lo[1]:g} to {hi[1]:g} m: outside the side walls; "
            f"allowed range [0, {d.width:g}] m"
        )  # fmt: skip
    if case.walls.back and lo[0] < case.walls.back_x:
        raise InputError(
            "feed.region_lo", f"x = {lo[0]:g} m is behind the back wall x = "
            f"{case.walls.back_x:g} m"
        )  # fmt: skip
    end = d.length * math.cos(d.angle)  # the deck's top surface spans 0 <= x <= end
    for key, x, a in (("region_lo", lo, 0), ("region_hi", hi, 0), ("region_lo", lo, 1),
                      ("region_hi", hi, 1)):  # fmt: skip
        top = end if a == 0 else d.width
        if not 0.0 <= x[a] <= top:
            what = "x (down the slope)" if a == 0 else "y (across)"
            raise InputError(
                f"feed.{key}", f"{what} = {x[a]:g} m: the feed region is not over the deck; "
                f"allowed range [0, {top:.6g}] m (the deck's "
                f"{'length × cos(angle)' if a == 0 else 'width'})"
            )  # fmt: skip
    _, _, n = _frame(deck)
    centres = np.array([[x, 0.0, lo[2] + r_max] for x in (lo[0] + r_max, hi[0] - r_max)])
    clear = (centres - np.asarray(deck.origin)) @ n  # of the lowest centres, from the deck top
    stroke = max(case.vibration.amplitude, case.vibration.minor_amplitude or 0.0)
    need = r_max + stroke
    if clear.min() < need:
        raise InputError(
            "feed.region_lo",
            f"z = {lo[2]:g} m puts the region's lowest centres {clear.min():.3g} m from the "
            f"deck; allowed: at least the largest radius + the stroke, {need:.3g} m",
        )


def class_bounds(classes) -> np.ndarray | None:
    """Size-class bounds, coarse to fine [m], of classes given in any order: the classes'
    own limits, geometric midpoints between classes that leave a gap; None where classes
    overlap. The order of the result is that of ``sorted_classes``."""
    order = sorted_classes(classes)
    bounds = [classes[order[0]].upper]
    for a, b in itertools.pairwise(order):
        if classes[b].upper > classes[a].lower:
            return None
        bounds.append(math.sqrt(classes[a].lower * classes[b].upper))
    last = classes[order[-1]].lower
    bounds.append(last if last < bounds[-1] else 0.0)
    b = np.array(bounds)
    return b if np.all(np.diff(b) < 0) else None


def sorted_classes(classes) -> list[int]:
    """Indices of ``classes`` from the coarsest to the finest (by upper limit)."""
    return sorted(range(len(classes)), key=lambda k: -classes[k].upper)


def body_of(case: ScreenCase, deck, template, r_max: float, gravity=None):
    """Gravity (default (0, 0, −g) [m/s²]), and the wet sections' body forces
    (``dem.wet.body_forces``, placed by ``deck``) when given."""
    from sonoscreen.dem.bodyforces import BodyForces

    gravity = (0.0, 0.0, -case.gravity) if gravity is None else tuple(gravity)
    if case.pulp is None and case.ultrasound is None:
        return BodyForces(gravity=gravity)
    from sonoscreen.dem.wet import body_forces

    bounds, fractions = wet_classes(template)
    return body_forces(case.pulp, case.ultrasound, deck, gravity=gravity, largest_radius=r_max,
                       size_edges=bounds, mass_fractions=fractions)  # fmt: skip


def wet_classes(template) -> tuple:
    """The feed ``template``'s class edges [m] and mass fractions, coarsest first, as the wet
    sections' pulp (``dem.wet``) takes them; ``InputError`` where the classes overlap."""
    bounds = class_bounds(template.classes)
    if bounds is None:
        raise InputError("feed.classes", "overlap: a wet case needs size classes that do not")
    order = sorted_classes(template.classes)
    w = np.array([template.classes[k].fraction for k in order], float)
    if template.basis == "number":
        w = w * np.array([template.classes[k].mean_cube() for k in order])
    return bounds, w / w.sum()


def contacts_of(case: ScreenCase, template):
    """The ore and wall materials, their pairs and the contact model of ``case``."""
    from sonoscreen.dem.engine import ContactModel
    from sonoscreen.dem.materials import Material, MaterialPair

    ore = Material("ore", case.particle.young_modulus, case.particle.poisson_ratio,
                   template.density.mean())  # fmt: skip
    wall = Material("wall", case.wall.young_modulus, case.wall.poisson_ratio)
    cc = case.contact
    pairs = [MaterialPair(a, "ore", cc.restitution, cc.sliding_friction, cc.rolling_friction,
                          cc.normal_stiffness) for a in ("ore", "wall")]  # fmt: skip
    return ore, wall, pairs, ContactModel(cc.tangential, cc.rolling, cc.normal, cc.damping,
                                          cc.twisting)  # fmt: skip


class KickOverlapWarning(UserWarning):
    """The agitation's largest kick presses a sphere into the deck beyond the engine's overlap
    tolerance: the soft contacts cannot stop it, and oversize grains may pass the apertures."""


def largest_kick(body, template) -> float:
    """The agitation's largest velocity change [m/s] on the feed's smallest, lightest sphere
    (``dem.agitation.Agitation.largest_kick``), 0 without agitation. The lightest, smallest
    sphere takes the largest kick and the largest overlap for its radius: Δv ∝ 1/((2ρ + ρ_f)
    (a + R_max)²), and the Hertz overlap δ_max/a ∝ ρ^{2/5} Δv^{4/5} falls as ρ grows."""
    r_min, rho_min = template.smallest()
    agitation = getattr(body, "agitation", None)
    return agitation.largest_kick(r_min, rho_min) if agitation is not None else 0.0


def kick_resolution(case: ScreenCase, system, template, kick: float, dt: float) -> dict | None:
    """The Hertz overlap of the feed's smallest, lightest sphere driven into the deck at the
    agitation's largest kick (None without agitation), against the engine's overlap tolerance
    (``System.overlap_tolerance``, a fraction of the radius).

    δ_max = (15 m v²/(16 E* √a))^{2/5} (elastic impact on a flat wall, R* = a, m* = m;
    ``contact.effective.hertz_impact``, Johnson 1985 §11.4), E* of the particle and wall
    moduli. Beyond the tolerance a ``KickOverlapWarning`` says what would resolve it: both
    Young's moduli × s, s = (δ_max/(a · tolerance))^{5/2} (δ_max ∝ E*^{−2/5}), at a step about
    dt · tolerance · a/δ_max (the collision-limited step scales as the overlap, δ_max/v).
    Fields: ``largest_kick`` [m/s], ``radius`` [m], ``density`` [kg/m³], ``overlap`` [m],
    ``overlap_fraction`` [-], ``tolerance`` [-], ``resolved``, ``modulus_factor`` [-],
    ``particle_young_modulus_to_resolve``, ``wall_young_modulus_to_resolve`` [Pa],
    ``time_step_to_resolve`` [s]."""
    import warnings

    from sonoscreen.contact.effective import effective_modulus, hertz_impact

    if kick <= 0.0:
        return None
    r, rho = template.smallest()
    p, w = case.particle, case.wall
    e_star = effective_modulus(p.young_modulus, p.poisson_ratio, w.young_modulus, w.poisson_ratio)
    overlap = hertz_impact(kick, e_star, r, 4.0 / 3.0 * math.pi * rho * r**3).max_overlap
    tol = system.overlap_tolerance
    frac = overlap / r
    s = max(1.0, (frac / tol) ** 2.5)
    out = {
        "largest_kick": kick,
        "radius": r,
        "density": rho,
        "overlap": overlap,
        "overlap_fraction": frac,
        "tolerance": tol,
        "resolved": frac <= tol,
        "modulus_factor": s,
        "particle_young_modulus_to_resolve": s * p.young_modulus,
        "wall_young_modulus_to_resolve": s * w.young_modulus,
        "time_step_to_resolve": dt * min(1.0, tol / frac),
    }
    if not out["resolved"]:
        warnings.warn(
            f"the agitation's largest kick, {kick:.3g} m/s on a {2e6 * r:.4g} um sphere of "
            f"{rho:.4g} kg/m3, presses it {100 * frac:.3g} % of its radius into the deck "
            f"(Hertz), beyond the engine's overlap tolerance of {100 * tol:.3g} %: oversize "
            f"grains may pass the apertures (the record's oversize_passed counts them); to "
            f"resolve it, particle.young_modulus >= {s * p.young_modulus:.3g} Pa and "
            f"wall.young_modulus >= {s * w.young_modulus:.3g} Pa (a step of about "
            f"{out['time_step_to_resolve']:.3g} s instead of {dt:.3g} s)",
            KickOverlapWarning,
            stacklevel=3,
        )
    return out


def time_step_of(case: ScreenCase, probe, body, template):
    """The case's integrator (``VelocityVerlet``): its time step [s] given, or its fraction of
    the recommended one on ``probe`` (a system with one particle of the feed and the feed:
    ``System.max_contact_frequency`` and ``rayleigh_time`` take the smallest, lightest
    sphere the feed can insert, so the step does not depend on the seed), checked against
    the contacts' stiffness and the body forces' drag for the feed's smallest particle;
    ``InputError`` on ``time_step``. With the ultrasound's agitation its impact speed is the
    largest collapse kick (``largest_kick``) when that exceeds the system's characteristic
    speed: the contacts are checked at it and a kicked sphere is not taken for an explosion."""
    from sonoscreen.dem.engine import VelocityVerlet, recommended_time_step
    from sonoscreen.dem.integrate import check_time_step

    dt = case.time_step or recommended_time_step(probe, case.time_step_fraction)
    r_min, rho_min = template.smallest()
    speed = probe.characteristic_speed()
    kick = largest_kick(body, template)
    impact = kick if kick > speed else None
    try:
        check_time_step(dt, probe.rayleigh_time(),
                        probe.max_contact_frequency(impact or speed))  # fmt: skip
        m_min = 4.0 / 3.0 * math.pi * rho_min * r_min**3
        body.check_time_step(dt, np.array([r_min]), np.array([m_min]))  # drag, friction
    except InputError as exc:
        raise InputError("time_step", str(exc).partition(": ")[2]) from None
    return VelocityVerlet(dt, impact_speed=impact)


def _frame(deck):
    from sonoscreen.dem.deck import deck_frame

    return deck_frame(deck.angle)


def _batches(case: ScreenCase, total: int, per_event: float, template, interval: int):
    """Count feeds of the particles due at each event (cumulative round((j + 1) per_event))."""
    from dataclasses import replace

    events = math.ceil(total / per_event)
    if events > MAX_BATCHES:
        raise InputError(
            "feed.mass_rate",
            f"{case.feed.mass_rate:g} kg/s feeds {total} particles over {events} population "
            f"events; allowed at most {MAX_BATCHES} (raise the rate or event_interval)",
        )
    feeds, done = [], 1  # the initial particle is the first of the total
    for j in range(events):
        due = min(total, max(1, round((j + 1) * per_event)))
        if due > done:
            feeds.append(replace(template, count=due - done, start=j * interval))
            done = due
    return tuple(feeds)


def build(case: ScreenCase) -> ScreenSetup:
    """The engine's objects of ``case`` (deterministic for a given seed); ``InputError``
    naming the field for what the case model alone cannot check."""
    from dataclasses import replace

    from sonoscreen.dem.deck import deck_walls
    from sonoscreen.dem.engine import System
    from sonoscreen.dem.geometry import Plane
    from sonoscreen.dem.population import BoxSink, PlaneSink, Population
    from sonoscreen.dem.state import Domain

    deck = deck_of(
        case, case.deck.length, case.deck.width, case.deck.angle, (0.0, 0.5 * case.deck.width, 0.0)
    )
    for k, c in enumerate(case.feed.classes):
        if c.upper >= case.deck.width:
            raise InputError(
                f"feed.classes[{k}].upper",
                f"{c.upper:g} m is not narrower than the deck ({case.deck.width:g} m wide); "
                f"allowed range (0, {case.deck.width:g}) m",
            )
    template = feed_template(case)
    r_max = template.largest_radius()
    _check_geometry(case, deck, r_max)
    f, d, w = case.feed, case.deck, case.walls
    # the first particle, and the ledger's mean particle mass
    centre = 0.5 * (np.array(f.region_lo) + np.array(f.region_hi))
    state, mean_mass = first_particle(case, template, centre), mean_particle_mass(template)
    probs = template.class_probabilities()
    # walls, sinks and the box
    length_x = d.length * math.cos(d.angle) + d.thickness * math.sin(d.angle)
    drop = d.length * math.sin(d.angle) + d.thickness * math.cos(d.angle)
    stroke = max(case.vibration.amplitude, case.vibration.minor_amplitude or 0.0)
    z_under = case.sinks.undersize_z
    if z_under is None:
        z_under = -drop - stroke - 10 * r_max
    x_over = case.sinks.oversize_x
    if x_over is None:
        x_over = length_x + stroke + 4 * r_max
    if not z_under < -drop - stroke:
        raise InputError(
            "sinks.undersize_z", f"{z_under:g} m is not below the deck's lowest point "
            f"{-drop - stroke:.4g} m"
        )  # fmt: skip
    if not x_over > length_x + stroke:
        raise InputError(
            "sinks.oversize_x", f"{x_over:g} m is not beyond the deck's discharge end "
            f"{length_x + stroke:.4g} m"
        )  # fmt: skip
    margin = 4 * r_max
    lo = np.array([min(w.back_x, f.region_lo[0]) - margin, -margin, z_under - margin])
    hi = np.array([x_over + margin, d.width + margin, max(f.region_hi[2], stroke) + 0.05])
    walls = deck_contacts(case, deck)
    if w.sides:
        walls += [Plane("side_y0", (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), "wall"),
                  Plane("side_yw", (0.0, d.width, 0.0), (0.0, -1.0, 0.0), "wall")]  # fmt: skip
    if w.back:
        walls.append(Plane("back", (w.back_x, 0.0, 0.0), (1.0, 0.0, 0.0), "wall"))
    sinks = (
        PlaneSink(SINKS[0], (0.0, 0.0, z_under), (0.0, 0.0, 1.0)),
        PlaneSink(SINKS[1], (x_over, 0.0, 0.0), (-1.0, 0.0, 0.0)),
        BoxSink(SINKS[2], tuple(lo), tuple(hi), inside=False),
    )
    ore, wall, pairs, model = contacts_of(case, template)
    skin = case.skin or 0.5 * min(c.lower for c in f.classes)

    interval = case.event_interval

    materials, dose = [ore, wall], None
    flocs = floc_setup(case, deck, template, r_max, ore, wall, pairs, model)
    if flocs is not None:  # fines fed in flocs, their bonds (``scenario.floc_build``)
        template, materials, pairs = flocs.template, flocs.materials, flocs.pairs
        model, dose = flocs.model, flocs.dose
    if flocs is None or flocs.body is None:
        body = body_of(case, deck, template, r_max)
    else:
        body = flocs.body  # the same wet body, its sound field computed once

    def system_of(feeds):
        return System(state, Domain(lo, hi, (False, False, False)), materials, pairs,
                      walls=walls, contact_model=model, body=body,
                      wall_geometry=deck_walls, skin=skin, dose=dose,
                      population=Population(feeds, sinks, interval, case.seed))  # fmt: skip

    # the time step: the feed's smallest particles decide it
    integrator = time_step_of(case, system_of((replace(template, count=1),)), body, template)
    dt = integrator.dt
    # the feeds
    total = f.count if f.count is not None else None
    if f.mass is not None:
        total = max(1, round(f.mass / mean_mass))
    if total is not None and total > 200_000:
        raise InputError("feed.mass", f"{total} particles; allowed at most 200000")
    if f.mass_rate is not None:
        per_event = f.mass_rate * interval * dt / mean_mass
        volume = float(np.prod(np.array(f.region_hi) - np.array(f.region_lo)))
        limit = MAX_REGION_FILL * volume * template.density.mean() / (interval * dt)
        if f.mass_rate > limit:
            raise InputError(
                "feed.mass_rate",
                f"{f.mass_rate:g} kg/s fills the feed region ({volume:.3g} m3) to more than "
                f"{MAX_REGION_FILL:g} by volume at each population event; allowed range "
                f"(0, {limit:.3g}] kg/s (or a larger region, or a shorter event_interval)",
            )
        if total is None:
            feeds = (replace(template, count=None, mass_rate=f.mass_rate),)
        else:
            feeds = _batches(case, total, per_event, template, interval)
    else:
        feeds = (replace(template, count=total - 1),) if total > 1 else ()
    # the run ends at a population event, so that the sinks have taken all they should; a
    # batch due at that last event would only be placed in the region: it is not fed
    steps = run_steps(case, dt)
    feeds = tuple(x for x in feeds if x.count is None or x.start < steps)
    system = system_of(feeds)
    kick = kick_resolution(case, system, template, largest_kick(body, template), dt)
    return ScreenSetup(system, integrator, deck, steps, dt, total, mean_mass, probs, kick)
