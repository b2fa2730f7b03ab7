"""The screen case (``config.screen``, ``scenario.screen_build``): the bundled cases build, the
dry coarse case is LIGGGHTS's own (``shared/liggghts/screen/in.screen``), bad input names its
field. No run: nothing here compiles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from sonoscreen.config import ConfigError, load_toml, read_toml, validate_config
from sonoscreen.config.screen import ScreenCase
from sonoscreen.errors import InputError
from sonoscreen.scenario.screen import build_case
from sonoscreen.scenario.screen_build import build

EXAMPLES = Path(__file__).parents[2] / "examples"
DRY = EXAMPLES / "screen_dry_coarse.toml"


@pytest.fixture(scope="module")
def dry():
    case = load_toml(DRY, ScreenCase)
    return case, build(case)


def test_examples_build():
    for path in sorted(EXAMPLES.glob("screen_*.toml")):
        case = load_toml(path, ScreenCase)
        setup = build_case(case)
        assert setup.steps >= 1 and setup.dt > 0
        agitation = setup.system.body.agitation
        if agitation is not None and agitation.active:
            # a collapse kicks the smallest, lightest sphere faster than anything else moves:
            # the contacts are checked at that speed and the kick is no explosion
            r = 0.5 * min(c.lower for c in case.feed.classes)
            kick = agitation.largest_kick(r, case.feed.density.low)
            assert setup.integrator.impact_speed == kick > setup.system.characteristic_speed()


def test_dry_coarse_is_the_liggghts_case(dry):
    """Time step, vibration, deck, walls, feed count and sinks as in in.screen/make_stl.py."""
    _, s = dry
    # in.screen: DT = 0.2 * PI*0.001*sqrt(2700/2.0e6)/(0.1631*0.25+0.8766)
    t_r = math.pi * 0.001 * math.sqrt(2700 / 2.0e6) / (0.1631 * 0.25 + 0.8766)
    assert s.dt == pytest.approx(0.2 * t_r, rel=1e-6)
    # wiggle amplitude 0.0014142136 0. 0.0014142136, period 0.04
    a, b = s.deck.motion.axes(s.deck.angle)
    assert np.allclose(a, [0.0014142136, 0.0, 0.0014142136], atol=1e-10) and not b.any()
    assert s.deck.motion.frequency == pytest.approx(1 / 0.04)
    # make_stl.py: 60 x 20 apertures, pitch 5 mm, first hole [1, 5] mm, upper end at x = z = 0
    assert s.deck.counts == (60.0, 20.0)
    row = s.deck.params()
    assert row[21] == pytest.approx(0.003) and row[22] == pytest.approx(0.005)
    walls = {w.name: w for w in s.system.walls}
    assert walls["side_y0"].point[1] == 0 and walls["side_yw"].point[1] == pytest.approx(0.101)
    assert walls["back"].point[0] == pytest.approx(-0.002)
    # LIGGGHTS inserts mass / mass_expect particles; mass fractions 1/3 of 2, 3.5, 5 mm
    m = 2700 * math.pi / 6 * np.array([2e-3, 3.5e-3, 5e-3]) ** 3
    w = np.array([0.3333, 0.3334, 0.3333])
    expected = 0.15 * np.sum(w / m) / w.sum()
    assert s.fed_target == round(expected)
    feeds = s.system.population.feeds
    assert sum(f.count for f in feeds) + 1 == s.fed_target  # + the first particle
    per_batch = 0.3 * 400 * s.dt / s.mean_mass
    assert len(feeds) == math.ceil(s.fed_target / per_batch)
    sinks = {k.name: k for k in s.system.population.sinks}
    assert sinks["undersize"].point[2] == pytest.approx(-0.11)
    assert sinks["oversize"].point[0] == pytest.approx(0.30)
    assert s.steps == 60_000  # 1.5 s rounded up to whole events: in.screen's TEND_STEPS


def _bad(change: dict) -> str:
    data = read_toml(DRY)
    for key, value in change.items():
        node = data
        *path, last = key.split(".")
        for p in path:
            node = node[p]
        if value is None:
            node.pop(last)
        else:
            node[last] = value
    with pytest.raises(InputError) as exc:
        build(validate_config(ScreenCase, data, source="case"))
    return str(exc.value)


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"deck.pitch": "4 mm", "deck.web": None}, "deck", "leaves no web"),
        ({"deck.pitch": "5 mm"}, "deck", "give one of web"),
        ({"deck.aperture": "1 mm", "deck.web": "4 mm"}, "deck", "not larger than the web"),
        ({"deck.aperture": "1 mm", "deck.web": "1 mm"}, "deck", "allowed aperture range (0.001"),
        ({"deck.angle": "70 deg"}, "deck.angle", "allowed range"),
        ({"vibration.amplitude": "30 mm"}, "vibration.amplitude", "allowed range"),
        ({"vibration.frequency": "2 kHz"}, "vibration", "peak speed"),
        ({"deck.aperture": "0.2 m"}, "deck.aperture", "allowed range"),
        (
            {"feed.classes": [{"lower": "0.2 m", "upper": "0.2 m", "fraction": 1.0}]},
            "feed.classes[0].upper",
            "narrower than the deck",
        ),
        ({"feed.mass_rate": "30 kg/s"}, "feed.mass_rate", "allowed range"),
        ({"time_step": "2e-4 s"}, "time_step", "Rayleigh"),
        ({"feed.region_lo": ["12 mm", "6 mm", "-10 mm"]}, "feed.region_lo", "from the deck"),
        ({"feed.region_lo": ["12 mm", "-6 mm", "4 mm"]}, "feed.region_lo", "side walls"),
        (
            {
                "feed.region_lo": ["400 mm", "6 mm", "4 mm"],
                "feed.region_hi": ["430 mm", "95 mm", "30 mm"],
            },
            "feed.region_lo",
            "x (down the slope) = 0.4 m: the feed region is not over the deck; allowed range "
            "[0, 0.290744] m",
        ),
        (
            {"feed.region_hi": ["300 mm", "95 mm", "30 mm"]},
            "feed.region_hi",
            "x (down the slope) = 0.3 m: the feed region is not over the deck",
        ),
        (
            {"walls.sides": False, "feed.region_hi": ["60 mm", "110 mm", "30 mm"]},
            "feed.region_hi",
            "y (across) = 0.11 m: the feed region is not over the deck; allowed range [0, 0.101]",
        ),
        ({"sinks.oversize_x": "100 mm"}, "sinks.oversize_x", "discharge end"),
        ({"vibration.throw_angle": "100 deg"}, "vibration.throw_angle", "allowed range"),
    ],
)
def test_bad_input_names_its_field(change, field, words):
    msg = _bad(change)
    assert msg.split(":")[1].strip().startswith(field) or field in msg.split(": ")[0], msg
    assert words in msg, msg


def test_unknown_key_is_an_error():
    data = read_toml(DRY)
    data["deck"]["apertrue"] = "4 mm"
    with pytest.raises(ConfigError, match=r"deck\.apertrue: unknown key"):
        validate_config(ScreenCase, data)


def test_wet_sections_make_the_body_forces():
    """Without [pulp]/[ultrasound] the body is gravity alone (as System(gravity=g)); with a
    pulp, the medium's buoyancy and drag come from dem.wet.body_forces."""
    from sonoscreen.dem.bodyforces import BodyForces

    data = read_toml(DRY)
    dry_body = build(validate_config(ScreenCase, data)).system.body
    assert (
        dry_body.fingerprint().tobytes()
        == BodyForces(gravity=(0, 0, -9.81)).fingerprint().tobytes()
    )
    data["pulp"] = {"viscosity": "water"}
    wet = build(validate_config(ScreenCase, data)).system.body
    assert wet.buoyancy and wet.fluid.density == pytest.approx(998.2, abs=0.5)


def test_drag_limits_the_time_step():
    data = read_toml(DRY)
    data["pulp"] = {"viscosity": "water"}
    data["feed"]["classes"] = [{"lower": "50 um", "upper": "60 um", "fraction": 1.0}]
    # soft enough that the contact allows the step: tau = rho d^2 / (18 mu) ~ 3.8e-4 s
    data["particle"]["young_modulus"] = data["wall"]["young_modulus"] = "1 Pa"
    data["time_step"] = "2.5e-4 s"
    with pytest.raises(InputError, match=r"^time_step: .*response time"):
        build(validate_config(ScreenCase, data))
