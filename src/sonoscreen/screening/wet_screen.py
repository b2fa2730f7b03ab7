"""A fine wet screen as the diffusion–separation model: coefficients from the deck, the pulp
and the acoustic state, and the efficiency the study measures.

For one operating point (deck amplitude A, frequency f, throw angle β, deck angle α) and
class i (size d_i, particle density ρ_i), with the no-ultrasound constants c_D, k_w, X₀ of
:class:`Coefficients` and the acoustic state of :mod:`sonoscreen.screening.ultrasound`:

- transport speed u and landings per second ν_L = n_L u from the deck's motion by the case's
  transport law (``kinetic.transport.TRANSPORT_LAWS``: the no-slip hop, or the point mass
  that also slides with friction μ; Sloot & Kruyt 1996, no fitted constant); both land the
  bed plastically, and each point reports the impact Stokes number of each class's landings
  in the liquid (``kinetic.impact``: no rebound below St ≈ 10);
- bed depth H = W/(ρ_b u B), the pulp layer's solids concentration ρ_b = φ ρ̄_s
  (``kinetic.deck.bed_depth``; Soldinger 2002);
- floc fraction of the fines X = X₀ exp(−χ E_v/E_b) and the pulp's relative viscosity
  η_r = KD(φ_eff) (``ultrasound.floc_fraction``, ``ultrasound.relative_viscosity``);
- segregation velocity towards the mesh V_i = f_fl (ρ_i − ρ_l) g d_i² / (18 μ_l η_r): Stokes
  settling through the pulp taken as a continuum of viscosity μ_l η_r (the "resistance of the
  medium" of the study), while the bed is loose: f_fl = min(1, ν_L Δt_fl) is the fraction of
  the time the bed is in flight (Δt_fl the mean flight of the hop model). Riding the deck the
  bed is packed and the fines are held; thrown, it dilates and they percolate (the voids that
  open in flight are where fines fall through a vibrated bed: Rosato et al. 1987, a choice of
  this model, not a fitted factor);
- macro-diffusion D_i = c_D d_i √T_i (``ultrasound.granular_temperature``);
- mesh permeability κ_i = k_w p_i ν_L ℓ_i: the particles of class i within one diameter of
  the mesh are presented ν_L times a second and pass with Gaudin's probability
  p_i = f_o (1 − d_i/a)² (``kinetic.deck.gaudin_probability``), the probability screen per
  trial; k_w counts the presentations per landing (the water draining through the mesh carries
  fines between landings). ℓ_i (:func:`mesh_layer`) is the depth of the mesh layer over the
  concentration at the mesh, ∫₀^{d_i} c dz / c(0) for the segregated profile
  c(0) e^{−V_i z/D_i} (the sedimentation equilibrium of Mason & Weaver 1924): d_i in a mixed
  bed, D_i/V_i where segregation packs the class into a layer thinner than a particle, so that
  no particle is tried more than k_w times a landing. There the passage per unit deck length
  is k_w p_i ν_L/u = k_w p_i n_L, the probability screen of the stratified layer: a longer hop
  (fewer landings per metre) passes less;
- the diffusion–separation model (``kinetic``, model ``diffusion-separation``) gives the
  fraction of the free fines passed; fines in flocs do not pass (a floc is larger than the
  aperture), so the partition to oversize of class i is E_i = X + (1 − X) E_i,free for the
  classes finer than the aperture and 1 for the others.

The screening efficiency is the study's η = m_Sp/m_St: the mass of undersize-sized particles
(finer than the aperture) passed over that in the feed (Σ over those classes).

References
----------
.. [1] Sloot, E.M., Kruyt, N.P., 1996. Powder Technology 87, 203–210.
.. [2] Soldinger, M., 2002. Minerals Engineering 15, 7–17.
.. [3] Gaudin, A.M., 1939. Principles of Mineral Dressing. McGraw-Hill.
.. [4] Blekhman, I.I., 2000. Vibrational Mechanics. World Scientific (diffusion–separation).
.. [5] Rosato, A., Strandburg, K.J., Prinz, F., Swendsen, R.H., 1987. Why the Brazil nuts
   are on top: size segregation of particulate matter by shaking. Phys. Rev. Lett. 58,
   1038–1040.
.. [6] Mason, M., Weaver, W., 1924. The settling of small particles in a fluid. Physical
   Review 23, 412–426.
.. [7] King, R.P., 2001. Modeling and Simulation of Mineral Processing Systems.
   Butterworth-Heinemann, ch. 4 (the probability screen).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sonoscreen.errors import InputError, check_array, check_range
from sonoscreen.records import Record
from sonoscreen.screening.kinetic import DeckFeed, KineticResult, run_model
from sonoscreen.screening.kinetic.base import phi1
from sonoscreen.screening.kinetic.deck import (
    GRAVITY,
    DeckMotion,
    bed_depth,
    gaudin_probability,
)
from sonoscreen.screening.kinetic.impact import impact_stokes_number
from sonoscreen.screening.kinetic.transport import DECK_FRICTION, TRANSPORT_LAWS, deck_motion
from sonoscreen.screening.ultrasound import (
    FLOC_BREAKUP_ENERGY,
    FLOC_SOLIDS_FRACTION,
    AcousticState,
    floc_fraction,
    granular_temperature,
    relative_viscosity,
)


def mesh_layer(sizes, diffusivity, velocity) -> np.ndarray:
    """Depth of the layer the mesh tries, over the concentration at the mesh [m]:

        ℓ = ∫₀^d e^{−V z/D} dz = (D/V)(1 − e^{−V d/D})      (ℓ = d at V = 0),

    for a class of size d segregating at V against a macro-diffusion D, whose profile next to
    the mesh is the zero-flux balance D c' + V c = 0 (the sedimentation equilibrium,
    c ∝ e^{−V z/D}; Mason & Weaver 1924). ℓ → d for a mixed class (V d/D → 0) and → D/V where
    segregation packs it into a layer thinner than a particle; ℓ <= d always.

    Parameters
    ----------
    sizes : array (n,)
        d [m].
    diffusivity : array (n,)
        D [m²/s], > 0.
    velocity : array (n,)
        V, segregation velocity towards the mesh [m/s], >= 0.

    Returns
    -------
    ndarray
        ℓ [m] per class.

    References
    ----------
    .. [1] Mason, M., Weaver, W., 1924. Physical Review 23, 412–426.

    >>> mesh_layer([50e-6, 50e-6], [1e-6, 1e-9], [0.0, 1e-3]).round(12).tolist()  # d; ≈ D/V
    [5e-05, 1e-06]
    """
    d = check_array("sizes", sizes, 0.0, unit="m")
    diff = check_array("diffusivity", diffusivity, 0.0, low_open=True, unit="m2/s")
    v = check_array("velocity", velocity, 0.0, unit="m/s")
    pe = v * d / diff  # V d/D
    return d * phi1(pe)


@dataclass(frozen=True, eq=False)
class WetScreen(Record):
    """The screen, its feed and the pulp of one case (SI; classes coarse to fine).

    Parameters
    ----------
    length, width : float
        Deck length L and width B [m].
    sections : int
        Sections along the deck (the study's Fig. 5 counters).
    aperture : float
        a [m].
    open_area : float
        f_o [-].
    frequency : float
        f [Hz].
    throw_angle, deck_angle : float
        β and α [rad].
    sizes, densities, feed : array (n,)
        d_i [m], ρ_i [kg/m³], solids feed per class [kg/s].
    volume_fraction : float
        φ, solids volume fraction of the feed pulp [-].
    liquid_density, liquid_viscosity : float
        ρ_l [kg/m³], μ_l [Pa s].
    floc_breakup_energy, floc_solids_fraction : float
        E_b [J/m³] and φ_f [-] (``screening.ultrasound``).
    cells, steps_per_section : int
        Resolution of the diffusion–separation solver.
    transport : str
        Transport law of the bed (``kinetic.transport.TRANSPORT_LAWS``): ``"hop"`` or
        ``"slide-hop"``.
    deck_friction : float
        μ [-], friction of the bed on the deck (used by ``"slide-hop"``).
    """

    length: float
    width: float
    sections: int
    aperture: float
    open_area: float
    frequency: float
    throw_angle: float
    deck_angle: float
    sizes: np.ndarray
    densities: np.ndarray
    feed: np.ndarray
    volume_fraction: float
    liquid_density: float
    liquid_viscosity: float
    floc_breakup_energy: float = FLOC_BREAKUP_ENERGY
    floc_solids_fraction: float = FLOC_SOLIDS_FRACTION
    cells: int = 40
    steps_per_section: int = 24
    transport: str = "hop"
    deck_friction: float = DECK_FRICTION

    def __post_init__(self) -> None:
        if self.transport not in TRANSPORT_LAWS:
            raise InputError(
                "transport", f"{self.transport!r} is not one of {sorted(TRANSPORT_LAWS)}"
            )
        check_range("deck_friction", self.deck_friction, 0.0, 1e4, low_open=True)
        d = check_array("sizes", self.sizes, 0.0, low_open=True, unit="m").reshape(-1)
        rho = check_array("densities", self.densities, self.liquid_density, low_open=True)
        m = check_array("feed", self.feed, 0.0, unit="kg/s").reshape(-1)
        if rho.shape != d.shape or m.shape != d.shape:
            raise InputError("densities", f"need one density and one feed per class ({d.size})")
        object.__setattr__(self, "sizes", d)
        object.__setattr__(self, "densities", rho.reshape(-1))
        object.__setattr__(self, "feed", m)
        check_range("open_area", self.open_area, 0.0, 1.0, low_open=True)
        check_range("width", self.width, 0.0, low_open=True, unit="m")
        check_range("volume_fraction", self.volume_fraction, 0.0, 0.605, low_open=True)
        if not np.any(d < self.aperture):
            raise InputError("aperture", f"{self.aperture * 1e6:g} um: no class is finer")
        self.deck_feed()  # validates length, sections, aperture, feed

    def motion(self, amplitude: float) -> DeckMotion:
        """The deck's motion at amplitude ``amplitude`` [m] by the screen's transport law."""
        takes = TRANSPORT_LAWS[self.transport].parameters
        params = {"friction": self.deck_friction} if "friction" in takes else {}
        return deck_motion(
            self.transport,
            amplitude,
            self.frequency,
            self.throw_angle,
            self.deck_angle,
            **params,
        )

    def impact_stokes(self, amplitude: float) -> np.ndarray:
        """St = ρ_i v_L d_i/(9 μ_l) of each class's landings at amplitude ``amplitude`` [m]
        (``kinetic.impact``; the liquid's viscosity: the gap at impact is thinner than the
        fines, so the pulp's apparent viscosity does not act there) [-]."""
        v = self.motion(amplitude).landing_speed
        return impact_stokes_number(self.sizes, self.densities, v, self.liquid_viscosity)

    def deck_feed(self) -> DeckFeed:
        return DeckFeed(self.length, self.sections, self.sizes, self.feed, self.aperture)

    @property
    def fines(self) -> np.ndarray:
        """True for the classes finer than the aperture (the study's undersize-sized)."""
        return self.sizes < self.aperture

    @property
    def mean_density(self) -> float:
        """Mass-weighted harmonic mean particle density ρ̄_s [kg/m³] (volumes add)."""
        return float(self.feed.sum() / (self.feed / self.densities).sum())


@dataclass(frozen=True)
class Coefficients(Record):
    """The no-ultrasound model's constants (calibrated on data, ``screening.calibrate``).

    ``diffusion`` c_D [-] of D = c_D d √T; ``presentation`` k_w [-] of κ = k_w p ν_L ℓ;
    ``floc_fraction`` X₀ [-], the fraction of the fines held in flocs without ultrasound.
    """

    diffusion: float
    presentation: float
    floc_fraction: float

    def __post_init__(self) -> None:
        check_range("coefficients.diffusion", self.diffusion, 0.0, low_open=True)
        check_range("coefficients.presentation", self.presentation, 0.0)
        check_range("coefficients.floc_fraction", self.floc_fraction, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class ScreenPoint(Record):
    """One operating point: the deck's motion, the model's coefficients and the products."""

    amplitude: float  #: A [m]
    motion: DeckMotion
    depth: float  #: H [m]
    floc_fraction: float  #: X [-]
    relative_viscosity: float  #: η_r [-]
    D: np.ndarray  #: [m²/s] per class
    V: np.ndarray  #: [m/s]
    kappa: np.ndarray  #: [m/s]
    impact_stokes: np.ndarray  #: St of each class's landings in the liquid [-] (``impact``)
    kinetic: KineticResult  #: the free particles' passage along the deck
    partition: np.ndarray  #: to oversize per class, flocs included [-]
    passed: np.ndarray  #: solids passed per section and class, flocs included [kg/s]
    efficiency: float  #: η = m_Sp/m_St [-]


def operating_point(
    screen: WetScreen, amplitude: float, coefficients: Coefficients, state: AcousticState
) -> ScreenPoint:
    """The screen of ``screen`` at deck amplitude ``amplitude`` [m] (module docstring)."""
    c = coefficients
    motion = screen.motion(amplitude)
    u = motion.speed
    landings = motion.trials_per_length * u
    rho_b = screen.volume_fraction * screen.mean_density
    depth = float(bed_depth(screen.feed.sum(), rho_b, u, screen.width))
    x = floc_fraction(c.floc_fraction, state, screen.floc_breakup_energy)
    fines = screen.fines
    flocked = x * screen.feed[fines].sum() / screen.feed.sum()
    eta_r = relative_viscosity(screen.volume_fraction, flocked, screen.floc_solids_fraction)
    d, rho = screen.sizes, screen.densities
    flight = min(motion.flight_phase / (2.0 * math.pi * screen.frequency) * landings, 1.0)
    v = (
        flight
        * (rho - screen.liquid_density)
        * GRAVITY
        * d**2
        / (18.0 * screen.liquid_viscosity * eta_r)
    )
    omega = 2.0 * math.pi * screen.frequency
    temp = granular_temperature(amplitude * omega, state, rho, screen.liquid_density)
    diff = c.diffusion * d * np.sqrt(temp)
    p = gaudin_probability(d, screen.aperture, open_area=screen.open_area)
    kappa = np.where(fines, c.presentation * p * landings * mesh_layer(d, diff, v), 0.0)
    kin = run_model(
        "diffusion-separation",
        screen.deck_feed(),
        {"D": diff, "V": v, "kappa": kappa, "speed": u, "depth": depth},
        cells=screen.cells,
        steps_per_section=screen.steps_per_section,
    )
    free = np.where(fines, 1.0 - x, 0.0)
    partition = 1.0 - free * (1.0 - kin.partition)
    passed = kin.passed * free
    eff = float(passed[:, fines].sum() / screen.feed[fines].sum())
    return ScreenPoint(
        amplitude=float(amplitude),
        motion=motion,
        depth=depth,
        floc_fraction=x,
        relative_viscosity=eta_r,
        D=diff,
        V=v,
        kappa=kappa,
        impact_stokes=screen.impact_stokes(amplitude),
        kinetic=kin,
        partition=partition,
        passed=passed,
        efficiency=eff,
    )


def efficiency_curve(
    screen: WetScreen, amplitudes, coefficients: Coefficients, state: AcousticState
) -> np.ndarray:
    """η [-] at each deck amplitude [m]."""
    a = check_array("amplitudes", amplitudes, 0.0, low_open=True, unit="m").reshape(-1)
    return np.array(
        [operating_point(screen, float(ai), coefficients, state).efficiency for ai in a]
    )


__all__ = [
    "Coefficients",
    "ScreenPoint",
    "WetScreen",
    "efficiency_curve",
    "mesh_layer",
    "operating_point",
]
