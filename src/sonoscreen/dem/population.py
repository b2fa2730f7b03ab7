"""A population that changes during a run: feeds that insert particles, sinks that remove them,
and the ledger that accounts for every particle.

- ``Feed``: particles inserted in a box region, all at once (``count`` at ``start``) or at a
  mass rate [kg/s] (after each population event the mass inserted is the first that reaches
  rate × t, so it never falls behind and exceeds the request by less than one particle), with
  diameters from ``SizeClass`` rows (uniform within a class, classes drawn with the given
  number or mass fractions) and densities from a ``UniformDensity`` or ``DiscreteDensity``;
  placed by random sequential addition without overlap with any particle or wall (a particle
  that finds no place in ``attempts`` tries waits for the next event); seeded: the draws of
  event k of feed f come from ``numpy.random.default_rng([seed, f, k])``, so a resumed run
  inserts what the uninterrupted one would have.
- Sinks: ``PlaneSink`` removes a particle whose centre has crossed a plane ("below the deck",
  "past the discharge"), ``BoxSink`` one whose centre is inside (or, ``inside=False``,
  outside: "left the box") a box, ``DeckSink`` one wholly below a moving deck.
- ``Refeed``: the particles a sink removes are fed again, the same spheres (diameter,
  density, class, material) with new ids, in a band over the top of the bed (a periodic patch
  whose passed particles return to the top, so that the bed stays steady); one that finds no
  place waits in the ledger's queue (``Ledger.pending``) for the next event.
- ``Ledger``: one row per particle ever in the run (permanent id, size class, mass, step fed,
  source: −1 for the initial particles, the feed index, or len(feeds) + r for refeed r; step removed
  and sink, −1 while in the system). Fed = in the system + removed by each sink holds exactly, by
  identity of the particles (``Ledger.check``), and so in number and in mass per class, the masses
  summed correctly rounded (``math.fsum``) over the same particles. It is part of checkpoints.

The population is updated every ``interval`` steps, at a step boundary (the engine ends a
compiled block there), sinks first, then feeds. The particle arrays are then re-made at the new
size (the particles kept in their order, new ones appended; their histories and neighbour
pairs follow them), and the neighbour list is rebuilt; this costs O(N) per event, and an event
every ~100 steps costs nothing next to the steps. Inserted particles start with the body force
as their force (they touch nothing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sonoscreen.dem.flocs import place_floc
from sonoscreen.errors import InputError, check_range


def _vec(name, v) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(name, f"{v!r} is not a finite 3-vector")
    return a


@dataclass(frozen=True)
class SizeClass:
    """Diameters uniform in [lower, upper] [m]; ``fraction`` of the feed (number or mass)."""

    lower: float
    upper: float
    fraction: float

    def __post_init__(self) -> None:
        check_range("size_class.lower", self.lower, 0.0, low_open=True, unit="m")
        check_range("size_class.upper", self.upper, self.lower, unit="m")
        check_range("size_class.fraction", self.fraction, 0.0, low_open=True)

    def mean_cube(self) -> float:
        """E[d³] of a diameter uniform in [lower, upper] [m³]."""
        return self.mean_power(3)

    def mean_power(self, n: int) -> float:
        """E[dⁿ] of a diameter uniform in [lower, upper] [mⁿ]."""
        a, b = self.lower, self.upper
        return a**n if b == a else (b ** (n + 1) - a ** (n + 1)) / ((n + 1.0) * (b - a))


@dataclass(frozen=True)
class UniformDensity:
    """Densities uniform in [low, high] [kg/m³]."""

    low: float
    high: float

    def __post_init__(self) -> None:
        check_range("density.low", self.low, 0.0, 3e4, low_open=True, unit="kg/m3")
        check_range("density.high", self.high, self.low, 3e4, unit="kg/m3")

    def mean(self) -> float:
        return 0.5 * (self.low + self.high)

    def mean_square(self) -> float:
        """E[ρ²] [kg²/m⁶]."""
        return (self.low**2 + self.low * self.high + self.high**2) / 3.0

    def largest(self) -> float:
        return self.high

    def draw(self, rng, n: int) -> np.ndarray:
        return rng.uniform(self.low, self.high, n)


@dataclass(frozen=True)
class DiscreteDensity:
    """Densities ``values`` [kg/m³] with probabilities ∝ ``weights`` (e.g. gangue and ore)."""

    values: tuple[float, ...]
    weights: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.values) != len(self.weights) or not self.values:
            raise InputError("density", "values and weights must be non-empty and as long")
        for v in self.values:
            check_range("density.values", v, 0.0, 3e4, low_open=True, unit="kg/m3")
        for w in self.weights:
            check_range("density.weights", w, 0.0, low_open=True)

    def mean(self) -> float:
        w = np.asarray(self.weights) / np.sum(self.weights)
        return float(np.dot(w, self.values))

    def mean_square(self) -> float:
        """E[ρ²] [kg²/m⁶]."""
        w = np.asarray(self.weights) / np.sum(self.weights)
        return float(np.dot(w, np.square(self.values)))

    def largest(self) -> float:
        return max(self.values)

    def draw(self, rng, n: int) -> np.ndarray:
        w = np.asarray(self.weights) / np.sum(self.weights)
        return np.asarray(self.values)[rng.choice(len(w), n, p=w)]


@dataclass(frozen=True)
class Feed:
    """Particles inserted in the box [lo, hi] [m] (centres; the whole sphere inside).

    Parameters
    ----------
    lo, hi : the region [m]
    classes : ``SizeClass`` rows; the class index is the particle's ``size_class``
    density : ``UniformDensity`` or ``DiscreteDensity``; each particle's density is its ``tag``
    mass_rate : [kg/s], from step ``start`` on; or
    count : particles inserted at once at step ``start``
    basis : 'number' or 'mass': what the class fractions mean
    velocity : initial velocity [m/s]
    material : index of the particles' material in the system
    attempts : placement tries per particle per event
    largest_first : a count feed draws all its particles at once and places them from the
        largest down (random sequential addition then reaches a solids fraction of 0.3 in a
        polydisperse region); one that finds no place is drawn again at the next event
    floc : ``dem.flocs.FlocRule``: fine draws fed as flocs (a floc counts its n spheres, so a
        count feed may exceed its count by up to n − 1); None: single spheres
    """

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    classes: tuple[SizeClass, ...]
    density: UniformDensity | DiscreteDensity
    mass_rate: float | None = None
    count: int | None = None
    start: int = 0
    basis: str = "number"
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    material: int = 0
    attempts: int = 200
    largest_first: bool = False
    floc: object = field(default=None, repr=False)  #: in the population's fingerprint

    def __post_init__(self) -> None:
        lo, hi = _vec("feed.lo", self.lo), _vec("feed.hi", self.hi)
        if np.any(hi <= lo):
            raise InputError("feed.hi", f"{self.hi!r} is not above feed.lo = {self.lo!r}")
        if not self.classes:
            raise InputError("feed.classes", "is empty")
        if (self.mass_rate is None) == (self.count is None):
            raise InputError("feed", "give one of mass_rate [kg/s] or count")
        if self.mass_rate is not None:
            check_range("feed.mass_rate", self.mass_rate, 0.0, 1e6, low_open=True, unit="kg/s")
        if self.count is not None:
            check_range("feed.count", self.count, 1, 10_000_000)
        if self.basis not in ("number", "mass"):
            raise InputError("feed.basis", f"{self.basis!r}; allowed 'number', 'mass'")
        check_range("feed.start", self.start, 0)
        check_range("feed.attempts", self.attempts, 1, 100_000)
        if self.largest_first and self.count is None:
            raise InputError("feed.largest_first", "is for a count feed (all at once)")
        _vec("feed.velocity", self.velocity)
        r_max = 0.5 * max(c.upper for c in self.classes)
        if np.any(hi - lo < 2 * r_max):
            raise InputError(
                "feed.hi", f"the region is narrower than the largest sphere {r_max * 2:g} m"
            )

    def class_probabilities(self) -> np.ndarray:
        """Probability of each class per particle drawn (mass fractions w_k become ∝ w_k/E[d³])."""
        w = np.array([c.fraction for c in self.classes], float)
        if self.basis == "mass":
            w = w / np.array([c.mean_cube() for c in self.classes])
        return w / w.sum()

    def draw(self, rng, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """n (diameter [m], density [kg/m³], class) draws."""
        k = rng.choice(len(self.classes), n, p=self.class_probabilities())
        lower = np.array([c.lower for c in self.classes])[k]
        upper = np.array([c.upper for c in self.classes])[k]
        d = lower + (upper - lower) * rng.random(n)
        return d, self.density.draw(rng, n), k

    def smallest(self) -> tuple[float, float]:
        """(smallest radius [m], its lowest density [kg/m³]) the feed can insert."""
        rho = (
            self.density.low
            if isinstance(self.density, UniformDensity)
            else min(self.density.values)
        )
        return 0.5 * min(c.lower for c in self.classes), float(rho)

    def largest_radius(self) -> float:
        return 0.5 * max(c.upper for c in self.classes)


@dataclass(frozen=True)
class PlaneSink:
    """Removes a particle whose centre x has (x − point)·normal < 0 (normal: the kept side)."""

    name: str
    point: tuple[float, float, float]
    normal: tuple[float, float, float]

    def removes(self, pos: np.ndarray, radius=None, time: float = 0.0) -> np.ndarray:
        """Which centres ``pos`` [m] it removes (the radii and time are not used)."""
        n = _vec(f"sink {self.name}.normal", self.normal)
        if not np.linalg.norm(n) > 0:
            raise InputError(f"sink {self.name}.normal", f"{self.normal!r} is not a direction")
        return (pos - _vec(f"sink {self.name}.point", self.point)) @ n < 0.0


@dataclass(frozen=True)
class BoxSink:
    """Removes a particle whose centre is inside [lo, hi] (or outside, ``inside=False``)."""

    name: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    inside: bool = True

    def removes(self, pos: np.ndarray, radius=None, time: float = 0.0) -> np.ndarray:
        """Which centres ``pos`` [m] it removes (the radii and time are not used)."""
        lo, hi = _vec(f"sink {self.name}.lo", self.lo), _vec(f"sink {self.name}.hi", self.hi)
        within = np.all((pos >= lo) & (pos <= hi), axis=1)
        return within if self.inside else ~within


@dataclass(frozen=True)
class DeckSink:
    """Removes a particle wholly below a moving deck (``dem.deck.Deck``): its centre more than
    its radius below the deck's bottom surface, n < −t − r, n along the deck's normal from its
    top surface at the deck's current offset: the passage as the screen meter sees it, taken
    at once (a fine particle in draining water would need a second to reach a plane below the
    deck's stroke)."""

    name: str
    deck: object

    def removes(self, pos: np.ndarray, radius: np.ndarray, time: float) -> np.ndarray:
        """Which spheres (centres ``pos`` [m], ``radius`` [m]) are below the deck at ``time``."""
        from sonoscreen.dem.deck import deck_frame

        n = deck_frame(self.deck.angle)[2]
        height = (pos - np.asarray(self.deck.origin) - self.deck.offset(time)) @ n
        return height < -self.deck.thickness - radius


@dataclass(frozen=True)
class Population:
    """Feeds, sinks and refeeds, applied every ``interval`` steps; ``seed`` for the draws."""

    feeds: tuple[Feed, ...] = ()
    sinks: tuple[PlaneSink | BoxSink | DeckSink, ...] = ()
    interval: int = 100
    seed: int = 0
    refeeds: tuple = ()  #: ``dem.refeed.Refeed`` rows

    def __post_init__(self) -> None:
        check_range("population.interval", self.interval, 1, 10_000_000)
        names = [s.name for s in self.sinks]
        if len(set(names)) != len(names):
            raise InputError("population.sinks", f"duplicate names in {names}")
        for r in self.refeeds:
            if r.sink >= len(self.sinks):
                raise InputError("refeed.sink", f"{r.sink}; allowed range [0, {len(names) - 1}]")
        if not 0 <= int(self.seed) < 2**63:
            raise InputError("population.seed", f"{self.seed}; allowed 0 <= seed < 2^63")

    def fingerprint(self) -> np.ndarray:
        """The population's description as bytes of a string, for the system fingerprint."""
        flocs = [repr(f.floc) for f in self.feeds if f.floc is not None]
        return np.frombuffer((repr(self) + "".join(flocs)).encode(), np.uint8)


@dataclass
class Ledger:
    """Every particle of a run: fed, in the system or removed (see the module docstring)."""

    id: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    size_class: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    mass: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fed_step: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    source: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    removed_step: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sink: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    #: the refeeds' queue: removed particles waiting to be fed again (id, radius [m], density
    #: [kg/m³] (the tag), material, refeed index), oldest first
    pending: dict = field(default_factory=lambda: _empty_pending())

    _KEYS = ("id", "size_class", "mass", "fed_step", "source", "removed_step", "sink")

    def feed(self, ids, size_class, mass, step: int, source: int) -> None:
        """Record particles entering the run."""
        n = len(ids)
        self.id = np.concatenate([self.id, np.asarray(ids, np.int64)])
        self.size_class = np.concatenate([self.size_class, np.asarray(size_class, np.int64)])
        self.mass = np.concatenate([self.mass, np.asarray(mass, float)])
        self.fed_step = np.concatenate([self.fed_step, np.full(n, step, np.int64)])
        self.source = np.concatenate([self.source, np.full(n, source, np.int64)])
        self.removed_step = np.concatenate([self.removed_step, np.full(n, -1, np.int64)])
        self.sink = np.concatenate([self.sink, np.full(n, -1, np.int64)])

    def remove(self, ids, step: int, sink: int) -> None:
        """Record particles leaving through ``sink`` (index in the population's sinks)."""
        rows = np.searchsorted(self.id, ids)  # ids are fed in increasing order
        if np.any(self.removed_step[rows] >= 0):
            raise InputError("ledger", "a particle was removed twice")
        self.removed_step[rows] = step
        self.sink[rows] = sink

    def check(self, ids: np.ndarray, mass: np.ndarray, size_class: np.ndarray) -> None:
        """Raise ``AssertionError`` unless the particles in the system (their ``ids``, masses
        and classes) are exactly the fed ones not removed."""
        live = self.removed_step < 0
        order = np.argsort(ids)
        if not np.array_equal(self.id[live], ids[order]):
            raise AssertionError("ledger: the particles in the system are not fed − removed")
        if not (np.array_equal(self.mass[live], mass[order])
                and np.array_equal(self.size_class[live], size_class[order])):  # fmt: skip
            raise AssertionError("ledger: a particle's mass or class changed")

    def totals(self, n_sinks: int, sink_names=None) -> dict:
        """Per class: fed, in the system and removed by each sink, number and mass [kg]."""
        out = {}
        names = list(sink_names or range(n_sinks))
        for k in np.unique(self.size_class):
            sel = self.size_class == k
            live = sel & (self.removed_step < 0)
            row = {
                "fed_number": int(sel.sum()),
                "fed_mass": math.fsum(self.mass[sel]),
                "in_system_number": int(live.sum()),
                "in_system_mass": math.fsum(self.mass[live]),
            }
            for s in range(n_sinks):
                gone = sel & (self.sink == s)
                row[f"removed_number {names[s]}"] = int(gone.sum())
                row[f"removed_mass {names[s]}"] = math.fsum(self.mass[gone])
            out[int(k)] = row
        return out

    def queue(self, ids, radius, tag, material, refeed: int) -> None:
        """Particles removed for ``refeed``, to be fed again."""
        add = {"id": ids, "radius": radius, "tag": tag, "material": material,
               "refeed": np.full(len(ids), refeed)}  # fmt: skip
        for k, v in add.items():
            self.pending[k] = np.concatenate([self.pending[k], np.asarray(v, _PENDING[k])])

    def to_checkpoint(self) -> dict:
        out = {f"ledger_{k}": getattr(self, k).copy() for k in self._KEYS}
        out.update({f"ledger_pending_{k}": v.copy() for k, v in self.pending.items()})
        return out

    @classmethod
    def from_checkpoint(cls, data: dict) -> Ledger:
        dtypes = {"mass": float}
        led = cls(**{k: np.array(data[f"ledger_{k}"], dtypes.get(k, np.int64)) for k in cls._KEYS})
        if "ledger_pending_id" in data:  # checkpoints of runs without refeeds may lack it
            led.pending = {k: np.array(data[f"ledger_pending_{k}"], t) for k, t in _PENDING.items()}
        return led


#: The columns of the refeeds' queue and their types.
_PENDING = {"id": np.int64, "radius": float, "tag": float, "material": np.int64,
            "refeed": np.int64}  # fmt: skip


def _empty_pending() -> dict:
    return {k: np.zeros(0, t) for k, t in _PENDING.items()}


def _free(x, r, pos, rad, length, periodic) -> bool:
    """No overlap of a sphere (x, r) with the spheres (pos, rad) (minimum image)."""
    if pos.shape[0] == 0:
        return True
    d = pos - x
    for a in range(3):
        if periodic[a]:
            d[:, a] -= length[a] * np.round(d[:, a] / length[a])
    return bool(np.all((d * d).sum(axis=1) >= (r + rad) ** 2))


def find_place(ctx, rng, lo, hi, r: float, attempts: int, pos: list, rad: list):
    """A centre drawn uniformly in [lo, hi] [m] for a sphere of radius ``r`` [m] that overlaps
    none of the spheres (``pos``, ``rad``: lists of arrays, minimum image) and no wall of
    ``ctx``'s system at its time; None after ``attempts`` tries."""
    system = ctx.system
    length = np.asarray(system.domain.length, float)
    kinds, params = system.wall_arrays()
    all_pos, all_rad = np.concatenate(pos), np.concatenate(rad)
    for _ in range(attempts):
        x = rng.uniform(lo, hi)
        if not _free(x, r, all_pos, all_rad, length, system.domain.periodic):
            continue
        if all(system.wall_geometry(kinds[w], params[w], ctx.time, *x)[0] >= r
               for w in range(len(kinds))):  # fmt: skip
            return x
    return None


def add_particle(ctx, new, pos, rad, x, velocity, r, m, material, size_class, tag, source):
    """Append a sphere at ``x`` [m] to the event's ``new`` rows (and to ``pos``, ``rad``) with a
    new permanent id, and enter it in the ledger as fed by ``source``."""
    pos.append(x[None, :])
    rad.append(np.array([r]))
    for key, value in (("position", x), ("velocity", np.asarray(velocity, float)),
                       ("radius", r), ("mass", m), ("inertia", 0.4 * m * r * r),
                       ("material", material), ("size_class", size_class), ("tag", tag),
                       ("ids", ctx._next_id)):  # fmt: skip
        new[key].append(value)
    ctx.ledger.feed([ctx._next_id], [size_class], [m], ctx.step, source)
    ctx._next_id += 1


def _largest_first(feed: Feed, rng, n: int) -> list:
    """``n`` draws of ``feed`` as (d, ρ, k) one-element triples, the largest last."""
    d, rho, k = feed.draw(rng, n)
    order = np.argsort(d, kind="stable")
    return [(d[i : i + 1], rho[i : i + 1], k[i : i + 1]) for i in order]


def population_event(ctx) -> None:
    """Apply the sinks, then the feeds, of ``ctx.system.population`` at the current step of
    ``ctx`` (a ``dem.engine.Context``), updating its ledger and re-making its arrays."""
    system = ctx.system
    pop = system.population
    step = ctx.step
    gone = np.zeros(ctx.n, bool)
    back = {r.sink: i for i, r in enumerate(pop.refeeds)}
    for s, sink in enumerate(pop.sinks):
        hit = sink.removes(ctx.position, ctx.radius, ctx.time) & ~gone
        if hit.any():
            ctx.ledger.remove(ctx.ids[hit], step, s)
            gone |= hit
            if s in back:
                ctx.ledger.queue(ctx.ids[hit], ctx.radius[hit], ctx.tag[hit],
                                 ctx.material[hit], back[s])  # fmt: skip
    pos = [ctx.position[~gone]]
    rad = [ctx.radius[~gone]]
    keys = ("position", "velocity", "radius", "mass", "inertia", "material", "size_class",
            "tag", "ids")  # fmt: skip
    new: dict[str, list] = {k: [] for k in keys}
    for f, feed in enumerate(pop.feeds):
        if step < feed.start or (feed.count is not None and ctx._feed_count[f] >= feed.count):
            continue
        target = (
            math.inf if feed.mass_rate is None else feed.mass_rate * (step - feed.start) * ctx.dt
        )
        rng = np.random.default_rng([int(pop.seed), f, step])
        lo, hi = np.asarray(feed.lo, float), np.asarray(feed.hi, float)
        queue = None
        if feed.largest_first:
            queue = _largest_first(feed, rng, feed.count - ctx._feed_count[f])
        while (
            (ctx._feed_count[f] < feed.count)
            if feed.count is not None
            else (ctx._feed_mass[f] < target)
        ):
            if queue is not None and not queue:
                break
            d, rho, k = queue.pop() if queue is not None else feed.draw(rng, 1)
            r = 0.5 * float(d[0])
            rule, material = feed.floc, feed.material
            if rule is not None and d[0] < rule.below and rng.random() < rule.seed_probability:
                placed = place_floc(ctx, rng, lo, hi, rule, r, feed.attempts, pos, rad)
                material = rule.material
            else:
                placed = find_place(ctx, rng, lo + r, hi - r, r, feed.attempts, pos, rad)
            if placed is None:
                if queue is not None:
                    continue  # a smaller one may fit; this one is drawn again next event
                break  # the region is full: try again at the next event
            m = 4.0 / 3.0 * np.pi * float(rho[0]) * r**3  # as ``ParticleState.spheres``
            for x in np.atleast_2d(placed):  # a sphere, or the members of a floc
                add_particle(ctx, new, pos, rad, x, feed.velocity, r, m, material,
                             int(k[0]), float(rho[0]), f)  # fmt: skip
                ctx._feed_mass[f] += m
                ctx._feed_count[f] += 1
    if len(ctx.ledger.pending["id"]):
        from sonoscreen.dem.refeed import place_pending

        place_pending(ctx, pos, rad, new)
    if not gone.any() and not new["radius"]:
        return
    add = {k: np.array(v) for k, v in new.items()}
    if new["radius"]:
        body = system.body
        weight = add["mass"].copy()
        if body.buoyancy:
            weight -= body.fluid.density * 4.0 / 3.0 * np.pi * add["radius"] ** 3
        add["force"] = weight[:, None] * np.asarray(body.gravity)[None, :]
    else:
        add = {}
    ctx._resize(~gone, add)
