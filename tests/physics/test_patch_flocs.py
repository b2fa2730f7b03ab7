"""Flocs on the periodic patch (``[patch]`` with ``[flocs]``, ``scenario.patch_build``): a dry
bed of 8 kg/m² of 2.4–2.6 mm spheres (60 % of them, by number, in tetrahedra) and 5 mm spheres
(90/10 by mass) on 4 × 4 pitches of a 4 mm mesh, vibrating, 0.1 s. A tetrahedron of spheres
of radius r is at least 3.40 r wide (the width of its centres' tetrahedron, edge 2r − δ₀, over
its two opposite edges, plus 2r), 4.08 mm here: no whole floc fits an aperture.

- the ledger is exact per class, by number and mass (fed = undersize + escaped + in the
  system), and a run stopped at step 2000 and resumed from its checkpoint is the whole run bit
  for bit (state, ledger and the flocs' measurements);
- without a dose the bonds (work of adhesion 3 J/m², a pull-off of ~42 fine spheres' weights)
  hold: no break-up event, no floc sphere passes, none goes through the deck bound;
- a dose with E_b = 10³⁰ J/m³ (its bond factor exp(−D/E_b) is 1 to the last bit) gives the run
  without a dose bit for bit;
- a uniform dose p = 4·10⁷ W/m³ at E_b = 10⁶ J/m³ breaks them: k_b > 0 beyond 3 SE, X falls,
  floc spheres pass and are fed again as free ore spheres (the bed's masses are its start's,
  sphere for sphere); the bonds go when the Dose's closed form says their pull-off has come
  down to the order of a fine sphere's weight;
- the patch's dose is the whole deck's at the patch's ``position`` (a table of p along the
  deck, the whole deck's Dose against the patch's, particle for particle);
- bad refeed and meter input names its field.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from sonoscreen.config import validate_config
from sonoscreen.config.screen import ScreenCase
from sonoscreen.dem.checkpoint import read_checkpoint
from sonoscreen.dem.cohesion import Dose, accumulate_dose
from sonoscreen.dem.reporters import latest_checkpoint
from sonoscreen.errors import InputError

CASE = """
seed = 3
duration = "0.1 s"
time_step = "2.5e-5 s"
event_interval = 100
[deck]
length = "300 mm"
width = "100 mm"
angle = "15 deg"
aperture = "4 mm"
web = "1 mm"
[vibration]
amplitude = "1 mm"
frequency = "25 Hz"
throw_angle = "60 deg"
[patch]
apertures_along = 4
apertures_across = 4
bed_load = "8 kg/m2"
position = "120 mm"
[feed]
basis = "mass"
classes = [
  { lower = "2.4 mm", upper = "2.6 mm", fraction = 0.9 },
  { lower = "5 mm", upper = "5 mm", fraction = 0.1 },
]
density = { kind = "uniform", low = "2650 kg/m3", high = "2650 kg/m3" }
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
[flocs]
fraction = 0.6
spheres = 4
work_of_adhesion = "3 J/m2"
breakup_energy = "1e6 J/m3"
[output]
vtk_every = "1 s"
checkpoint_every = "0.025 s"
[measure]
average_from = "0.02 s"
bed_every = "0.0025 s"
"""
STOP_AT = 2000
P, E_B = 4e7, 1e6  # the uniform dose [W/m3] and its E_b [J/m3]
STATE = ("position", "velocity", "angular_velocity", "id", "material", "ledger_id",
         "ledger_removed_step", "ledger_sink", "ledger_mass")  # fmt: skip


def _case() -> ScreenCase:
    import tomllib

    return validate_config(ScreenCase, tomllib.loads(CASE))


def _with_dose(setup, dose):
    return replace(setup, system=replace(setup.system, dose=dose))


def _run(case, setup, out, resume=False):
    """(record, final context) of ``scenario.screen.run``."""
    import contextlib

    from sonoscreen.scenario.screen import run

    got = []

    @contextlib.contextmanager
    def grab(ctx):
        got.append(ctx)
        yield

    rec = run(case, setup=setup, out=out, resume=resume, guard=grab)
    return rec, got[0]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from sonoscreen.scenario.patch_build import build_patch

    tmp = tmp_path_factory.mktemp("patch_flocs")
    case = _case()
    setup = build_patch(case)
    out = {"setup": setup, "tmp": tmp}
    out["plain"] = _run(case, setup, tmp / "plain")
    _run(case, replace(setup, steps=STOP_AT), tmp / "split")
    out["split"] = _run(case, setup, tmp / "split", resume=True)
    out["endless"] = _run(case, _with_dose(setup, Dose((P,), 1e30)), tmp / "endless")
    out["dosed"] = _run(case, _with_dose(setup, Dose((P,), E_B)), tmp / "dosed")
    return out


def _final(tmp, name):
    return read_checkpoint(latest_checkpoint(tmp / name / "checkpoints"))


def test_ledger_is_exact_and_a_resume_is_bit_for_bit(runs):
    for name in ("plain", "dosed"):
        rec, _ = runs[name]
        for k, row in rec.ledger.items():
            assert row["fed_number"] == row["undersize_number"] + row["escaped_number"] + \
                row["in_system_number"], (name, k)  # fmt: skip
            mass = row["undersize_mass"] + row["escaped_mass"] + row["in_system_mass"]
            assert math.isclose(row["fed_mass"], mass, rel_tol=1e-12), (name, k)
    whole, split = _final(runs["tmp"], "plain"), _final(runs["tmp"], "split")
    assert int(whole["step"]) == int(split["step"]) == runs["setup"].steps
    for key in STATE:
        assert np.array_equal(whole[key], split[key]), key
    a, b = runs["plain"][0], runs["split"][0]
    assert a.ledger == b.ledger
    for key in ("bound", "intact", "breakups", "exposure"):
        assert np.array_equal(a.flocs[key], b.flocs[key]), key


def test_the_fill_forms_the_case_flocs(runs):
    rec, _ = runs["plain"]
    f = rec.flocs
    assert f["time"][0] == 0.0 and f["fines"][0] > 100
    x0 = f["bound_fraction"][0]
    # X0 = 0.6 of the fine spheres: the floc seeds among the fine draws are binomial, q =
    # X0/(n - X0(n - 1)); by the delta method sd(X) = n q(1-q)... within 4 sd of M draws
    n, q = 4, 0.6 / (4 - 0.6 * 3)
    draws = f["fines"][0] - (n - 1) * f["bound"][0] / n  # seeds + single fines
    sd = n * math.sqrt(draws * q * (1 - q)) / (draws * (1 + (n - 1) * q) ** 2)
    assert abs(x0 - 0.6) < 4 * sd, (x0, sd)


def test_without_a_dose_no_bond_breaks_and_no_floc_passes(runs):
    f = runs["plain"][0].flocs
    assert f["breakup_events"] == 0
    assert f["floc_spheres_passed"] == 0 and f["passed_bound"] == 0
    # X falls only by the flocs thrown out of the box (fed again as free spheres)
    assert f["floc_spheres_escaped"] == int(np.sum(f["censored"]))


def test_an_endless_breakup_energy_is_no_dose_bit_for_bit(runs):
    a, b = _final(runs["tmp"], "plain"), _final(runs["tmp"], "endless")
    for key in STATE:
        assert np.array_equal(a[key], b[key]), key


def test_a_dose_breaks_the_flocs_and_the_broken_come_back_free(runs):
    rec, ctx = runs["dosed"]
    f = rec.flocs
    assert f["breakup_rate"] > 3 * f["breakup_rate_se"], (f["breakup_rate"], f["breakup_rate_se"])
    assert f["bound_fraction"][-1] < 0.5 * f["bound_fraction"][0]
    assert f["floc_spheres_passed"] > 0 and f["passed_bound"] == 0
    # every sphere fed again is ore (material 0); the floc spheres left are those never removed
    led = ctx.ledger
    mat = ctx.material[np.argsort(ctx.ids)]
    live = led.id[led.removed_step < 0]
    refed = np.isin(np.sort(ctx.ids), led.id[led.source >= 1])
    assert refed.any() and np.all(mat[refed] == 0)
    assert int((mat == 2).sum()) == f["floc_spheres_fed"] - f["floc_spheres_passed"] - \
        f["floc_spheres_escaped"]  # fmt: skip
    assert live.size == np.sort(ctx.ids).size
    # the bed's masses are its start's, sphere for sphere (in the system or queued)
    queued = np.isin(led.id, led.pending["id"])
    now = np.sort(np.concatenate([led.mass[led.removed_step < 0], led.mass[queued]]))
    assert np.array_equal(now, np.sort(led.mass[led.source < 1]))


def test_the_bonds_go_when_their_pull_off_falls_to_the_fines_weight(runs):
    """The closed form of the Dose's law: an SJKR bond's pull-off falls as P₀ exp(−3D/E_b)
    (∝ k_c³, ``dem.cohesion``), so under a uniform p a bond loaded by L lets go at
    t(L) = E_b ln(P₀/L)/(3p). The loads in this dry bed, shaken at Γ = 2.3, are of the order of
    a fine sphere's weight mg: the first break comes after t(5 mg), and half of the bound
    fines are free before t(mg/5) (measured: first at 0.030 s, half at 0.037 s; t(mg) =
    0.031 s)."""
    from sonoscreen.dem.cohesion import pull_off_force

    rule = runs["setup"].flocs.template.floc
    r = 1.25e-3  # the fines' mean radius [m]
    p0 = pull_off_force(rule.cohesion, rule.e_star, 0.5 * r)
    mg = 4.0 / 3.0 * math.pi * r**3 * 2650.0 * 9.81

    def t_of(load):
        return E_B * math.log(p0 / load) / (3.0 * P)

    f = runs["dosed"][0].flocs
    t, x = f["time"], f["bound_fraction"]
    first = t[np.flatnonzero(f["breakups"])[0]]
    half = t[np.flatnonzero(x < 0.5 * x[0])[0]]
    assert t_of(5 * mg) <= first <= half <= t_of(mg / 5), (first, half, t_of(mg))


def test_the_patch_dose_is_the_whole_decks_at_its_position():
    """A table of p along the whole deck: a sphere at x on the patch absorbs what one at the
    distance position + x down the whole deck (same height over it) does."""
    from sonoscreen.scenario.floc_build import deck_dose
    from sonoscreen.scenario.patch_build import _decks
    from sonoscreen.scenario.screen_build import deck_of

    case = _case()
    d, position = case.deck, case.patch.position
    p = 1e6 * (1.0 + np.linspace(0.0, 1.0, 17) ** 2)  # [W/m3], 17 points along the deck
    _, laid = _decks(case, position)
    whole = deck_of(case, d.length, d.width, d.angle, (0.0, 0.5 * d.width, 0.0))
    x = np.array([0.0, 3e-3, 9.9e-3, 14.9e-3])  # along the patch [m]
    z = np.array([0.0, 1e-3, 2e-3, 5e-3])  # over the deck [m]
    on_patch = np.column_stack([x, np.zeros(4), z])
    u_hat = np.array([math.cos(d.angle), 0.0, -math.sin(d.angle)])
    n_hat = np.array([math.sin(d.angle), 0.0, math.cos(d.angle)])
    on_deck = np.asarray(whole.origin) + (position + x)[:, None] * u_hat + z[:, None] * n_hat
    a, b = np.zeros(4), np.zeros(4)
    accumulate_dose(deck_dose(p, E_B, laid).row(), on_patch, a, 1.0)
    accumulate_dose(deck_dose(p, E_B, whole).row(), on_deck, b, 1.0)
    expect = np.interp(position + x, np.linspace(0.0, d.length, p.size), p)
    np.testing.assert_allclose(a, expect, rtol=1e-12)
    np.testing.assert_allclose(b, expect, rtol=1e-12)


def test_the_continuum_doses_of_a_linear_table():
    """p(u) = p₀ (1 − u/L) along a deck of length L: a parcel at speed U has absorbed
    p₀ (x − x²/(2L))/U at x (exact for the trapezoids of a linear table), and the patch's
    mean p over [x, x + ℓ] is p₀ (1 − (x + ℓ/2)/L)."""
    from sonoscreen.scenario.patch_flocs import arrival_dose, dose_rate

    p0, length, speed, x, ell = 2e6, 1.0, 0.25, 0.3, 0.02
    dose = Dose(tuple(p0 * (1.0 - np.linspace(0.0, 1.0, 11))), E_B, length=length)
    expect = p0 * (x - x * x / (2 * length)) / speed
    assert arrival_dose(dose, x, speed) == pytest.approx(expect, rel=1e-12)
    assert dose_rate(dose, x, ell) == pytest.approx(p0 * (1 - (x + ell / 2) / length), rel=1e-12)
    assert arrival_dose(None, x, speed) == 0.0 and dose_rate(None, x, ell) == 0.0


def test_bad_refeed_and_meter_input_names_the_field():
    from sonoscreen.dem.floc_meter import FlocMeter
    from sonoscreen.dem.refeed import Refeed

    with pytest.raises(InputError, match=r"refeed\.material"):
        Refeed(0, (0.0, 0.0), (1.0, 1.0), 0.0, 1.0, 2.0, material=-1)
    with pytest.raises(InputError, match=r"below"):
        FlocMeter(None, 1, 1, 1, 0, 1.0, 1.0, floc_material=2, below=0.0)
