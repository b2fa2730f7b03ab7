"""The wet screen's body forces (``dem.wet``, ``dem.fluid.DrainageFlow``, ``ViscosityStep``):
the drainage field's continuity and water split, a fine grain's terminal velocity through an
open aperture in still and draining water, the viscosity downstream of the ultrasonic source,
ultrasound off identical bit for bit to no ultrasound, and bad inputs.

Oracles: div u = 0 by central differences and the flux balance by quadrature (the field is
piecewise linear: both exact to rounding); the Schiller–Naumann terminal velocity from the
force balance solved with ``scipy.optimize.brentq``; the apparent viscosity of
``materials.Pulp`` (Krieger–Dougherty); ``screening.ultrasound.floc_fraction``'s law written
again.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sonoscreen.config.base import ConfigError, validate_config
from sonoscreen.config.wet import PulpSection, UltrasoundSection
from sonoscreen.dem import sonication, wet
from sonoscreen.dem.bodyforces import BodyForces
from sonoscreen.dem.deck import Deck, deck_walls
from sonoscreen.dem.engine import Context, System, VelocityVerlet
from sonoscreen.dem.fluid import FIELD_DRAINAGE, DrainageFlow, Fluid, ViscosityStep, fluid_velocity
from sonoscreen.dem.materials import Material, MaterialPair
from sonoscreen.dem.state import Domain, ParticleState
from sonoscreen.dem.wet import body_forces, wet_medium
from sonoscreen.errors import InputError
from sonoscreen.materials import Pulp, krieger_dougherty, water

G = (0.0, 0.0, -9.81)
D, RHO = 74e-6, 4200.0  # the study's densest fine grain
WATER = water(293.15)
MATS = [Material("ore", 1e5, 0.25, RHO), Material("steel", 2e11, 0.3, 7800.0)]
PAIRS = [MaterialPair("ore", "ore", 0.5, 0.5), MaterialPair("ore", "steel", 0.5, 0.5)]
#: a small flat panel: 1 mm apertures, 0.2 mm webs, 0.1 mm thick
FLAT = Deck("deck", "steel", 0.0242, 0.0122, 0.0, 1e-3, 0.2e-3, 0.1e-3)


def _pulp(**kw) -> PulpSection:
    return validate_config(PulpSection, {"viscosity": "water", "voidage": False, **kw})


def _terminal(mu, rho_f=WATER.density):
    weight = (RHO - rho_f) * math.pi / 6 * D**3 * 9.81

    def balance(v):
        re = rho_f * D * v / mu
        return 3 * math.pi * mu * D * v * (1 + 0.15 * re**0.687) - weight

    return brentq(balance, 1e-12, 1.0, xtol=1e-16)


def _aperture_centre(deck, i, j):
    cu, pu = deck._axis_row(0)[:2]
    cv, pv = deck._axis_row(1)[:2]
    return cu + i * pu, cv + j * pv


def _drop(body, points, deck=FLAT, taus=15):
    s = ParticleState.spheres(np.asarray(points, float), 0.5 * D, RHO)
    system = System(s, Domain([-0.01, -0.01, -0.02], [0.035, 0.01, 0.01]), MATS, PAIRS, [deck],
                    body=body, wall_geometry=deck_walls)  # fmt: skip
    tau = RHO * D**2 / (18 * WATER.viscosity)
    ctx = Context(system, VelocityVerlet(tau / 200), threads=1)
    ctx.run(taus * 200)
    return ctx


def test_drainage_flow_is_divergence_free_and_splits_the_water():
    f = DrainageFlow(origin=(0.1, 0.0, 0.3), angle=math.radians(15), velocity=0.4, depth=0.01,
                     length=1.0, to_oversize=0.1, open_area=0.36, thickness=1e-4)  # fmt: skip
    p = f.params()
    u_hat = np.array([math.cos(f.angle), 0.0, -math.sin(f.angle)])
    n_hat = np.array([math.sin(f.angle), 0.0, math.cos(f.angle)])
    o = np.array(f.origin)

    def vel(xi, zeta):
        x = o + xi * u_hat + zeta * n_hat
        return np.array(fluid_velocity(FIELD_DRAINAGE, p, 0.0, *x))

    rng = np.random.default_rng(1)
    h = 1e-7
    wd = f.drainage_velocity
    for xi, zeta in zip(rng.uniform(0.01, 0.99, 50), rng.uniform(1e-3, 9e-3, 50), strict=True):
        x = o + xi * u_hat + zeta * n_hat
        div = sum((fluid_velocity(FIELD_DRAINAGE, p, 0.0, *(x + h * e))[a]
                   - fluid_velocity(FIELD_DRAINAGE, p, 0.0, *(x - h * e))[a]) / (2 * h)
                  for a, e in enumerate(np.eye(3)))  # fmt: skip
        assert abs(div) < 1e-6 * wd / f.depth
    q0 = f.velocity * f.depth  # per width
    xs = np.linspace(1e-10, 1.0 - 1e-10, 1001)  # inside the panel (its ends are cut)
    zs = np.linspace(1e-10, f.depth * (1 - 1e-10), 101)
    drained = np.trapezoid([-vel(x, 1e-12) @ n_hat for x in xs], xs)
    over_end = np.trapezoid([vel(1.0 - 1e-12, z) @ u_hat for z in zs], zs)
    fed = np.trapezoid([vel(1e-12, z) @ u_hat for z in zs], zs)
    through_apertures = -vel(0.5, -0.5e-4) @ n_hat * f.open_area
    assert fed == pytest.approx(q0, rel=1e-7)
    assert drained == pytest.approx(0.9 * q0, rel=1e-7)
    assert over_end == pytest.approx(0.1 * q0, rel=1e-7)
    assert through_apertures == pytest.approx(wd, rel=1e-12)
    assert -vel(0.5, -0.01) @ n_hat == pytest.approx(wd, rel=1e-12)  # below the deck
    assert np.all(vel(0.5, 0.02) == 0.0)  # above the layer: at rest
    assert np.all(vel(0.5, f.depth) @ n_hat == 0.0)  # no flux through the free surface


def test_fine_grain_falls_through_an_open_aperture_at_its_terminal_velocity():
    """74 um, 4.2 g/cm3 in still water at 20 degC, dropped over an aperture's centre: after
    25 Stokes times its speed is the Schiller–Naumann terminal speed (Re ≈ 0.7) to 1e-6, and it
    passed without touching (x, y unchanged bit for bit)."""
    x, y = _aperture_centre(FLAT, 8, 4)
    start = [x, y, 0.5 * D + 1e-5]
    body = body_forces(_pulp(), None, FLAT, gravity=G, largest_radius=0.5 * D)
    ctx = _drop(body, [start], taus=25)
    expected = _terminal(WATER.viscosity)
    assert -ctx.velocity[0, 2] == pytest.approx(expected, rel=1e-6)
    assert ctx.position[0, 0] == x and ctx.position[0, 1] == y
    assert ctx.position[0, 2] < -FLAT.thickness - 0.5 * D  # below the deck
    re = WATER.density * D * expected / WATER.viscosity
    assert 0.3 < re < 1.5  # the inertial correction matters: 8-12 % below Stokes


def test_below_a_draining_deck_the_grain_falls_faster_by_the_drainage_velocity():
    pulp = _pulp(velocity=0.05, depth=0.005, water_to_oversize=0.1)
    m = wet_medium(pulp, None, FLAT, gravity=G, largest_radius=0.5 * D)
    wd = m.drainage_velocity
    assert wd == pytest.approx(0.9 * 0.05 * 0.005 / FLAT.length, rel=1e-12)
    x, y = _aperture_centre(FLAT, 3, 2)
    ctx = _drop(m.body, [[x, y, -FLAT.thickness - 2 * D]])
    assert -ctx.velocity[0, 2] == pytest.approx(_terminal(WATER.viscosity) + wd, rel=1e-6)


def test_viscosity_step_downstream_of_the_source():
    mu0, mu1, u_s = 2.0e-3, 1.2e-3, 0.012
    body = BodyForces(gravity=G, fluid=Fluid(WATER.density, mu0), buoyancy=True,
                      drag="schiller-naumann",
                      viscosity_step=ViscosityStep(mu1, u_s, FLAT.origin, FLAT.angle))  # fmt: skip
    z = -FLAT.thickness - 2 * D
    ctx = _drop(body, [[0.006, 0.0, z], [0.018, 0.0, z]], taus=30)
    assert -ctx.velocity[0, 2] == pytest.approx(_terminal(mu0), rel=1e-6)
    assert -ctx.velocity[1, 2] == pytest.approx(_terminal(mu1), rel=1e-6)


def _bed(body, steps=300):
    """40 grains in a loose column over the inclined study deck, in the pulp's flow."""
    deck = Deck("deck", "steel", 0.02, 0.004, math.radians(15), 75e-6, 50e-6, 5e-5)
    rng = np.random.default_rng(4)
    pos = np.column_stack([rng.uniform(2e-3, 6e-3, 40), rng.uniform(-1e-3, 1e-3, 40),
                           np.linspace(2e-4, 2e-3, 40)])  # fmt: skip
    s = ParticleState.spheres(pos, 30e-6, RHO)
    system = System(s, Domain([-0.002, -0.002, -0.01], [0.022, 0.002, 0.004]), MATS, PAIRS,
                    [deck], body=body, wall_geometry=deck_walls)  # fmt: skip
    ctx = Context(system, VelocityVerlet(2e-6), threads=1)
    ctx.run(steps)
    return ctx, deck


def test_ultrasound_off_is_identical_bit_for_bit():
    deck = _bed(BodyForces(gravity=G), steps=0)[1]
    pulp = validate_config(PulpSection, {"velocity": 0.05, "floc_fraction": 0.1})
    kw = dict(gravity=G, largest_radius=30e-6)
    bodies = [body_forces(pulp, None, deck, **kw),
              body_forces(pulp, UltrasoundSection(enabled=False), deck, **kw),
              body_forces(pulp, UltrasoundSection(power=0.0), deck, **kw)]  # fmt: skip
    runs = [_bed(b)[0] for b in bodies]
    for other in runs[1:]:
        np.testing.assert_array_equal(other.position, runs[0].position)
        np.testing.assert_array_equal(other.velocity, runs[0].velocity)
    assert np.any(runs[0].velocity != 0.0)
    # both sections off: the gravity-only body of System(gravity=g)
    assert body_forces(None, UltrasoundSection(enabled=False), deck, **kw) == BodyForces(gravity=G)
    assert wet_medium(None, None, deck, **kw) is None


@pytest.fixture(scope="module")
def sonicated(request):
    mp = pytest.MonkeyPatch()
    mp.setattr(sonication, "AMPLITUDES", 2)  # two bubble runs instead of six: ~6 s
    request.addfinalizer(mp.undo)
    deck = Deck("deck", "steel", 1.0, 0.3, math.radians(15), 75e-6, 50e-6, 1e-4)
    pulp = validate_config(PulpSection, {"water_rate": "2 L/s", "floc_fraction": 0.3})
    us = UltrasoundSection()
    return pulp, us, wet_medium(pulp, us, deck, gravity=G, largest_radius=75e-6), deck


def test_pulp_medium_and_its_viscosity_under_ultrasound(sonicated):
    pulp, us, m, _ = sonicated
    solids = Pulp.from_pulp_density(3100.0, 1650.0, WATER)
    phi = solids.volume_fraction
    assert m.solids_volume_fraction == pytest.approx(phi, rel=1e-12)
    assert m.density == pytest.approx(1650.0, rel=1e-12)
    eff0 = phi * (1 - 0.3 + 0.3 / pulp.floc_solids_fraction)
    assert m.viscosity == pytest.approx(WATER.viscosity * krieger_dougherty(eff0), rel=1e-12)
    dose = m.acoustics.acoustic_power * (1 - phi) / 2e-3
    assert m.energy_dose == pytest.approx(dose, rel=1e-12)
    x1 = 0.3 * math.exp(-dose / us.floc_breakup_energy)
    eff1 = phi * (1 - x1 + x1 / pulp.floc_solids_fraction)
    assert m.viscosity_sonicated == pytest.approx(WATER.viscosity * krieger_dougherty(eff1),
                                                  rel=1e-12)  # fmt: skip
    assert m.viscosity_sonicated < m.viscosity
    # without flocs the medium is materials.Pulp's Krieger–Dougherty pulp
    plain = wet_medium(_pulp(viscosity="krieger-dougherty"), None, FLAT, gravity=G,
                       largest_radius=0.5 * D)  # fmt: skip
    assert plain.viscosity == pytest.approx(solids.apparent_viscosity, rel=1e-12)


def test_agitation_follows_the_collapses_along_the_deck(sonicated):
    _, us, m, _ = sonicated
    a = m.acoustics
    assert a.cavitating and a.collapse_rate[0] > 0.0  # at the source, 1.6 MPa
    assert a.collapse_rate[-1] == 0.0  # a metre away the sound is gone (α ≈ 7.6 Np/m)
    n_b = us.gas_volume_fraction / (4 / 3 * math.pi * us.bubble_radius**3)
    assert m.bubble_number_density == pytest.approx(n_b, rel=1e-12)
    agi = m.body.agitation
    np.testing.assert_allclose(agi.rate_density, n_b * a.collapse_rate, rtol=1e-12)
    w = a.energy_density
    assert np.all(np.diff(w) < 0) and w[0] == pytest.approx(a.source_intensity / a.sound_speed)
    near, far = agi.impulse_power(37e-6, RHO, 0.0), agi.impulse_power(37e-6, RHO, 0.9)
    assert near > 0.0 and far == 0.0


def test_the_deck_absorbs_at_most_the_source_power():
    """A source 0.25 m down a 1 m deck: no sound upstream of it, and the tip's beam (section A)
    deposits A ∫2αI du = P_a (1 − e^{−2α(L − u_s)}) downstream (energy conservation; the
    table's trapezoids within 0.5 %). Before the tip faced down the deck, both sides carried
    I₀: twice P_a."""
    a = sonication.bed_acoustics(power=200.0, power_is="acoustic", frequency=21.5e3,
                                 position=0.25, length=1.0, liquid=WATER,
                                 solids_volume_fraction=0.3, solid_density=3100.0,
                                 gas_volume_fraction=0.0, bubble_radius=50e-6)  # fmt: skip
    area = sonication.Transducer(frequency=21.5e3).tip_area
    assert a.source_intensity == pytest.approx(200.0 / area, rel=1e-12)
    up = a.distance < 0.25
    assert up.any() and np.all(a.intensity[up] == 0.0) and np.all(a.intensity[~up] > 0.0)
    alpha = a.attenuation
    absorbed = area * np.trapezoid(2.0 * alpha * a.intensity[~up], a.distance[~up])
    assert absorbed == pytest.approx(200.0 * -math.expm1(-2.0 * alpha * 0.75), rel=5e-3)
    assert absorbed < 200.0


def test_each_switch_isolates_its_share(sonicated, monkeypatch):
    """The same sound field (not recomputed) with one effect switched off at a time."""
    pulp, us, m, deck = sonicated
    monkeypatch.setattr(wet, "bed_acoustics", lambda **kw: m.acoustics)
    kw = dict(gravity=G, largest_radius=75e-6)
    assert m.body.agitation is not None and m.body.viscosity_step is not None
    only_viscosity = body_forces(pulp, us.model_copy(update={"agitation": False}), deck, **kw)
    assert only_viscosity.agitation is None
    assert only_viscosity.viscosity_step == m.body.viscosity_step
    only_agitation = body_forces(pulp, us.model_copy(update={"viscosity": False}), deck, **kw)
    assert only_agitation.viscosity_step is None and only_agitation.agitation == m.body.agitation
    assert only_agitation.fluid == m.body.fluid  # μ₀ everywhere
    off = us.model_copy(update={"viscosity": False, "agitation": False})
    assert body_forces(pulp, off, deck, **kw) == body_forces(pulp, None, deck, **kw)


def test_bad_inputs_name_their_fields():
    cases = [
        (PulpSection, {"pulp_density": 1650, "solids_volume_fraction": 0.2}, "pulp.pulp_density"),
        (PulpSection, {"water_rate": 1e-3, "velocity": 0.1}, "pulp.water_rate"),
        (PulpSection, {"depth": "-1 mm"}, "depth"),
        (PulpSection, {"water_to_oversize": 1.5}, "water_to_oversize"),
        (PulpSection, {"pulp_density": "3.5 g/cm3"}, "pulp.pulp_density"),
        (PulpSection, {"drag": "newton"}, "drag"),
        (UltrasoundSection, {"power": "20 kW"}, "power"),
        (UltrasoundSection, {"bubble_number_density": -1}, "bubble_number_density"),
    ]
    for model, data, field in cases:
        with pytest.raises(ConfigError, match=field):
            validate_config(model, data)
    kw = dict(gravity=G, largest_radius=0.5 * D)
    with pytest.raises(InputError, match="ultrasound"):
        wet_medium(None, UltrasoundSection(), FLAT, **kw)
    with pytest.raises(InputError, match=r"ultrasound\.position"):
        wet_medium(_pulp(), UltrasoundSection(position=0.5), FLAT, **kw)
    with pytest.raises(InputError, match=r"ultrasound\.viscosity"):  # still water: no dose
        wet_medium(_pulp(viscosity="krieger-dougherty", floc_fraction=0.1), UltrasoundSection(),
                   FLAT, **kw)  # fmt: skip
    patch = Deck("p", "steel", math.inf, math.inf, 0.0, 1e-3, 2e-4)
    with pytest.raises(InputError, match=r"pulp\.water_rate"):
        wet_medium(_pulp(water_rate=1e-3), None, patch, **kw)
    with pytest.raises(InputError, match=r"pulp\.water_to_oversize"):
        wet_medium(_pulp(velocity=0.1), None, patch, **kw)
    # a time step beyond half the grain's drag response time
    body = body_forces(_pulp(), None, FLAT, **kw)
    s = ParticleState.spheres([[0.01, 0.0, 1e-3]], 0.5 * D, RHO)
    system = System(s, Domain([-0.01, -0.01, -0.02], [0.035, 0.01, 0.01]), MATS, PAIRS, [FLAT],
                    body=body, wall_geometry=deck_walls)  # fmt: skip
    tau = RHO * D**2 / (18 * WATER.viscosity)
    with pytest.raises(InputError, match=r"integrator\.dt"):
        Context(system, VelocityVerlet(0.6 * tau), threads=1)
    # in a packed bed Di Felice's correction makes the drag up to 0.36^(1 - 3.7) = 16 times
    # Stokes': the check asks dt <= τ/32 then
    dense = body_forces(_pulp(voidage=True), None, FLAT, **kw)
    assert dense.response_time(np.array([0.5 * D]), system.state.mass) == pytest.approx(
        tau / 0.36 ** (1 - 3.7), rel=1e-12
    )
    system = System(s, Domain([-0.01, -0.01, -0.02], [0.035, 0.01, 0.01]), MATS, PAIRS, [FLAT],
                    body=dense, wall_geometry=deck_walls)  # fmt: skip
    with pytest.raises(InputError, match=r"integrator\.dt"):
        Context(system, VelocityVerlet(tau / 20), threads=1)
