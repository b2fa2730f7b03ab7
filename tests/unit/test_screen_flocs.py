"""A screen case's ``[flocs]`` (``config.flocs``, ``scenario.floc_build``): validation, the build
(the floc material and its cohesion, k_c from the JKR pull-off, the feed's rule) of
``examples/screen_short.toml`` with half of its 2 mm spheres fed in tetrahedra, and ``enabled =
false`` identical to no section. No run here: the deck's force pass with the cohesion is
compiled once per process (minutes on a loaded machine); the ledger with flocs fed is tested
on the engine (``tests/physics/test_dem_flocs.py``) and checked by every screen run
(``scenario.screen.measure``), e.g. ``benchmarks/screen_study_flocs.py``'s.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from sonoscreen.config.base import ConfigError, read_toml, validate_config
from sonoscreen.config.screen import ScreenCase
from sonoscreen.contact.effective import effective_modulus
from sonoscreen.dem.cohesion import pull_off_force
from sonoscreen.errors import InputError
from sonoscreen.scenario.screen_build import build

RAW = read_toml(Path(__file__).resolve().parents[2] / "examples" / "screen_short.toml")
FLOCS = {"fraction": 0.5, "below": "3 mm", "work_of_adhesion": "0.05 J/m2"}


def _case(flocs=FLOCS, **top):
    d = copy.deepcopy(RAW)
    d.update(top)
    if flocs is not None:
        d["flocs"] = flocs
    return validate_config(ScreenCase, d, source="screen_short + flocs")


@pytest.fixture(scope="module")
def setup():
    return build(_case())


def test_build_has_the_floc_material_and_its_bond(setup):
    s = setup.system
    assert [m.name for m in s.materials] == ["ore", "wall", "floc"]
    assert s.contact_model.cohesion == "sjkr" and s.dose is None  # dry: no sound, no dose
    k_c = s.cohesion_table[2, 2]
    assert k_c > 0 and np.count_nonzero(s.cohesion_table) == 1
    e_star = effective_modulus(5e6, 0.25, 5e6, 0.25)
    jkr = 1.5 * math.pi * 0.05 * 0.25 * 2e-3  # (3/2) π W R*, R* = d/4 of the 2 mm fines
    assert pull_off_force(k_c, e_star, 0.5e-3) == pytest.approx(jkr, rel=1e-9)
    rules = {f.floc for f in s.population.feeds}
    assert len(rules) == 1 and next(iter(rules)).fraction == 0.5


def test_disabled_is_no_section():
    off = build(_case({"enabled": False}))
    none = build(_case(None))
    assert off.system.fingerprint(off.dt) == none.system.fingerprint(none.dt)
    assert off.system.contact_model.cohesion == "none"


@pytest.mark.parametrize(
    ("flocs", "field"),
    [({"spheres": 5}, "flocs.spheres"), ({"fraction": 1.5}, "flocs.fraction"),
     ({"work_of_adhesion": "-1 J/m2"}, "flocs.work_of_adhesion")],
)  # fmt: skip
def test_bad_values_name_their_field(flocs, field):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        _case(flocs)


def test_missing_fraction_and_no_fines_are_refused():
    with pytest.raises(InputError, match=r"flocs\.fraction"):
        build(_case({}))  # a dry case has no pulp.floc_fraction to default to
    with pytest.raises(InputError, match=r"flocs\.below"):
        build(_case({"fraction": 0.5, "below": "1 mm"}))


def test_a_periodic_patch_takes_flocs():
    """(Refused before the patch's refeed fed floc spheres back as free ore spheres:
    tests/physics/test_patch_flocs.py.)"""
    raw = read_toml(Path(__file__).resolve().parents[2] / "examples" / "screen_patch_dry.toml")
    validate_config(ScreenCase, {**raw, "flocs": {"enabled": False}}, source="patch")
    case = validate_config(ScreenCase, {**raw, "flocs": FLOCS}, source="patch + flocs")
    assert case.flocs.enabled and case.patch is not None
