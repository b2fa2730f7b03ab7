"""Transport laws of the bed along a vibrating deck, selectable by name (``TRANSPORT_LAWS``).

- ``hop``: the point mass that rides the deck without slipping and lands with a perfectly
  inelastic, no-slip impact (``deck.transport_speed``; the "no sliding, plastic impact" limit
  of Sloot & Kruyt 1996). No material constant.
- ``slide-hop``: the same point mass with Coulomb friction μ against the deck — the rest, slide
  and flight phases of Sloot & Kruyt's point-mass theory (:func:`sliding_transport`). Riding
  the deck, the bed slips forward where the normal load falls towards take-off (and down an
  inclined deck), which the no-slip hop misses: just above Γ = 1 that is most of the transport.

Every law returns a ``deck.DeckMotion`` (speed, mean flight, landings per metre); the landings
and flights are the same in both (with a plastic impact the normal motion does not depend on
the tangential one), only the speed differs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from sonoscreen.errors import InputError, check_range
from sonoscreen.screening.kinetic.deck import (
    GRAVITY,
    THROW_NUMBER_MAX,
    DeckMotion,
    transport_speed,
)

#: Sliding friction of the bed on the deck used where a case gives none [-]: the DEM patch's
#: sphere–wall value (examples/screen_patch_dry.toml), in the 0.4–0.6 of granular materials on
#: steel and polyurethane decks measured by Sloot & Kruyt's method (a stated choice).
DECK_FRICTION = 0.5

#: Largest friction coefficient accepted: beyond, the slip segments near take-off lose their
#: digits; 10⁴ is already the no-slip hop to 1e-5.
FRICTION_MAX = 1e4


@njit(cache=True)
def _flight_residual(tau, theta_s, gamma):
    """Height of the particle above the deck over A sin β, a phase τ after a take-off at θ_s
    with the deck's velocity (the hop model's landing residual)."""
    return (
        math.sin(theta_s)
        + math.cos(theta_s) * tau
        - tau * tau / (2.0 * gamma)
        - math.sin(theta_s + tau)
    )


@njit(cache=True)
def _slide_segment(s, theta, tau, c0, c1):
    """Relative speed and relative distance [m/s, m·rad/(rad/s)] after a phase τ of a segment
    with ds/dθ = c0 + c1 sin θ: s(θ + τ) and ∫ s dθ (the caller divides by ω)."""
    c = math.cos(theta)
    s1 = s + c0 * tau + c1 * (c - math.cos(theta + tau))
    dist = (
        s * tau + 0.5 * c0 * tau * tau + c1 * (c * tau - (math.sin(theta + tau) - math.sin(theta)))
    )
    return s1, dist


@njit(cache=True)
def _march(gamma, omega, amp_t, amp_n, g_t, g_n, mu, steps, transient, cycles):
    """The point mass of :func:`sliding_transport`, marched in the deck's phase θ.

    Returns (relative distance [m], phase elapsed [rad], phase in flight [rad], landings) over
    the take-offs from ``transient`` cycles to ``transient + cycles`` cycles."""
    two_pi = 2.0 * math.pi
    h = two_pi / steps
    theta0 = math.asin(1.0 / gamma)
    a_t = amp_t * omega  # deck tangential velocity amplitude A ω cos β [m/s]
    a_n = amp_n * omega  # A ω sin β [m/s]
    # contact: ds/dθ = [g_t − σ μ g_n]/ω + (A ω)(cos β + σ μ sin β) sin θ
    theta = 0.0
    s = 0.0
    dist = 0.0
    flown = 0.0
    landings = 0
    start_theta = -1.0
    start_dist = 0.0
    start_flown = 0.0
    start_landings = 0
    t_begin = two_pi * transient
    t_end = two_pi * (transient + cycles)
    stick = True
    sigma = 0.0
    segments = 0
    limit = 64 * steps * (transient + cycles + 1)
    while True:
        # ---- contact from theta to the next take-off phase
        k = math.ceil((theta - theta0) / two_pi - 1e-12)
        t_off = theta0 + two_pi * k
        if t_off < theta:
            t_off += two_pi
        if math.sin(theta) > 1.0 / gamma:  # the deck falls faster than g: leave at once
            t_off = theta
        while theta < t_off:
            segments += 1
            if segments > limit:
                raise RuntimeError("slide-hop march made no progress")
            end = min(theta + h, t_off)
            if stick:
                gt = g_t + a_t * omega * math.sin(end)
                nn = g_n - a_n * omega * math.sin(end)
                if abs(gt) <= mu * nn:
                    theta = end
                    continue
                lo, hi = theta, end  # the stick fails inside: bisect the margin μN − |G|
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    gm = g_t + a_t * omega * math.sin(mid)
                    if abs(gm) <= mu * (g_n - a_n * omega * math.sin(mid)):
                        lo = mid
                    else:
                        hi = mid
                theta = hi
                stick = False
                sigma = 1.0 if g_t + a_t * omega * math.sin(theta) > 0.0 else -1.0
                continue
            c0 = (g_t - sigma * mu * g_n) / omega
            c1 = a_t + sigma * mu * a_n
            s1, dd = _slide_segment(s, theta, end - theta, c0, c1)
            if s1 * sigma > 0.0:
                s = s1
                dist += dd / omega
                theta = end
                continue
            lo, hi = 0.0, end - theta  # the slip stops inside: bisect s = 0
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                sm, _d = _slide_segment(s, theta, mid, c0, c1)
                if sm * sigma > 0.0:
                    lo = mid
                else:
                    hi = mid
            _s, dd = _slide_segment(s, theta, hi, c0, c1)
            dist += dd / omega
            theta += hi
            s = 0.0
            gt = g_t + a_t * omega * math.sin(theta)
            if abs(gt) <= mu * (g_n - a_n * omega * math.sin(theta)):
                stick = True
            else:
                sigma = 1.0 if gt > 0.0 else -1.0
        # ---- take-off at theta
        if start_theta < 0.0 and theta >= t_begin:
            start_theta, start_dist, start_flown, start_landings = theta, dist, flown, landings
        elif start_theta >= 0.0 and theta >= t_end:
            break
        theta_s = theta
        tau = 0.0
        while True:
            tau_n = tau + h
            if _flight_residual(tau_n, theta_s, gamma) <= 0.0:
                break
            tau = tau_n
        lo = tau if tau > 0.0 else 1e-12
        hi = tau_n
        if _flight_residual(lo, theta_s, gamma) > 0.0:
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if _flight_residual(mid, theta_s, gamma) > 0.0:
                    lo = mid
                else:
                    hi = mid
            tau = hi
        else:  # grazing start (Γ → 1): no flight, as in the hop model
            tau = lo
        s, dd = _slide_segment(s, theta_s, tau, g_t / omega, a_t)
        dist += dd / omega
        theta = theta_s + tau
        flown += tau
        landings += 1
        # ---- plastic impact: the normal relative speed goes, friction takes at most μ of it
        vn = a_n * (math.cos(theta_s) - tau / gamma - math.cos(theta))
        jt = mu * abs(vn)
        if abs(s) <= jt:
            s = 0.0
        else:
            s -= jt if s > 0.0 else -jt
        if s == 0.0:
            gt = g_t + a_t * omega * math.sin(theta)
            stick = abs(gt) <= mu * (g_n - a_n * omega * math.sin(theta))
            if not stick:
                sigma = 1.0 if gt > 0.0 else -1.0
        else:
            stick = False
            sigma = 1.0 if s > 0.0 else -1.0
    return (
        dist - start_dist + amp_t * (math.sin(theta) - math.sin(start_theta)),
        theta - start_theta,
        flown - start_flown,
        landings - start_landings,
    )


def sliding_transport(
    amplitude: float,
    frequency: float,
    throw_angle: float,
    deck_angle: float = 0.0,
    friction: float = DECK_FRICTION,
    *,
    steps: int = 720,
    cycles: int = 60,
) -> DeckMotion:
    """Mean transport speed of a bed on a linearly vibrating deck: a point mass with rest,
    slide and flight phases (Coulomb friction) and plastic landings.

    Deck frame: x along the deck (positive in the transport direction, downhill on a deck
    declined at α), y normal to it. The deck moves as A sin θ, θ = ωt, along a line at β to
    its surface. Throw number Γ = A ω² sin β/(g cos α). In contact the normal load per unit
    mass is N(θ) = g cos α − A ω² sin β sin θ and the tangential force that keeps the mass at
    rest on the deck is G(θ) = g sin α + A ω² cos β sin θ (per unit mass, in the deck's frame);
    with the slip speed s = ẋ − ẋ_deck:

        rest:    s = 0 while |G| <= μ N,
        slide:   ds/dt = G − μ N sign(s)                    [m/s²],
        flight:  ds/dt = G  (from the take-off, N = 0 at sin θ₀ = 1/Γ, to the landing),

    the landing found as in ``deck.transport_speed`` (the normal motion is the hop model's).
    The landing is plastic in the normal direction; Coulomb friction acts through the impact,
    so the tangential impulse is at most μ times the normal one:

        s⁺ = s⁻ − sign(s⁻) min(|s⁻|, μ |v_n⁻|)              [m/s],

    v_n⁻ the normal approach speed (the hop model takes s⁺ = 0, the limit μ → ∞; Brach 2007,
    ch. 3, for the impulse-ratio law). Each segment with a fixed contact state is integrated in
    closed form (ds/dθ = c₀ + c₁ sin θ); the phases where a slip stops, a rest ends and the mass
    lands are found by bisection, within steps of 2π/``steps``. The speed is the mean of
    ẋ over the take-offs from cycle 20 to cycle 20 + ``cycles``, the deck's own displacement
    between them included.

    Parameters
    ----------
    amplitude : float
        A, amplitude along the throw line [m].
    frequency : float
        f [Hz].
    throw_angle : float
        β [rad], in (0, π/2].
    deck_angle : float
        α [rad], in [0, π/3], declining in the direction of transport.
    friction : float
        μ, sliding (= static) friction coefficient of the bed on the deck [-], in (0, 10⁴]
        (the large values for the no-slip limit).
    steps : int
        Steps per deck cycle for the event search, >= 90.
    cycles : int
        Deck cycles averaged after 20 cycles of transient, >= 1.

    Returns
    -------
    DeckMotion
        Throw number, take-off phase, mean flight, speed, hop length u/f, landings per metre.

    Notes
    -----
    Valid for 1 < Γ <= 10 (as the hop model; at Γ <= 1 there are no landings, the trials of the
    wet-screen model). It treats the bed as one mass (Sloot & Kruyt's basic assumption): the
    bed's own bouncing is not resolved, its effect is carried by μ. With μ → ∞ it tends to the hop
    model as 1/μ (tested). At β = 90° on a level deck G and the slip vanish and so does the
    speed. Sloot & Kruyt found such a point-mass theory fairly good for slide conveyors and
    larger deviations for throw conveyors (their abstract); here it is checked against the DEM
    patch (``docs/kinetic.md``).

    References
    ----------
    .. [1] Sloot, E.M., Kruyt, N.P., 1996. Theoretical and experimental study of the transport
       of granular materials by inclined vibratory conveyors. Powder Technology 87, 203–210.
    .. [2] Gaberson, H.A., 1972. Particle motion on oscillating conveyors, part 1: the
       equations of motion and the rules for predicting motion form transitions. J. Eng. Ind.
       (Trans. ASME) 94, 50–56.
    .. [3] Brach, R.M., 2007. Mechanical Impact Dynamics: Rigid Body Collisions, 2nd ed. Brach
       Engineering (impulse ratio bounded by the friction coefficient).
    .. [4] Blekhman, I.I., Dzhanelidze, G.Yu., 1964. Vibrational Displacement. Nauka, Moscow.

    >>> m = sliding_transport(1.5e-3, 25.0, math.radians(45.0), friction=1e4)
    >>> round(m.speed, 3)  # the hop model's 0.155
    0.155
    """
    a = check_range("amplitude", amplitude, 0.0, low_open=True, unit="m")
    f = check_range("frequency", frequency, 0.0, low_open=True, unit="Hz")
    beta = check_range("throw_angle", throw_angle, 0.0, math.pi / 2, low_open=True, unit="rad")
    alpha = check_range("deck_angle", deck_angle, 0.0, math.pi / 3, unit="rad")
    mu = check_range("friction", friction, 0.0, FRICTION_MAX, low_open=True)
    for name, value, low in (("steps", steps, 90), ("cycles", cycles, 1)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
            raise InputError(name, f"{value!r} is not a whole number >= {low}")
    return _sliding(
        float(a), float(f), float(beta), float(alpha), float(mu), int(steps), int(cycles)
    )


#: Cycles of transient before the average of :func:`sliding_transport`.
_TRANSIENT = 20


@lru_cache(maxsize=4096)
def _sliding(a, f, beta, alpha, mu, steps, cycles) -> DeckMotion:
    """:func:`sliding_transport` on validated inputs; cached (a calibration asks for the same
    amplitudes hundreds of times)."""
    omega = 2.0 * math.pi * f
    g_n = GRAVITY * math.cos(alpha)
    gamma = a * omega**2 * math.sin(beta) / g_n
    if not 1.0 < gamma <= THROW_NUMBER_MAX:
        raise InputError(
            "throw_number",
            f"Γ = A ω² sin β/(g cos α) = {gamma:.4g} from A = {a:g} m, f = {f:g} Hz, "
            f"β = {math.degrees(beta):g}°, α = {math.degrees(alpha):g}° is outside the "
            f"slide-hop model's range (1, {THROW_NUMBER_MAX:g}]",
        )
    dist, phase, flown, count = _march(
        gamma,
        omega,
        a * math.cos(beta),
        a * math.sin(beta),
        GRAVITY * math.sin(alpha),
        g_n,
        mu,
        steps,
        _TRANSIENT,
        cycles,
    )
    speed = dist * omega / phase
    return DeckMotion(
        throw_number=gamma,
        lift_off_phase=math.asin(1.0 / gamma),
        flight_phase=flown / count,
        speed=speed,
        hop_length=speed / f,
        trials_per_length=count * omega / (phase * speed) if speed > 0.0 else math.inf,
        # the normal motion, plastic landings included, is the hop's whatever the friction
        landing_speed=transport_speed(a, f, beta, alpha).landing_speed,
        frequency=f,
        reference="Sloot & Kruyt 1996, Powder Technol. 87:203-210 (rest, slide and flight "
        "phases of a point mass; Coulomb friction through the plastic landing)",
    )


@dataclass(frozen=True)
class TransportLaw:
    """A transport law: its name, function (A, f, β, α, **params) -> DeckMotion, the names of
    its material parameters and its source."""

    name: str
    function: Callable[..., DeckMotion]
    parameters: tuple[str, ...]
    reference: str


TRANSPORT_LAWS: dict[str, TransportLaw] = {
    law.name: law
    for law in (
        TransportLaw(
            "hop",
            transport_speed,
            (),
            "Sloot & Kruyt 1996 (no sliding, plastic impact); Mehta & Luck 1990",
        ),
        TransportLaw(
            "slide-hop",
            sliding_transport,
            ("friction",),
            "Sloot & Kruyt 1996 (rest, slide and flight phases, Coulomb friction)",
        ),
    )
}


def deck_motion(
    law: str,
    amplitude: float,
    frequency: float,
    throw_angle: float,
    deck_angle: float = 0.0,
    **parameters: float,
) -> DeckMotion:
    """The deck motion by the transport law named ``law`` (``TRANSPORT_LAWS``); ``parameters``
    are the law's material parameters (``slide-hop``: ``friction`` μ [-]), others refused."""
    if law not in TRANSPORT_LAWS:
        raise InputError("transport", f"{law!r} is not one of {sorted(TRANSPORT_LAWS)}")
    entry = TRANSPORT_LAWS[law]
    extra = sorted(set(parameters) - set(entry.parameters))
    if extra:
        raise InputError(
            "transport", f"{law!r} takes {list(entry.parameters) or 'no parameters'}, not {extra}"
        )
    return entry.function(amplitude, frequency, throw_angle, deck_angle, **parameters)


__all__ = [
    "DECK_FRICTION",
    "TRANSPORT_LAWS",
    "TransportLaw",
    "deck_motion",
    "sliding_transport",
]
