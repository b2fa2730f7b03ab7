"""The main job (``sonoscreen run``): a ``RunCase`` -> ``RunRecord``.

How much does ultrasound in the feed raise the efficiency of a fine wet screen, and why:

1. the feed (the study's 5 classes, densities and Fe by ``OreMix``, pulp 1.65 g/cm³) and the
   screen (:class:`sonoscreen.screening.wet_screen.WetScreen`);
2. **calibration without ultrasound**: the model's c_D, k_w, X₀ fitted to the study's Fig. 7
   y2 only (``screening.calibrate``);
3. **the acoustic chain** at the case's power: the impact system's acoustic power, tip
   intensity and pressure (``acoustics.transducer``), the intensity and energy density along
   the deck in the pulp with its bubbles (``scenario.attenuation``), the 50 µm bubble at the
   source's pressure amplitude (``scenario.bubble``: inertial collapse or not) and its Blake
   threshold (``acoustics.thresholds``), the energy dose P_a/Q → :class:`AcousticState`
   (a pulp without free gas does not cavitate: the bubble is the study's 50 µm nucleus);
4. **prediction with ultrasound** from the calibrated constants and the acoustic state (no
   parameter fitted to y1), compared with the study's y1 (R², largest deviation);
5. at the reference amplitude: products by class with Fe (``screening.operator``), partition
   curves, passage per section along the deck; optional one-at-a-time sweeps of frequency,
   deck angle, feed rate and power.

Pure: no printing; ``progress(step, done, total)`` is called as the work advances.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sonoscreen.acoustics.thresholds import blake_threshold
from sonoscreen.acoustics.transducer import Transducer, TransducerState
from sonoscreen.analysis.regression import STUDY_FIG7
from sonoscreen.config.attenuation import AttenuationCase
from sonoscreen.config.bubble import BubbleCase
from sonoscreen.config.run import SOURCES, RunCase
from sonoscreen.materials import QUARTZ, OreMix, Pulp, Solid, water
from sonoscreen.records import Record, jsonable
from sonoscreen.scenario import attenuation as attenuation_job
from sonoscreen.scenario import bubble as bubble_job
from sonoscreen.scenario.attenuation import AttenuationRun
from sonoscreen.scenario.bubble import BubbleRun
from sonoscreen.screening.calibrate import (
    FLOC_FRACTION_BOUNDS,
    CurveCalibration,
    fit_efficiency_curve,
    fit_passage_rates,
    r2_score,
    read_passage_rates,
    study_curve_data,
)
from sonoscreen.screening.kinetic import DeckFeed
from sonoscreen.screening.operator import ScreenResult, screen
from sonoscreen.screening.streams import Stream
from sonoscreen.screening.ultrasound import SOURCES as COUPLING_SOURCES
from sonoscreen.screening.ultrasound import AcousticState
from sonoscreen.screening.wet_screen import (
    ScreenPoint,
    WetScreen,
    efficiency_curve,
    operating_point,
)

#: Drive cycles of the bubble run that decides the cavitation state (the study's Figs. 2-4
#: show a few cycles; a collapse, if any, happens in the first ones).
BUBBLE_CYCLES = 10.0

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True, eq=False)
class AcousticChain(Record):
    """The acoustic chain at one power: transducer state, field in the pulp, bubble."""

    generator_power: float  #: P_gen [W]
    transducer: TransducerState | None
    attenuation: AttenuationRun | None
    bubble: BubbleRun | None
    state: AcousticState

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"generator_power": self.generator_power, "state": self.state}
        if self.transducer is not None:
            out["transducer"] = self.transducer
        if self.attenuation is not None:
            res = self.attenuation.results[0]
            out["pulp"] = {
                "attenuation": res.attenuation,
                "penetration_depth": res.penetration_depth,
                "sound_speed": res.sound_speed,
            }
        if self.bubble is not None:
            r = self.bubble.response
            out["bubble"] = {
                "R_max_over_R0": r.R_max_over_R0,
                "collapses": len(r.collapse_times),
                "peak_radiated_pressure": r.peak_radiated_pressure,
                "validity_warnings": r.validity_warnings,
            }
        return jsonable(out)


@dataclass(frozen=True, eq=False)
class Sweep(Record):
    """η [%] with and without ultrasound against one operating variable (SI values)."""

    variable: str
    values: np.ndarray
    without: np.ndarray
    with_ultrasound: np.ndarray


@dataclass(frozen=True, eq=False)
class RunRecord(Record):
    """Everything the main job computed (SI; efficiencies in %)."""

    case: RunCase
    screen: WetScreen
    feed: Stream
    calibration: CurveCalibration
    acoustics: AcousticChain
    x: np.ndarray  #: Fig. 7 abscissa
    amplitude: np.ndarray  #: [m]
    without: np.ndarray  #: model η without ultrasound [%] (the calibrated fit)
    with_ultrasound: np.ndarray  #: model η predicted with ultrasound [%]
    gain_se: np.ndarray  #: standard error of the predicted gain from the fit's covariance [%]
    study_without: np.ndarray  #: y2 [%]
    study_with: np.ndarray  #: y1 [%]
    prediction_r2: float  #: R² of the prediction against y1 [-]
    prediction_max_deviation: float  #: max |prediction − y1| [%]
    mean_gain: float  #: mean of with − without over the points [%]
    mean_gain_se: float  #: its standard error from the fit's covariance [%]
    study_mean_gain: float  #: mean of y1 − y2 over the points [%]
    reference_x: float
    reference: tuple[ScreenPoint, ScreenPoint]  #: without, with ultrasound
    products: tuple[ScreenResult, ScreenResult]  #: without, with ultrasound
    sweeps: tuple[Sweep, ...]

    def points(self) -> list[dict[str, float]]:
        """Per operating point: x, amplitude, η both ways, the gain and y1, y2 [%], the bed's
        landing speed [m/s] and the largest impact Stokes number of its classes [-]."""
        return [
            {
                "x": float(x),
                "amplitude": float(a),
                "efficiency_without": float(e0),
                "efficiency_with": float(e1),
                "gain": float(e1 - e0),
                "gain_se": float(se),
                "study_without": float(s0),
                "study_with": float(s1),
                "landing_speed": self.screen.motion(float(a)).landing_speed,
                "impact_stokes_max": float(self.screen.impact_stokes(float(a)).max()),
            }
            for x, a, e0, e1, se, s0, s1 in zip(
                self.x, self.amplitude, self.without, self.with_ultrasound, self.gain_se,
                self.study_without, self.study_with, strict=True,
            )
        ]  # fmt: skip

    def parameters(self) -> dict[str, dict[str, Any]]:
        """Every input used, with its value (SI) and its source."""
        out: dict[str, dict[str, Any]] = {}
        dumped = self.case.model_dump()
        for key, source in SOURCES.items():
            section, name = key.split(".", 1)
            out[key] = {"value": dumped[section][name], "source": source}
        cal = self.calibration
        for name, value in cal.coefficients.to_dict().items():
            out[f"calibrated.{name}"] = {
                "value": value,
                "standard_error": cal.standard_errors[name],
                "source": "DEM passage rates (screening.calibrate.fit_passage_rates)"
                if name not in cal.free
                else "fitted to the study's Fig. 7 y2 (without ultrasound) only",
            }
        for name, source in COUPLING_SOURCES.items():
            out[f"coupling.{name}"] = {"source": source}
        out["acoustics.transducer"] = {
            "value": self.acoustics.transducer,
            "source": "sonoscreen.acoustics.transducer defaults (stated assumptions: "
            "eta_g 0.90, eta_t 0.75, 22 mm tip), load = the pulp",
        }
        return jsonable(out)

    def to_dict(self) -> dict[str, Any]:
        cal = self.calibration
        return jsonable(
            {
                "points": self.points(),
                "mean_gain": self.mean_gain,
                "mean_gain_se": self.mean_gain_se,
                "study_mean_gain": self.study_mean_gain,
                "prediction": {
                    "r2_against_y1": self.prediction_r2,
                    "max_deviation_from_y1": self.prediction_max_deviation,
                },
                "calibration": {
                    "on": "study Fig. 7 y2 (without ultrasound)",
                    "r2": cal.r2,
                    "rmse": cal.rmse,
                    "max_deviation": cal.max_deviation,
                    "coefficients": cal.coefficients,
                    "standard_errors": cal.standard_errors,
                    "correlation": cal.correlation,
                },
                "acoustics": self.acoustics,
                "reference": {
                    "x": self.reference_x,
                    "amplitude": self.reference[0].amplitude,
                    "throw_number": self.reference[0].motion.throw_number,
                    "speed": self.reference[0].motion.speed,
                    "bed_depth": self.reference[0].depth,
                    "efficiency": [100.0 * p.efficiency for p in self.reference],
                    "floc_fraction": [p.floc_fraction for p in self.reference],
                    "relative_viscosity": [p.relative_viscosity for p in self.reference],
                },
                "sweeps": list(self.sweeps),
                "parameters": self.parameters(),
            }
        )


def build_screen(case: RunCase, **changes: Any) -> tuple[WetScreen, Stream]:
    """The ``WetScreen`` and the feed ``Stream`` of ``case`` (``changes`` replace fields of
    the screen: ``frequency``, ``deck_angle``, ``feed``)."""
    f, s, m = case.feed, case.screen, case.model
    edges = np.asarray(f.size_edges)
    sizes = np.sqrt(edges[:-1] * edges[1:])
    fractions = np.asarray(f.mass_fractions, dtype=float)
    rate = changes.pop("solids_rate", f.solids_rate)
    feed = rate * fractions / fractions.sum()
    rho = np.asarray(f.particle_densities, dtype=float)
    liquid = water(f.temperature)
    mean_rho = float(fractions.sum() / (fractions / rho).sum())
    pulp = Pulp.from_pulp_density(mean_rho, f.pulp_density, liquid)
    deck = DeckFeed.from_section_length(s.length, s.section_length, sizes, feed, s.aperture)
    screen_ = WetScreen(
        length=s.length,
        width=s.width,
        sections=deck.sections,
        aperture=s.aperture,
        open_area=s.open_area,
        frequency=s.frequency,
        throw_angle=math.radians(s.throw_angle_deg),
        deck_angle=math.radians(s.deck_angle_deg),
        sizes=sizes,
        densities=rho,
        feed=feed,
        volume_fraction=pulp.volume_fraction,
        liquid_density=liquid.density,
        liquid_viscosity=liquid.viscosity,
        floc_breakup_energy=m.floc_breakup_energy,
        floc_solids_fraction=m.floc_solids_fraction,
        cells=m.cells,
        steps_per_section=m.steps_per_section,
        transport=m.transport,
        deck_friction=m.deck_friction,
    )
    screen_ = dataclasses.replace(screen_, **changes) if changes else screen_
    ore = OreMix(
        gangue=Solid(f.gangue_density, QUARTZ.young_modulus, QUARTZ.poisson_ratio, "gangue")
    )
    fe = np.array([ore.grade_from_density(r) for r in rho])
    water_rate = rate * (1.0 - pulp.mass_fraction) / pulp.mass_fraction
    stream = Stream(edges, feed, fe, water=water_rate, name="feed", ore=ore)
    return screen_, stream


def pulp_flow(stream: Stream, screen_: WetScreen) -> float:
    """Q, volume flow of the feed pulp [m³/s]."""
    solids = float((stream.solids / screen_.densities).sum())
    return solids + float(stream.water) / screen_.liquid_density


def acoustic_chain(
    case: RunCase, screen_: WetScreen, stream: Stream, power: float
) -> AcousticChain:
    """The acoustic state of the feed and the bed at generator output ``power`` [W]."""
    us, f = case.ultrasound, case.feed
    if power <= 0.0:
        return AcousticChain(0.0, None, None, None, AcousticState.silent())
    mean_rho = screen_.mean_density
    base = Transducer(frequency=us.frequency)
    electric = base.idle_power + power / base.generator_efficiency
    intensity = base.state(electric).tip_intensity  # independent of the load's ρc
    att = attenuation_job.run(
        AttenuationCase.model_validate(
            {
                "frequency": us.frequency,
                "liquid": {"temperature": f.temperature},
                "solids": {
                    "particle_density": mean_rho,
                    "pulp_density": f.pulp_density,
                    "size_edges": list(f.size_edges),
                    "mass_fractions": list(f.mass_fractions),
                },
                "gas": {"volume_fractions": [us.gas_volume_fraction],
                        "median_radius": us.bubble_radius},
                "source": {"intensity": intensity, "max_distance": screen_.length,
                           "points": 201},
            }
        )
    )  # fmt: skip
    res = att.results[0]
    tr = Transducer(
        frequency=us.frequency, load_density=res.pulp_density, load_sound_speed=res.sound_speed
    )
    q = pulp_flow(stream, screen_)
    ts = tr.state(electric, q)
    pa = ts.tip_pressure_amplitude
    bub = bubble_job.run(
        BubbleCase.model_validate(
            {
                "R0": us.bubble_radius,
                "cycles": BUBBLE_CYCLES,
                "drive": {"amplitude": pa, "frequency": us.frequency},
            }
        )
    )
    resp = bub.response
    w = att.energy_density[0]
    mean_w = float(np.trapezoid(w, att.distance) / (att.distance[-1] - att.distance[0]))
    state = AcousticState(
        acoustic_power=ts.acoustic_power,
        source_intensity=ts.tip_intensity,
        source_pressure_amplitude=pa,
        energy_dose=float(ts.energy_dose),
        bed_energy_density=mean_w,
        # no free gas, no bubble to collapse: the bubble model's nucleus needs free gas
        cavitating=us.gas_volume_fraction > 0 and len(resp.collapse_times) > 0,
        collapse_ratio=resp.R_max_over_R0,
        peak_collapse_pressure=max(resp.peak_radiated_pressure, 0.0),
        blake_threshold=blake_threshold(us.bubble_radius).pressure_amplitude,
    )
    return AcousticChain(power, ts, att, bub, state)


def with_dose(chain: AcousticChain, flow: float) -> AcousticState:
    """The chain's state with the energy dose P_a/Q for another pulp flow Q [m³/s]."""
    st = chain.state
    if st.acoustic_power == 0.0:
        return st
    return dataclasses.replace(st, energy_dose=st.acoustic_power / flow)


def _gain_se(
    screen_: WetScreen, amplitude: np.ndarray, cal: CurveCalibration, state: AcousticState
) -> np.ndarray:
    """SE of the predicted gain at each amplitude from the fit's covariance (delta method,
    central differences in the fitted ln c_D, ln k_w, X₀; one-sided at X₀'s lower bound 0),
    and last the SE of its mean."""
    beta = cal.fit.parameters
    grads = []
    for j, name in enumerate(cal.free):
        h = 1e-4 if name == "floc_fraction" else 1e-3
        low = FLOC_FRACTION_BOUNDS[0] if name == "floc_fraction" else -math.inf
        steps = (h, -h) if beta[j] - h >= low else (h, 0.0)
        vals = []
        for step in steps:
            b = beta.copy()
            b[j] += step
            c = cal.coefficients_at(b)
            gain = efficiency_curve(screen_, amplitude, c, state) - efficiency_curve(
                screen_, amplitude, c, AcousticState.silent()
            )
            vals.append(100.0 * gain)
        grads.append((vals[0] - vals[1]) / (steps[0] - steps[1]))
    g = np.array(grads).T  # (points, fitted parameters)
    cov = cal.fit.covariance
    point = np.sqrt(np.einsum("ij,jk,ik->i", g, cov, g))
    mean = g.mean(axis=0)
    return np.append(point, math.sqrt(float(mean @ cov @ mean)))


def run(case: RunCase, progress: Progress | None = None) -> RunRecord:
    """Calibrate on y2, run the acoustic chain, predict with ultrasound, compare with y1."""
    sweeps_total = sum(
        len(v)
        for v in (
            case.sweep.frequencies,
            case.sweep.deck_angles_deg,
            case.sweep.solids_rates,
            case.sweep.powers,
        )
    )
    total = 5 + sweeps_total
    done = 0

    def step(name: str) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(name, done, total)

    screen_, stream = build_screen(case)
    a = case.amplitude
    x = np.linspace(a.x[0], a.x[1], a.points)
    data = study_curve_data("without_ultrasound", x, a.unit)
    cfg = case.calibration
    rates = None
    if cfg.dem_rates is not None:
        table = read_passage_rates(cfg.dem_rates, cfg.dem_amplitude, cfg.dem_depth)
        rates = fit_passage_rates(screen_, table)
    cal = fit_efficiency_curve(screen_, data, rates=rates)
    step("calibrated on Fig. 7 y2")
    chain = acoustic_chain(case, screen_, stream, case.ultrasound.power)
    step("acoustic chain")
    coeffs = cal.coefficients
    with_us = 100.0 * efficiency_curve(screen_, data.amplitude, coeffs, chain.state)
    without = cal.fitted
    step("predicted with ultrasound")
    se = _gain_se(screen_, data.amplitude, cal, chain.state)
    step("uncertainty of the gain")
    y1 = STUDY_FIG7["with_ultrasound"](x)
    y2 = data.efficiency
    xr = case.sweep.reference_x
    ref = tuple(
        operating_point(screen_, xr * a.unit, coeffs, s)
        for s in (AcousticState.silent(), chain.state)
    )
    wto = case.screen.water_to_oversize
    products = tuple(screen(stream, p.partition, wto) for p in ref)
    step("reference point")
    sweeps = []
    for name, values in (
        ("frequency", case.sweep.frequencies),
        ("deck_angle", [math.radians(v) for v in case.sweep.deck_angles_deg]),
        ("solids_rate", case.sweep.solids_rates),
        ("power", case.sweep.powers),
    ):
        if not values:
            continue
        e0, e1 = [], []
        for v in values:
            if name == "power":
                scr, state = screen_, acoustic_chain(case, screen_, stream, v).state
            else:
                scr, strm = build_screen(case, **{name: v})
                state = with_dose(chain, pulp_flow(strm, scr))
            amp = xr * a.unit
            e0.append(100.0 * operating_point(scr, amp, coeffs, AcousticState.silent()).efficiency)
            e1.append(100.0 * operating_point(scr, amp, coeffs, state).efficiency)
            step(f"sweep {name}")
        sweeps.append(Sweep(name, np.asarray(values, float), np.array(e0), np.array(e1)))
    gain = with_us - without
    return RunRecord(
        case=case,
        screen=screen_,
        feed=stream,
        calibration=cal,
        acoustics=chain,
        x=x,
        amplitude=data.amplitude,
        without=without,
        with_ultrasound=with_us,
        gain_se=se[:-1],
        study_without=y2,
        study_with=y1,
        prediction_r2=r2_score(y1, with_us),
        prediction_max_deviation=float(np.max(np.abs(with_us - y1))),
        mean_gain=float(gain.mean()),
        mean_gain_se=float(se[-1]),
        study_mean_gain=float((y1 - y2).mean()),
        reference_x=xr,
        reference=ref,
        products=products,
        sweeps=tuple(sweeps),
    )
