"""The deck as four contacts (``dem.deck_sides``, ``Deck.sides``, ``deck.contacts = "sides"``).

Oracles: the whole deck's kernel (``dem.deck.deck_walls``, itself checked against a brute-force
model of the webs in ``test_dem_deck.py``): outside the solid the nearest of the four sides is
the deck's nearest point, distance and normal; the geometry of a sphere on an aperture's four
edges (its centre at √((r − δ)² − (a/2)²) above the top); Hertz's law on each edge with the
engine's effective modulus, F = (4/3) E* √r δ^{3/2}, balancing the weight.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sonoscreen.contact.effective import effective_modulus
from sonoscreen.dem.deck import WALL_DECK, Deck, deck_frame, deck_walls
from sonoscreen.dem.deck_sides import NO_CONTACT
from sonoscreen.dem.engine import Context, System, VelocityVerlet, recommended_time_step
from sonoscreen.dem.materials import Material, MaterialPair
from sonoscreen.dem.state import Domain, ParticleState

A, WEB = 4e-3, 1e-3
DECKS = {
    "finite, thick, inclined": Deck("deck", "steel", 0.0301, 0.0201, 0.26, A, WEB, 0.5e-3),
    "finite, zero thickness": Deck("deck", "steel", 0.0301, 0.0201, 0.0, A, WEB),
    "slots": Deck(
        "deck", "steel", 0.05, 0.03, 0.1, 2e-3, 1.5e-3, 0.5e-3, shape="slot", slot_length=7e-3
    ),
    "unbounded, fine": Deck("deck", "steel", math.inf, math.inf, 0.0, 75e-6, 45e-6),
}


def _at(deck, pu, pv, pn):
    u, v, n = deck_frame(deck.angle)
    return np.asarray(deck.origin) + pu * u + pv * v + pn * n


def _all(deck, x):
    """The whole deck's (distance, normal) and the four sides' at the global point x."""
    row = deck.params()
    whole = deck_walls(WALL_DECK, row, 0.0, *x)
    sides = [deck_walls(s.kind, row, 0.0, *x) for s in deck.sides()]
    return whole, sides


@pytest.mark.parametrize("name", list(DECKS))
def test_the_nearest_side_is_the_decks_nearest_point(name):
    """4000 random centres around the panel (beyond its edges too): outside the solid the
    smallest distance of the four sides is the deck's, and so is that side's normal."""
    deck = DECKS[name]
    rng = np.random.default_rng(7)
    length = deck.length if math.isfinite(deck.length) else 3 * deck.pitch[0]
    width = deck.width if math.isfinite(deck.width) else 3 * deck.pitch[1]
    scale = max(deck.pitch)
    outside = 0
    for _ in range(4000):
        pu = rng.uniform(-0.1, 1.1) * length
        pv = rng.uniform(-0.6, 0.6) * width
        pn = rng.uniform(-deck.thickness - 0.4 * scale, 0.4 * scale)
        whole, sides = _all(deck, _at(deck, pu, pv, pn))
        if not whole[0] > 0.0:
            continue
        outside += 1
        near = min(range(4), key=lambda k: sides[k][0])
        assert sides[near][0] == pytest.approx(whole[0], rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(sides[near][1:4], whole[1:4], atol=1e-9)
    assert outside > 3000


def test_a_sphere_on_the_top_touches_one_side():
    """Centres 0.99 r over the webs' top (the deck's nearest point on the top face), all over
    the panel, crossings and joins included: exactly one side is within r (no ghost contact
    at a seam)."""
    deck = DECKS["finite, thick, inclined"]
    rng = np.random.default_rng(8)
    on_top = 0
    for _ in range(6000):
        r = rng.uniform(0.3e-3, 3e-3)
        x = _at(deck, rng.uniform(0, deck.length), rng.uniform(-0.5, 0.5) * deck.width, 0.99 * r)
        whole, sides = _all(deck, x)
        if abs(whole[0] - 0.99 * r) > 1e-12:
            continue  # its nearest point is an aperture's edge, not the top
        on_top += 1
        assert sum(s[0] < r for s in sides) == 1
    assert on_top > 3000


def test_a_sphere_on_an_apertures_edges_touches_all_four():
    """A sphere of d = 1.25 a centred over an aperture: each side is an edge at
    √((a/2)² + h²), with its normal from the edge to the centre; the whole deck gives one."""
    deck = DECKS["finite, thick, inclined"]
    row = deck.params()
    cu, cv = row[21] + 2 * deck.pitch[0], row[28] + deck.pitch[1]  # an inner aperture's centre
    h = 1.4e-3
    whole, sides = _all(deck, _at(deck, cu, cv, h))
    edge = math.hypot(0.5 * A, h)
    u, v, n = deck_frame(deck.angle)
    towards = [h * n + 0.5 * A * v, h * n - 0.5 * A * v, h * n + 0.5 * A * u, h * n - 0.5 * A * u]
    for side, t in zip(sides, towards, strict=True):
        assert side[0] == pytest.approx(edge, rel=1e-12)
        np.testing.assert_allclose(side[1:4], t / edge, atol=1e-12)
    assert whole[0] == pytest.approx(edge, rel=1e-12)
    # a centre over the webs' crossing: the long web alone; the cross segments are seams
    _, sides = _all(deck, _at(deck, cu + 0.5 * deck.pitch[0], cv + 0.5 * deck.pitch[1], 1e-3))
    assert [s[0] == NO_CONTACT for s in sides].count(True) >= 2


def _resting(walls, r, rho, steps):
    mats = [Material("ore", 5e6, 0.25, rho), Material("steel", 2e11, 0.3, 7800.0)]
    pairs = [MaterialPair("ore", "ore", 0.5, 0.0), MaterialPair("ore", "steel", 0.3, 0.0)]
    h0 = math.sqrt(r * r - 0.25 * A * A)
    state = ParticleState.spheres(np.array([[0.0, 0.0, h0 + 2e-5]]), r, rho)
    system = System(state, Domain((-0.02, -0.02, -0.02), (0.02, 0.02, 0.02)), mats, pairs,
                    walls, gravity=(0.0, 0.0, -9.81), wall_geometry=deck_walls,
                    overlap_tolerance=0.05)  # fmt: skip
    ctx = Context(system, VelocityVerlet(recommended_time_step(system)), threads=1)
    ctx.run(steps)
    return ctx, mats


def test_an_oversize_sphere_rests_on_four_edges_by_hertz():
    """d = 1.25 a dropped 20 µm onto an aperture of a still, horizontal, unbounded deck,
    frictionless, damped (e = 0.3), 0.2 s: with the four sides it comes to rest on the four
    edges, centred, its height within 1 % of the overlap δ from the four Hertz forces that
    carry its weight, 4 F(δ) h/(r − δ) = m g."""
    r, rho = 0.625 * A, 2600.0
    deck = Deck("deck", "steel", math.inf, math.inf, 0.0, A, WEB, 0.5e-3)
    ctx, mats = _resting(deck.sides(), r, rho, 0)
    ctx.run(int(0.2 / ctx.dt))
    e_star = effective_modulus(mats[0].young_modulus, mats[0].poisson_ratio,
                               mats[1].young_modulus, mats[1].poisson_ratio)  # fmt: skip
    weight = rho * 4.0 / 3.0 * math.pi * r**3 * 9.81

    def balance(delta):
        h = math.sqrt((r - delta) ** 2 - 0.25 * A * A)
        return 4.0 * 4.0 / 3.0 * e_star * math.sqrt(r) * delta**1.5 * h / (r - delta) - weight

    delta = brentq(balance, 1e-12, 1e-4, xtol=1e-16)
    height = math.sqrt((r - delta) ** 2 - 0.25 * A * A)
    x = ctx.position[0]
    assert abs(x[2] - height) < 0.01 * delta
    assert np.all(np.abs(x[:2]) < 1e-9)  # centred: the four edges balance across
    assert np.linalg.norm(ctx.velocity[0]) < 1e-6


def test_a_screen_case_with_sides_builds_four_deck_walls():
    """``[deck] contacts = "sides"``: the engine gets the deck's four sides in place of the
    deck (the planes unchanged), none of them skipped by the near-wall flags."""
    import tomllib
    from pathlib import Path

    from sonoscreen.config.base import validate_config
    from sonoscreen.config.screen import ScreenCase
    from sonoscreen.dem.wall_near import SWEEP_MARGIN, sweep_rows
    from sonoscreen.scenario.screen_build import build

    text = (Path(__file__).parents[2] / "examples" / "screen_short.toml").read_text()
    data = tomllib.loads(text)
    nearest = build(validate_config(ScreenCase, data)).system.walls
    data["deck"]["contacts"] = "sides"
    walls = build(validate_config(ScreenCase, data)).system.walls
    assert [w.kind for w in walls[:4]] == [WALL_DECK + k for k in (1, 2, 3, 4)]
    assert nearest[0].kind == WALL_DECK and walls[4:] == nearest[1:]
    assert all(w.params().tobytes() == nearest[0].params().tobytes() for w in walls[:4])
    assert np.all(np.isinf(sweep_rows(walls[:4], 1e-3)[:, SWEEP_MARGIN]))
