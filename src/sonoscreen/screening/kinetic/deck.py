"""The deck and the bed on it: transport speed, bed depth, passage probability, capacity.

- ``transport_speed``: mean speed of the bed along the deck from the deck motion (the
  throw number and the hop of a particle thrown off a linearly vibrating deck).
- ``bed_depth`` and ``load_for_depth``: bed depth from the mass flow, bulk density and speed.
- ``gaudin_probability`` and ``rates_from_probability``: passage probability per trial through
  a square aperture and the first-order rate constant along the deck that it implies.
- ``karra_basic_capacity``: Karra's basic unit capacity, a correlation fitted for coarse
  apertures that refuses the fine apertures of this project rather than extrapolate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from sonoscreen.errors import InputError, check_array, check_range
from sonoscreen.records import Record

GRAVITY = 9.80665  #: standard acceleration of gravity [m/s²]

#: Throw number at which a perfectly inelastic particle's flight lasts exactly one deck
#: cycle, √(1 + π²) ≈ 3.297 (Mehta & Luck 1990): below it the hop repeats every cycle.
THROW_NUMBER_PERIOD_ONE = math.sqrt(1.0 + math.pi**2)

#: Largest throw number accepted by ``transport_speed`` (a choice: linear-motion screens run
#: at deck accelerations up to about 8 g; beyond, a hop spans several cycles and the
#: no-slip, plastic-impact picture of a bed is doubtful).
THROW_NUMBER_MAX = 10.0


@dataclass(frozen=True)
class DeckMotion(Record):
    """The hop of a particle on a linearly vibrating deck (see :func:`transport_speed`)."""

    throw_number: float  #: Γ = A ω² sin β / (g cos α) [-]
    lift_off_phase: float  #: ω t₀ where a particle at rest on the deck leaves it [rad]
    flight_phase: float  #: mean duration of a flight, in phase ω Δt [rad]
    speed: float  #: mean transport speed along the deck [m/s]
    hop_length: float  #: mean distance moved per deck cycle, u/f [m]
    trials_per_length: float  #: landings (presentations to the mesh) per metre of deck [1/m]
    landing_speed: float  #: mean normal speed of a landing relative to the deck [m/s]
    frequency: float  #: deck frequency [Hz]
    reference: str


def _landing_residual(theta: float, theta_s: float, gamma: float) -> float:
    """Particle height minus deck height, over A sin β, at phase θ of a flight that started at
    θ_s with the deck's velocity."""
    tau = theta - theta_s
    return math.sin(theta_s) + math.cos(theta_s) * tau - tau**2 / (2.0 * gamma) - math.sin(theta)


def _landing(theta_s: float, gamma: float) -> float:
    """Phase of the first landing of a flight that starts at θ_s (with sin θ_s >= 1/Γ)."""
    # the height difference is below 2 + τ cos θ_s − τ²/(2Γ): the landing is before τ_max
    c = math.cos(theta_s)
    tau_max = gamma * (c + math.sqrt(c * c + 4.0 / gamma)) + 1e-9
    tau = np.linspace(0.0, tau_max, max(64, int(tau_max * 400)) + 1)[1:]
    res = math.sin(theta_s) + c * tau - tau**2 / (2.0 * gamma) - np.sin(theta_s + tau)
    below = np.nonzero(res <= 0.0)[0]
    k = int(below[0])
    lo = theta_s + (tau[k - 1] if k else 1e-12)
    if _landing_residual(lo, theta_s, gamma) <= 0.0:  # grazing start (Γ → 1): no flight
        return lo
    return brentq(_landing_residual, lo, theta_s + tau[k], args=(theta_s, gamma), xtol=1e-13)


def transport_speed(
    amplitude: float,
    frequency: float,
    throw_angle: float,
    deck_angle: float = 0.0,
    flights: int = 200,
) -> DeckMotion:
    """Mean transport speed of particles on a linearly vibrating deck, from their hops.

    The deck moves as A sin ωt along a line at the throw angle β to the deck surface; the
    deck is inclined at α, declining in the direction of transport. A particle resting on the
    deck leaves it when the deck's normal acceleration falls below −g cos α, at
    sin ωt₀ = 1/Γ with the throw number

        Γ = A ω² sin β / (g cos α) [-].

    A flight that starts at phase θ_s with the deck's velocity is free (gravity g cos α
    towards the deck, g sin α along it) until the particle meets the deck at θ₁, the first
    root of

        sin θ_s + cos θ_s (θ − θ_s) − (θ − θ_s)²/(2Γ) = sin θ.

    The impact is perfectly inelastic and without slip: the particle takes the deck's velocity.
    If the deck is then accelerating away faster than gravity (sin θ₁ > 1/Γ) the particle
    leaves again at once (θ_s = θ₁); otherwise it rides the deck to the next take-off phase θ₀.
    Distance moved along the deck, with τ = (θ₁ − θ_s)/ω,

        flight:  A ω cos β cos θ_s τ + g sin α τ²/2,     riding:  A cos β (sin θ₀ − sin θ₁) [m].

    The mean speed u [m/s] is the distance over the time of one period of the motion where
    it is periodic (a take-off phase recurs, to 1e-10 rad), else of the last ``flights`` of
    2 × ``flights`` flights. Below Γ = √(1 + π²) ≈ 3.297 every cycle repeats the same hop
    (one flight per cycle, the "no sliding, plastic impact" limit of Sloot & Kruyt's theory of
    vibratory conveying); above it, flights last longer than a cycle and the motion period-
    doubles and turns chaotic in windows (Mehta & Luck 1990), where the average over flights is
    the transport speed. There are no fitted coefficients.

    Parameters
    ----------
    amplitude : float
        A, amplitude of the deck's displacement along the throw line [m] (half the stroke).
    frequency : float
        f = ω/2π [Hz].
    throw_angle : float
        β, angle of the line of vibration to the deck surface [rad], in (0, π/2].
    deck_angle : float
        α, inclination of the deck to the horizontal [rad], in [0, π/3] (declining downhill).
    flights : int
        Flights averaged where the motion is not periodic (after as many discarded), >= 1.

    Returns
    -------
    DeckMotion
        Throw number, take-off phase, mean flight, speed, hop length, landings per metre and
        their mean normal speed relative to the deck, A ω sin β |cos θ_s − (θ₁ − θ_s)/Γ − cos θ₁|.

    Notes
    -----
    Valid for 1 < Γ <= 10: at Γ <= 1 the particle never leaves the deck (it can only slide,
    which this model does not describe), and above 10 (a choice, beyond the throw of screens)
    it is refused. A dry particle bed moves so; in a wet fine screen the pulp also flows down
    an inclined deck under gravity, and this is the speed of the solids the deck throws, a
    lower bound where the pulp runs faster.

    References
    ----------
    .. [1] Sloot, E.M., Kruyt, N.P., 1996. Theoretical and experimental study of the transport
       of granular materials by inclined vibratory conveyors. Powder Technology 87, 203–210.
    .. [2] Mehta, A., Luck, J.M., 1990. Novel temporal behavior of a nonlinear dynamical system:
       the completely inelastic bouncing ball. Physical Review Letters 65, 393–396.

    >>> m = transport_speed(1.5e-3, 25.0, math.radians(45.0))
    >>> round(m.throw_number, 3), round(m.speed, 3)
    (2.669, 0.155)
    """
    a = check_range("amplitude", amplitude, 0.0, low_open=True, unit="m")
    f = check_range("frequency", frequency, 0.0, low_open=True, unit="Hz")
    beta = check_range("throw_angle", throw_angle, 0.0, math.pi / 2, low_open=True, unit="rad")
    alpha = check_range("deck_angle", deck_angle, 0.0, math.pi / 3, unit="rad")
    if isinstance(flights, bool) or not isinstance(flights, int | np.integer) or flights < 1:
        raise InputError("flights", f"{flights!r} is not a whole number >= 1")
    return _hops(float(a), float(f), float(beta), float(alpha), int(flights))


@lru_cache(maxsize=4096)
def _hops(a: float, f: float, beta: float, alpha: float, flights: int) -> DeckMotion:
    """The march of :func:`transport_speed` on validated inputs; cached (a ``DeckMotion`` is
    immutable, and a calibration asks for the same few amplitudes hundreds of times)."""
    omega = 2.0 * math.pi * f
    gamma = a * omega**2 * math.sin(beta) / (GRAVITY * math.cos(alpha))
    if not 1.0 < gamma <= THROW_NUMBER_MAX:
        raise InputError(
            "throw_number",
            f"Γ = A ω² sin β/(g cos α) = {gamma:.4g} from A = {a:g} m, f = {f:g} Hz, "
            f"β = {math.degrees(beta):g}°, α = {math.degrees(alpha):g}° is outside the hop "
            f"model's range (1, {THROW_NUMBER_MAX:g}]",
        )
    theta0 = math.asin(1.0 / gamma)
    along = a * math.cos(beta)
    # march flight by flight; stop at the first state (take-off phase mod 2π) seen before:
    # the motion is then periodic and the average over one period is exact
    seen = {round(theta0 % (2.0 * math.pi), 10): 0}
    cum = [(0.0, 0.0, 0.0, 0.0)]  # distance [m], phase elapsed, in flight [rad], Σ landing speed
    theta_s = theta0
    first = 0
    for n in range(1, 2 * flights + 1):
        theta1 = _landing(theta_s, gamma)
        tau = (theta1 - theta_s) / omega
        dx = along * omega * math.cos(theta_s) * tau + 0.5 * GRAVITY * math.sin(alpha) * tau**2
        start = theta_s
        # normal speed of the landing relative to the deck: A ω sin β times the residual's slope
        hit = abs(math.cos(theta_s) - (theta1 - theta_s) / gamma - math.cos(theta1))
        if math.sin(theta1) > 1.0 / gamma:
            theta_s = theta1
        else:
            theta_s = theta0 + 2.0 * math.pi * math.ceil((theta1 - theta0) / (2.0 * math.pi))
            dx += along * (math.sin(theta0) - math.sin(theta1))
        d0, p0, f0, h0 = cum[-1]
        cum.append((d0 + dx, p0 + theta_s - start, f0 + theta1 - start, h0 + hit))
        key = round(theta_s % (2.0 * math.pi), 10)
        if key in seen:
            first = seen[key]
            break
        seen[key] = n
    else:
        first = flights
    dist, phase, flown, hits = (cum[-1][i] - cum[first][i] for i in range(4))
    count = len(cum) - 1 - first
    speed = dist * omega / phase
    return DeckMotion(
        throw_number=gamma,
        lift_off_phase=theta0,
        flight_phase=flown / count,
        speed=speed,
        hop_length=speed / f,
        trials_per_length=count / dist,
        landing_speed=a * omega * math.sin(beta) * hits / count,
        frequency=f,
        reference="Sloot & Kruyt 1996, Powder Technol. 87:203-210; Mehta & Luck 1990, "
        "PRL 65:393-396",
    )


def bed_depth(mass_flow, bulk_density: float, speed: float, width: float) -> np.ndarray:
    """Depth of the bed carried along the deck, H = W/(ρ_b u B) [m].

    Parameters
    ----------
    mass_flow : float or array
        W, solids mass flow on the deck [kg/s], >= 0.
    bulk_density : float
        ρ_b, mass of solids per unit volume of bed [kg/m³] (particle density × solids
        volume fraction of the bed).
    speed : float
        u, transport speed along the deck [m/s].
    width : float
        B, deck width [m].

    Returns
    -------
    ndarray
        H [m], the shape of ``mass_flow``.

    Notes
    -----
    Continuity of the solids carried as a plug at speed u: W = ρ_b u B H (e.g. Soldinger
    2002, who measured u and H on an industrial screen).

    References
    ----------
    .. [1] Soldinger, M., 2002. Transport velocity of a crushed rock material bed on a screen.
       Minerals Engineering 15, 7–17.

    >>> float(bed_depth(2.0, 1600.0, 0.25, 1.0))
    0.005
    """
    w = check_array("mass_flow", mass_flow, 0.0, unit="kg/s")
    rho = check_range("bulk_density", bulk_density, 0.0, low_open=True, unit="kg/m3")
    u = check_range("speed", speed, 0.0, low_open=True, unit="m/s")
    b = check_range("width", width, 0.0, low_open=True, unit="m")
    return w / (rho * u * b)


def load_for_depth(depth: float, bulk_density: float, speed: float, width: float) -> float:
    """The solids mass flow that makes a bed of ``depth``: W = ρ_b u B H [kg/s].

    The inverse of :func:`bed_depth`, used for the critical load of the crowded/separated
    model (the load at which the bed thins to a monolayer, H = the largest particle size).

    Returns
    -------
    float
        W [kg/s].

    References
    ----------
    .. [1] Soldinger, M., 2002. Minerals Engineering 15, 7–17.

    >>> load_for_depth(0.005, 1600.0, 0.25, 1.0)
    2.0
    """
    h = check_range("depth", depth, 0.0, low_open=True, unit="m")
    rho = check_range("bulk_density", bulk_density, 0.0, low_open=True, unit="kg/m3")
    u = check_range("speed", speed, 0.0, low_open=True, unit="m/s")
    b = check_range("width", width, 0.0, low_open=True, unit="m")
    return rho * u * b * h


def gaudin_probability(
    sizes, aperture: float, *, open_area: float | None = None, wire: float | None = None
) -> np.ndarray:
    """Gaudin's probability that a sphere passes a square aperture in one presentation.

    A sphere of diameter d falling normally onto a square mesh of aperture a and wire (web)
    thickness w passes if its centre lands in the central square of side a − d:

        p = ((a − d)/(a + w))² = f_o (1 − d/a)²,   f_o = (a/(a + w))²   (d < a),

    and p = 0 for d >= a. The open area f_o [-] and the web thickness w [m] are two ways of
    giving the same mesh; give one of them.

    Parameters
    ----------
    sizes : array
        d [m].
    aperture : float
        a [m].
    open_area : float, optional
        f_o [-], in (0, 1].
    wire : float, optional
        w [m], >= 0.

    Returns
    -------
    ndarray
        p [-] per size.

    Notes
    -----
    The per-trial passage of ``screening.wet_screen`` (κ) and ``screening.calibrate``. Issue 10
    also names a Chen–Beekmans probability; neither its paper nor a secondary source stating
    its equation could be found (searches listed in ``docs/kinetic.md``), so it is not
    implemented and Gaudin's is the only per-trial law.

    References
    ----------
    .. [1] Gaudin, A.M., 1939. Principles of Mineral Dressing. McGraw-Hill, New York.
    .. [2] King, R.P., 2001. Modeling and Simulation of Mineral Processing Systems.
       Butterworth-Heinemann, Oxford, ch. 4.

    >>> gaudin_probability([50e-6, 150e-6], 100e-6, wire=100e-6).round(6).tolist()
    [0.0625, 0.0]
    """
    d = check_array("sizes", sizes, 0.0, unit="m")
    a = check_range("aperture", aperture, 0.0, low_open=True, unit="m")
    if (open_area is None) == (wire is None):
        raise InputError("open_area", "give either the open area or the wire thickness")
    if wire is not None:
        w = check_range("wire", wire, 0.0, unit="m")
        fo = (a / (a + w)) ** 2
    else:
        fo = check_range("open_area", open_area, 0.0, 1.0, low_open=True)
    x = np.minimum(d / a, 1.0)
    return fo * (1.0 - x) ** 2


def rates_from_probability(probability, trials_per_length: float) -> np.ndarray:
    """First-order rate constant along the deck from a passage probability per trial [1/m].

    With n_L presentations per metre, each passed with probability p, the fraction not yet
    passed after a length l is (1 − p)^{n_L l} = exp(−k l):

        k = −n_L ln(1 − p) [1/m].

    Returns
    -------
    ndarray
        k [1/m] per class (inf where p = 1).

    References
    ----------
    .. [1] King, R.P., 2001. Modeling and Simulation of Mineral Processing Systems, ch. 4
       (the probability screen and its number of presentations).

    >>> float(rates_from_probability(0.5, 10.0).round(6))
    6.931472
    """
    p = check_array("probability", probability, 0.0, 1.0)
    n = check_range("trials_per_length", trials_per_length, 0.0, low_open=True, unit="1/m")
    with np.errstate(divide="ignore"):
        return -n * np.log1p(-p)


#: Smallest aperture of Karra's correlation [m]: fitted on industrial screens from about 1 mm
#: up; the basic capacity turns negative below 0.6 mm.
KARRA_MIN_APERTURE = 1e-3


def karra_basic_capacity(aperture: float) -> float:
    """Karra's basic unit capacity of a vibrating screen, A [t/(h·m²)] (aperture h in mm):

        A = 12.13 h^0.32 − 10.3   (h < 51 mm),
        A = 0.34 h + 14.41        (h >= 51 mm).

    Parameters
    ----------
    aperture : float
        h [m].

    Returns
    -------
    float
        A [t/(h·m²)] (the unit of the correlation; SI users divide by 3.6 for kg/(s·m²)).

    Raises
    ------
    InputError
        For an aperture below 1 mm: the correlation was fitted for coarse screens (from about
        1 mm) and goes to zero at 0.6 mm and negative below, so it is refused for the 44–150 µm
        fine screens of this project rather than extrapolated.

    References
    ----------
    .. [1] Karra, V.K., 1979. Development of a model for predicting the screening performance
       of a vibrating screen. CIM Bulletin 72(804), 167–171.
    .. [2] King, R.P., 2001. Modeling and Simulation of Mineral Processing Systems, ch. 4.

    >>> round(karra_basic_capacity(10e-3), 3)
    15.043
    """
    h = check_range("aperture", aperture, 0.0, low_open=True, unit="m")
    if h < KARRA_MIN_APERTURE:
        raise InputError(
            "aperture",
            f"{h * 1e6:g} um is below the range of Karra's capacity correlation "
            f"(fitted from about {KARRA_MIN_APERTURE * 1e3:g} mm up; it is negative below "
            "0.6 mm): use a kinetic model for fine screens",
        )
    mm = h * 1e3
    return 12.13 * mm**0.32 - 10.3 if mm < 51.0 else 0.34 * mm + 14.41
