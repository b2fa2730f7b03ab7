"""The products of ``sonoscreen screen`` recomputed from the run's own ledger.

One run of the tiny deck of ``tests/physics/test_screen_run.py`` (40 spheres of 2-2.2 and 5 mm
on 4 mm apertures; its deck, feed and contacts, so the same compiled step loop) in water
flowing down the deck (``[pulp]``: 2e-5 m³/s, 0.3 of it over the end), densities uniform in
2700-5000 kg/m³ so that every grain is a quartz-magnetite mix with its own grade, for 0.2 s.
From the final checkpoint's ledger (each particle's mass, class, sink) and the meter's
diameters and densities by id, independently of ``scenario.screen_products``:

- the products' water is the input's split of ρ_w Q_w (ρ_w of water at 20 °C, 998.21 kg/m³,
  IAPWS-95), a dry case's None;
- the Fe grade by class of each product is Σ m_i Fe(ρ_i)/Σ m_i with Fe(ρ_i) from
  ``materials.OreMix`` (relative 1e-12); a class a product lacks has None, not 0;
- the feed's target per class is N p_k particles and N p_k E[ρ] π/6 E[d³ | k] of mass, N the
  case's count (the rate would feed more by the end); the feed is short of it in a crowded
  region, the coarse class more than the fines, and says so (``FeedShortfallWarning``);
- η and the partition per class (fraction of those that left that went to the oversize) are
  the ledger's masses (relative 1e-12), and the fitted d50 lies between the sizes of the two
  classes between which the partition crosses 0.5.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import warnings

import numpy as np
import pytest

from sonoscreen.config.base import validate_config
from sonoscreen.config.screen import ScreenCase
from sonoscreen.dem.checkpoint import read_checkpoint
from sonoscreen.dem.reporters import latest_checkpoint

CASE = """
seed = 5
duration = "0.2 s"
time_step = "2.5e-5 s"
event_interval = 200
[deck]
length = "30 mm"
width = "20 mm"
angle = "15 deg"
aperture = "4 mm"
web = "1 mm"
thickness = "0.5 mm"
[vibration]
amplitude = "1 mm"
frequency = "25 Hz"
throw_angle = "60 deg"
[feed]
region_lo = ["3 mm", "3 mm", "4 mm"]
region_hi = ["20 mm", "17 mm", "15 mm"]
basis = "number"
classes = [
  { lower = "2 mm", upper = "2.2 mm", fraction = 0.6 },
  { lower = "5 mm", upper = "5 mm", fraction = 0.4 },
]
density = { kind = "uniform", low = "2700 kg/m3", high = "5000 kg/m3" }
count = 40
mass_rate = "0.05 kg/s"
velocity = ["0.1 m/s", "0 m/s", "-0.2 m/s"]
[particle]
young_modulus = "5 MPa"
poisson_ratio = 0.25
[wall]
young_modulus = "5 MPa"
poisson_ratio = 0.25
[contact]
restitution = 0.5
sliding_friction = 0.5
rolling_friction = 0.05
rolling = "cdt"
[output]
vtk_every = "0.2 s"
checkpoint_every = "0.1 s"
[measure]
section_length = "10 mm"
[pulp]
viscosity = "water"
water_rate = "2e-5 m3/s"
water_to_oversize = 0.3
"""
RHO_WATER_20C = 998.21  # [kg/m³], IAPWS-95 at 293.15 K and 0.1 MPa
APERTURE = 4e-3


def _case(text: str = CASE) -> ScreenCase:
    return validate_config(ScreenCase, tomllib.loads(text), source="products case")


@pytest.fixture(scope="module")
def products(tmp_path_factory):
    """The run's record, and its final ledger with each particle's diameter and density."""
    from sonoscreen.scenario.screen import run

    folder = tmp_path_factory.mktemp("products") / "run"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rec = run(_case(), out=folder)
    assert not caught, [str(w.message) for w in caught]  # nothing short, nothing else
    ck = read_checkpoint(latest_checkpoint(folder / "checkpoints"))
    assert int(ck["step"]) == rec.step
    meter = np.load(folder / "checkpoints" / f"meter_{rec.step:012d}.npz")
    ids = ck["ledger_id"]
    led = {
        "mass": ck["ledger_mass"],
        "cls": ck["ledger_size_class"],
        "sink": ck["ledger_sink"],
        "diameter": meter["diameter"][ids],
        "density": meter["density"][ids],
    }
    return rec, led


def test_the_run_screens_both_ways(products):
    rec, led = products
    assert (led["sink"] == 0).sum() >= 3 and (led["sink"] == 1).sum() >= 1
    assert rec.undersize is not None and rec.oversize is not None
    # each particle's mass is its sphere's: density and diameter are those it was fed with
    np.testing.assert_allclose(
        led["density"] * math.pi * led["diameter"] ** 3 / 6.0, led["mass"], rtol=1e-12
    )
    assert np.all((led["density"] >= 2700.0) & (led["density"] <= 5000.0))


def test_products_carry_the_water_split_of_the_input(products):
    """(1 - s_o) ρ_w Q_w through the deck, s_o ρ_w Q_w over the end [kg/s]; the solids'
    flows are the ledger's masses over the simulated time."""
    rec, led = products
    flow = RHO_WATER_20C * 2e-5
    assert rec.undersize.water == pytest.approx(0.7 * flow, rel=1e-4)
    assert rec.oversize.water == pytest.approx(0.3 * flow, rel=1e-4)
    assert rec.undersize.water + rec.oversize.water == pytest.approx(flow, rel=1e-4)
    for s, stream in ((0, rec.undersize), (1, rec.oversize)):
        solids = [led["mass"][(led["sink"] == s) & (led["cls"] == k)].sum() for k in (1, 0)]
        np.testing.assert_allclose(stream.solids, np.array(solids) / rec.time, rtol=1e-12)
        assert stream.to_dict()["water"] == stream.water


def test_a_dry_screen_has_no_product_water():
    from sonoscreen.scenario.screen_build import build
    from sonoscreen.scenario.screen_products import product_water

    dry = _case(CASE.split("[pulp]")[0])
    assert product_water(dry, build(dry).deck) == (None, None)


def test_fe_by_class_from_each_grains_density(products):
    """Σ m_i Fe(ρ_i)/Σ m_i per product and class (coarse to fine: 5 mm, then 2-2.2 mm), Fe(ρ)
    of the quartz-magnetite ``OreMix`` (the case's default gangue); None where a product has
    none of a class, in the record and in its JSON (where the Stream holds a placeholder)."""
    from sonoscreen.materials import OreMix

    rec, led = products
    ore = OreMix()
    fe = np.array([ore.grade_from_density(r) for r in led["density"]])
    assert rec.fe_from_density
    d = rec.to_dict()
    for s, name in ((0, "undersize"), (1, "oversize")):
        stream = getattr(rec, name)
        for i, k in enumerate((1, 0)):
            sel = (led["sink"] == s) & (led["cls"] == k)
            got = rec.fe_by_class[name][i]
            if not sel.any():
                assert got is None and d[name]["fe"][i] is None, (name, k)
                continue
            want = np.sum(led["mass"][sel] * fe[sel]) / np.sum(led["mass"][sel])
            assert got == pytest.approx(want, rel=1e-12), (name, k)
            assert stream.fe[i] == pytest.approx(want, rel=1e-12)
            assert d[name]["fe"][i] == pytest.approx(want, rel=1e-12)
            assert 0.0 < got < ore.mineral_fe
    assert rec.fe_by_class["undersize"][0] is None  # no 5 mm grain passes a 4 mm aperture
    head = np.sum(led["mass"][led["sink"] == 0] * fe[led["sink"] == 0])
    assert d["undersize"]["head_grade"] == pytest.approx(
        head / np.sum(led["mass"][led["sink"] == 0]), rel=1e-12
    )


def test_an_unknown_grade_is_none_not_zero(products):
    """A density no quartz-magnetite mix has (2000 kg/m³, lighter than quartz) has no grade:
    None for its class, and the product's head grade is None where a class with solids has
    none."""
    from sonoscreen.materials import OreMix
    from sonoscreen.scenario.screen_products import class_grade

    m = np.array([1e-6, 2e-6])
    assert class_grade(OreMix(), np.array([2000.0, 3000.0]), m) is None
    assert class_grade(OreMix(), np.array([]), np.array([])) is None
    rec, _ = products
    unknown = dict(rec.fe_by_class, oversize=[None, *rec.fe_by_class["oversize"][1:]])
    d = dataclasses.replace(rec, fe_by_class=unknown).to_dict()
    assert d["oversize"]["fe"][0] is None and d["oversize"]["head_grade"] is None


def test_efficiency_and_partition_from_the_ledger(products):
    """η = mass of grains finer than the aperture in the undersize / their mass fed; the
    partition per class = oversize mass / (undersize + oversize mass) at the class's mean
    diameter; d50 between the two classes whose partition brackets 0.5."""
    rec, led = products
    fine = led["diameter"] < APERTURE
    eta = led["mass"][fine & (led["sink"] == 0)].sum() / led["mass"][fine].sum()
    assert rec.efficiency == pytest.approx(eta, rel=1e-12)
    sizes, part = [], []
    for k in (0, 1):
        u = led["mass"][(led["cls"] == k) & (led["sink"] == 0)].sum()
        o = led["mass"][(led["cls"] == k) & (led["sink"] == 1)].sum()
        if u + o > 0:
            sizes.append(led["diameter"][led["cls"] == k].mean())
            part.append(o / (u + o))
    p = rec.partition
    np.testing.assert_allclose(p.sizes, sizes, rtol=1e-12)
    np.testing.assert_allclose(p.partition, part, rtol=1e-12)
    order = np.argsort(sizes)
    s, e = np.array(sizes)[order], np.array(part)[order]
    cross = [i for i in range(len(s) - 1) if (e[i] - 0.5) * (e[i + 1] - 0.5) <= 0]
    assert cross, "the partition does not cross 0.5"
    i = cross[0]
    assert s[i] <= p.d50 <= s[i + 1]
    assert rec.summary()["d50"] == p.d50


def _target_mass(n: float, p: float, lower: float, upper: float, rho_mean: float) -> float:
    """N p E[ρ] π/6 E[d³] [kg] for diameters uniform in [lower, upper] [m]."""
    cube = lower**3 if upper == lower else (upper**4 - lower**4) / (4.0 * (upper - lower))
    return n * p * rho_mean * math.pi / 6.0 * cube


def test_the_feed_reaches_its_target(products):
    """40 spheres by number 0.6/0.4 (the rate, 0.05 kg/s over 0.2 s, would feed more): the
    targets are 24 and 16 spheres of uniform density mean 3850 kg/m³, and all 40 were fed,
    each class within the draw's scatter (no warning: the fixture caught none)."""
    rec, led = products
    feed = rec.feed
    assert feed["target_number"] == pytest.approx([24.0, 16.0], rel=1e-12)
    want = [_target_mass(40, 0.6, 2e-3, 2.2e-3, 3850.0), _target_mass(40, 0.4, 5e-3, 5e-3, 3850.0)]
    assert feed["target_mass"] == pytest.approx(want, rel=1e-12)
    assert feed["fed_number"] == [int((led["cls"] == k).sum()) for k in (0, 1)]
    assert sum(feed["fed_number"]) == 40 and feed["short"] == [False, False]
    assert feed["fed_mass"] == [rec.ledger[str(k)]["fed_mass"] for k in (0, 1)]
    assert feed["duration"] == pytest.approx(sum(want) / 0.05, rel=1e-12)
    assert rec.summary()["feed"] == rec.to_dict()["feed"]


def test_a_crowded_feed_region_falls_short_and_warns():
    """The same deck fed 100 spheres at once into a region that holds a few of them (x 3-12,
    z 4-11 mm), 3 tries per sphere, for 0.05 s: the feed falls short, the 5 mm class more than
    the 2 mm one (a sphere that finds no place is dropped and the next event draws afresh),
    and the run warns naming the class."""
    from sonoscreen.scenario.screen import run
    from sonoscreen.scenario.screen_products import FeedShortfallWarning

    text = CASE.split("[pulp]")[0]
    for old, new in (('region_hi = ["20 mm", "17 mm", "15 mm"]',
                      'region_hi = ["12 mm", "17 mm", "11 mm"]\nattempts = 3'),
                     ('count = 40\nmass_rate = "0.05 kg/s"', "count = 100"),
                     ('duration = "0.2 s"', 'duration = "0.05 s"')):  # fmt: skip
        assert old in text
        text = text.replace(old, new)
    with pytest.warns(FeedShortfallWarning, match=r"feed short: .*class 1 \(5000-5000 um\)"):
        rec = run(_case(text))
    feed = rec.feed
    assert feed["target_number"] == pytest.approx([60.0, 40.0], rel=1e-12)
    assert feed["duration"] is None  # all at once
    assert feed["short"][1]
    got = np.array(feed["fed_mass"]) / np.array(feed["target_mass"])
    assert got[1] < got[0] < 1.0
    assert feed["target_mass"][1] - feed["fed_mass"][1] > feed["tolerance_mass"][1] > 0


TABLE = """# top_um = 6000
sieve_um,mass_t_h,fe_pct
5000,1.0,40
3000,2.0,45
2000,3.0,50
0,4.0,55
"""


def _table_case(tmp_path, classes: str, fraction: bool = False):
    path = tmp_path / "feed.csv"
    path.write_text(TABLE)
    text = CASE.split("[pulp]")[0].replace('basis = "number"\n', f'stream = "{path}"\n')
    old = text[text.index("classes = [") : text.index("]\ndensity") + 2]
    return text.replace(old, f"classes = [{classes}]\n")


def test_the_feed_takes_its_class_fractions_from_a_size_table(tmp_path):
    """``feed.stream``: each class gets the table's mass between its lower and upper size, on
    the cumulative curve linear in log size between sieves (6000/5000/3000/2000/0 um holding
    1, 2, 3, 4 t/h: 40 % passes 2 mm, 70 % 3 mm, 90 % 5 mm), normalised over the classes,
    by mass; a class outside the table or a fraction beside it is refused, naming it."""
    from sonoscreen.config import ConfigError
    from sonoscreen.errors import InputError
    from sonoscreen.scenario.screen_build import build

    classes = '{ lower = "2 mm", upper = "2.2 mm" }, { lower = "4.5 mm", upper = "5 mm" }'
    setup = build(_case(_table_case(tmp_path, classes)))
    fine = 0.3 * math.log(2.2 / 2.0) / math.log(3.0 / 2.0)
    coarse = 0.9 - (0.7 + 0.2 * math.log(4.5 / 3.0) / math.log(5.0 / 3.0))
    feed = setup.system.population.feeds[0]
    assert feed.basis == "mass"
    got = [c.fraction for c in feed.classes]
    assert got == pytest.approx([fine / (fine + coarse), coarse / (fine + coarse)], rel=1e-12)
    with pytest.raises(InputError, match=r"feed\.classes\[1\]: .*allowed range \[0, 6000\] um"):
        build(_case(_table_case(tmp_path, classes.replace("4.5 mm", "6.5 mm").replace(
            '"5 mm"', '"7 mm"'))))  # fmt: skip
    with pytest.raises(ConfigError, match=r"classes\[0\]\.fraction: not used with feed\.stream"):
        _case(_table_case(tmp_path, classes.replace('"2.2 mm" }', '"2.2 mm", fraction = 1 }')))
