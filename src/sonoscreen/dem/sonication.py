"""The sound field and the cavitation along a deck, for the DEM's ultrasound terms.

The acoustic chain of ``scenario.run.acoustic_chain`` (transducer → attenuation → bubble),
resolved along the deck instead of averaged over it:

1. the source's acoustic power P_a: given, or from the generator output through
   ``acoustics.transducer.Transducer`` (loaded by the pulp's ρ and c); its intensity at the
   tip face I₀ = P_a/A;
2. the pulp's amplitude attenuation α and sound speed c (``acoustics.attenuation.pulp_acoustics``:
   Urick's viscous absorption by the solids, Commander–Prosperetti bubbles of a log-normal
   population holding the free gas), and the plane-wave decay from the source along the deck,
   I(u) = I₀ exp(−2α (u − u_s)) downstream of the source (u >= u_s) and none upstream: the tip
   faces down the deck, so the deck absorbs at most P_a (a wave of I₀ both ways would carry
   2 P_a), w = I/c, p_a = √(2 ρ c I) (Kinsler et al. §5, §6). The wave keeps the tip's
   section A: the run's domain lies in the tip's beam (``docs/wet_screen_dem.md``);
3. at a few pressure amplitudes between the bubble's Blake threshold and the source's
   (``AMPLITUDES``, log-spaced), the Keller–Miksis bubble of radius R0
   (``acoustics.bubble.solve_bubble``, ``BUBBLE_CYCLES`` cycles, the last half analysed): its
   inertial collapses per second f_c, the largest radius R_max and the impulse moment
   I₁ = r ∫_lobe P_rad dt of the positive radiated-pressure lobe around each collapse
   (mean over the collapses), interpolated in ln p_a onto the deck's points (below the Blake
   threshold: no collapse).

The result feeds ``dem.agitation.Agitation`` (λ = n_b f_c, I₁, R_max) and the energy dose
P_a/Q of the floc break-up (``screening.ultrasound.floc_fraction``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from sonoscreen.acoustics.attenuation import acoustic_intensity, energy_density, pulp_acoustics
from sonoscreen.acoustics.bubble import BubbleModelWarning, solve_bubble
from sonoscreen.acoustics.bubble_models import Drive
from sonoscreen.acoustics.bubbly_liquid import lognormal_bubble_population
from sonoscreen.acoustics.thresholds import blake_threshold
from sonoscreen.acoustics.transducer import Transducer
from sonoscreen.errors import InputError, check_range
from sonoscreen.materials import Fluid
from sonoscreen.records import Record

#: Cycles of each bubble run (as ``scenario.run``'s acoustic chain); the last half is analysed.
BUBBLE_CYCLES = 10.0
#: Pressure amplitudes at which the bubble model is solved (log-spaced, threshold to source).
AMPLITUDES = 6
#: Observation distance of the radiated pressure [m] (I₁ = r ∫P_rad dt does not depend on it:
#: the study's P_rad is exactly A(t)/r).
DISTANCE = 0.01
#: Points of the tables along the deck.
POINTS = 33
#: The study's feed (``config.run.FeedConfig``): class edges [m] and mass fractions, for the
#: attenuation by the solids.
STUDY_SIZE_EDGES = (150e-6, 106e-6, 75e-6, 63e-6, 53e-6, 44e-6)
#: Bubble population of the free gas (``config.attenuation`` defaults).
GAS_GEOMETRIC_STD, GAS_CLASSES = 1.6, 48


@dataclass(frozen=True)
class CollapseStats(Record):
    """One bubble run at amplitude p_a: collapses per second f_c [Hz], R_max [m], I₁ [Pa s m],
    and the bubble model's validity warnings (e.g. a wall Mach number above 1)."""

    pressure_amplitude: float
    collapse_rate: float
    max_radius: float
    impulse_moment: float
    warnings: tuple[str, ...] = ()


def collapse_stats(
    pressure_amplitude: float, frequency: float, bubble_radius: float, liquid: Fluid
) -> CollapseStats:
    """The inertial collapses of a Keller–Miksis bubble driven at p_a [Pa] and f [Hz]
    (module docstring, item 3); no collapse: zeros."""
    t1 = BUBBLE_CYCLES / frequency
    with warnings.catch_warnings():  # kept in the record instead
        warnings.simplefilter("ignore", BubbleModelWarning)
        r = solve_bubble("keller-miksis", R0=bubble_radius,
                         drive=Drive(pressure_amplitude, frequency), cycles=BUBBLE_CYCLES,
                         liquid=liquid, distance=DISTANCE)  # fmt: skip
    times = [t for t in r.collapse_times if t >= 0.5 * t1]
    if not times:
        return CollapseStats(pressure_amplitude, 0.0, 0.0, 0.0, tuple(r.validity_warnings))
    t, p = r.t, r.radiated_pressure
    lobes = []
    for tc in times:
        k = int(np.searchsorted(t, tc))
        k = min(max(k, 0), t.size - 1)
        lo = k
        while lo > 0 and p[lo - 1] > 0.0:
            lo -= 1
        hi = k
        while hi < t.size - 1 and p[hi + 1] > 0.0:
            hi += 1
        lobes.append(float(np.trapezoid(np.maximum(p[lo : hi + 1], 0.0), t[lo : hi + 1])))
    late = r.t >= 0.5 * t1
    return CollapseStats(
        pressure_amplitude,
        len(times) / (0.5 * t1),
        float(np.max(r.R[late])),
        DISTANCE * float(np.mean(lobes)),
        tuple(r.validity_warnings),
    )


@dataclass(frozen=True)
class BedAcoustics(Record):
    """The sound and cavitation along the deck (SI), at ``distance`` u from the feed edge."""

    distance: np.ndarray  #: u [m]
    intensity: np.ndarray  #: I [W/m²]
    energy_density: np.ndarray  #: w [J/m³]
    pressure_amplitude: np.ndarray  #: p_a [Pa]
    collapse_rate: np.ndarray  #: f_c, collapses per bubble per second [Hz]
    max_radius: np.ndarray  #: R_max [m]
    impulse_moment: np.ndarray  #: I₁ [Pa s m]
    acoustic_power: float  #: P_a [W]
    source_intensity: float  #: I₀ [W/m²]
    attenuation: float  #: α [Np/m]
    sound_speed: float  #: c [m/s]
    pulp_density: float  #: [kg/m³]
    blake_threshold: float  #: [Pa]
    bubbles: tuple[CollapseStats, ...]

    @property
    def cavitating(self) -> bool:
        """Whether the bubbles collapse anywhere along the deck."""
        return bool(np.any(self.collapse_rate > 0.0))


def acoustic_power(power: float, power_is: str, frequency: float) -> float:
    """P_a [W]: ``power`` itself ("acoustic") or the transducer's at generator output ``power``
    ("generator": P_e = P_idle + P_gen/η_g, ``acoustics.transducer``)."""
    if power_is == "acoustic":
        return power
    if power_is != "generator":
        raise InputError("ultrasound.power_is", f"{power_is!r}; allowed: generator, acoustic")
    tr = Transducer(frequency=frequency, rated_power=max(power, Transducer.rated_power))
    return tr.state(tr.idle_power + power / tr.generator_efficiency).acoustic_power


def bed_acoustics(
    *,
    power: float,
    power_is: str,
    frequency: float,
    position: float,
    length: float,
    liquid: Fluid,
    solids_volume_fraction: float,
    solid_density: float,
    gas_volume_fraction: float,
    bubble_radius: float,
    size_edges=STUDY_SIZE_EDGES,
    mass_fractions=None,
) -> BedAcoustics:
    """The sound field and the collapses along a deck of ``length`` L [m] with the source at
    ``position`` u_s [m] (module docstring). An unbounded deck (L = inf, a periodic patch)
    gets one point: the bed at distance u_s from the source."""
    check_range("ultrasound.frequency", frequency, 0.0, low_open=True, unit="Hz")
    check_range("ultrasound.power", power, 0.0, unit="W")
    check_range("ultrasound.position", position, 0.0, unit="m")
    edges = np.asarray(size_edges, float)
    diameters = np.sqrt(edges[:-1] * edges[1:])
    fractions = np.ones(diameters.size) if mass_fractions is None else mass_fractions
    radii, numbers = ((), ())
    if gas_volume_fraction > 0.0:
        radii, numbers = lognormal_bubble_population(
            gas_volume_fraction, bubble_radius, GAS_GEOMETRIC_STD, GAS_CLASSES
        )
    ac = pulp_acoustics(frequency, diameters, fractions, solids_volume_fraction, solid_density,
                        liquid, bubble_radii=radii, bubble_number_densities=numbers)  # fmt: skip
    p_a = acoustic_power(power, power_is, frequency)
    i0 = p_a / Transducer(frequency=frequency).tip_area
    if math.isinf(length):
        u = np.array([0.0])
        gap = np.array([position])
    else:
        check_range("ultrasound.position", position, 0.0, length, unit="m")
        u = np.linspace(0.0, length, POINTS)
        gap = u - position
    # the tip faces down the deck: all of P_a travels downstream, none upstream of u_s
    intensity = np.where(gap >= 0.0, acoustic_intensity(np.maximum(gap, 0.0), i0,
                                                        ac.attenuation), 0.0)  # fmt: skip
    rho_c = ac.pulp_density * ac.sound_speed
    amp = np.sqrt(2.0 * rho_c * intensity)
    blake = blake_threshold(bubble_radius, liquid).pressure_amplitude
    stats: list[CollapseStats] = []
    rate = np.zeros(u.size)
    rmax = np.zeros(u.size)
    moment = np.zeros(u.size)
    top = float(amp.max())
    if gas_volume_fraction > 0.0 and top > blake:
        lows = float(max(blake, amp[amp > 0.0].min()))
        grid = np.geomspace(lows, top, AMPLITUDES) if top > lows * 1.001 else np.array([top])
        stats = [collapse_stats(float(a), frequency, bubble_radius, liquid) for a in grid]
        cols = np.array([[s.collapse_rate, s.max_radius, s.impulse_moment] for s in stats])
        above = amp >= blake
        la = np.log(amp[above])
        lg = np.log(grid)
        rate[above], rmax[above], moment[above] = (np.interp(la, lg, cols[:, j]) for j in range(3))
    return BedAcoustics(
        distance=u,
        intensity=intensity,
        energy_density=energy_density(intensity, ac.sound_speed),
        pressure_amplitude=amp,
        collapse_rate=rate,
        max_radius=rmax,
        impulse_moment=moment,
        acoustic_power=p_a,
        source_intensity=i0,
        attenuation=ac.attenuation,
        sound_speed=ac.sound_speed,
        pulp_density=ac.pulp_density,
        blake_threshold=blake,
        bubbles=tuple(stats),
    )
