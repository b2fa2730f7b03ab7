"""The bed's landings (``DeckMotion.landing_speed``) and their impact Stokes number
(``screening.kinetic.impact``): a closed form, an independent time-stepping reference, Joseph et
al.'s form of St, and bad input."""

import math

import numpy as np
import pytest

from sonoscreen.errors import InputError
from sonoscreen.screening.kinetic.deck import GRAVITY, transport_speed
from sonoscreen.screening.kinetic.impact import CRITICAL_STOKES, impact_stokes_number
from sonoscreen.screening.kinetic.transport import sliding_transport

RAD = math.radians


def stepped_landing_speed(a, f, beta, alpha, steps=20000, cycles=60, transient=20):
    """Independent reference: the normal motion time-stepped (the particle rides the deck while
    the deck's acceleration towards it is below g cos α, flies freely, lands plastically), the
    mean relative normal speed of the landings after ``transient`` cycles, each landing located
    by linear interpolation within its step."""
    w = 2 * math.pi * f
    dt = 1.0 / (f * steps)
    an, gn = a * math.sin(beta), GRAVITY * math.cos(alpha)
    y = vy = 0.0  # particle height and speed; the deck is at an sin(ωt)
    flying = False
    hits = []
    for n in range((transient + cycles) * steps):
        t = n * dt
        deck, deck_v = an * math.sin(w * t), an * w * math.cos(w * t)
        if not flying:
            y, vy = deck, deck_v
            if -an * w * w * math.sin(w * t) >= -gn:  # the deck does not fall away faster than g
                continue
            flying = True
        y1 = y + vy * dt - 0.5 * gn * dt * dt
        vy1 = vy - gn * dt
        t1 = t + dt
        gap0, gap1 = y - deck, y1 - an * math.sin(w * t1)
        if gap1 < 0.0:
            s = gap0 / (gap0 - gap1)  # landing at t + s dt
            tl = t + s * dt
            rel = (vy - gn * s * dt) - an * w * math.cos(w * tl)
            if n >= transient * steps:
                hits.append(abs(rel))
            flying = False
            y, vy = an * math.sin(w * tl), an * w * math.cos(w * tl)
            continue
        y, vy = y1, vy1
    return float(np.mean(hits))


def test_one_cycle_flights_land_at_g_times_the_period():
    """Γ in (√(1 + π²), 3.7): every flight lasts one cycle and starts and ends with the deck's
    velocity, so the landing speed is g cos α T exactly (to 1e-9), in both laws."""
    a, f, beta, alpha = 0.5e-3, 50.0, RAD(45.0), RAD(15.0)
    hop = transport_speed(a, f, beta, alpha)
    assert math.sqrt(1 + math.pi**2) < hop.throw_number < 3.7
    assert hop.landing_speed == pytest.approx(GRAVITY * math.cos(alpha) / f, rel=1e-9)
    slide = sliding_transport(a, f, beta, alpha, 0.5)
    assert slide.landing_speed == hop.landing_speed


@pytest.mark.parametrize(
    ("a", "f", "beta", "alpha", "tol"),
    [
        (0.2e-3, 50.0, 45.0, 15.0, 1e-6),  # the study's x = 2, Γ = 1.47, one flight a cycle
        (0.4e-3, 50.0, 45.0, 15.0, 1e-6),  # x = 4, Γ = 2.95
        (0.6e-3, 50.0, 45.0, 15.0, 1e-3),  # x = 6, Γ = 4.42, flights of two lengths
        (1.0e-3, 25.0, 60.0, 15.0, 1e-6),  # the DEM patch's Γ = 2.26
    ],
)
def test_landing_speed_against_time_stepping(a, f, beta, alpha, tol):
    """The event-driven hop against explicit time stepping at 20 000 steps a cycle (measured
    relative differences 7e-8, 4e-10, 3e-9 on one flight a cycle; 1.3e-4 where the stepped
    run samples the period-doubled orbit)."""
    ref = stepped_landing_speed(a, f, RAD(beta), RAD(alpha))
    assert transport_speed(a, f, RAD(beta), RAD(alpha)).landing_speed == pytest.approx(ref, rel=tol)


def test_stokes_number_is_joseph_et_al_form():
    """Gondret's St = ρ_p v d/(9μ) is Joseph et al.'s m v/(6π μ a²) (a the radius), for arrays."""
    d = np.array([44e-6, 75e-6, 150e-6])
    rho = np.array([4200.0, 3100.0, 2000.0])
    v, mu = 0.3, 1.0e-3
    m = rho * 4.0 / 3.0 * math.pi * (d / 2) ** 3
    np.testing.assert_allclose(
        impact_stokes_number(d, rho, v, mu), m * v / (6 * math.pi * mu * (d / 2) ** 2), rtol=1e-14
    )
    assert CRITICAL_STOKES == 10.0


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((-1e-6, 3000.0, 0.1, 1e-3), "diameter"),
        ((1e-4, 0.0, 0.1, 1e-3), "density"),
        ((1e-4, 3000.0, -0.1, 1e-3), "speed"),
        ((1e-4, 3000.0, 0.1, math.nan), "viscosity"),
    ],
)
def test_bad_input(args, field):
    with pytest.raises(InputError, match=field):
        impact_stokes_number(*args)
