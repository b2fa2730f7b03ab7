"""The break-up kinetics of the flocs on a periodic patch (``PatchRun.flocs``).

The patch (``scenario.patch_build``) is a parcel of bed travelling down the deck: it starts
with the feed's flocs (X₀ of its fine spheres in flocs), every sphere it loses is fed again as
a free ore sphere (no re-flocculation), and the cavitation dose (``dem.cohesion.Dose``) breaks
the bonds at the rate the whole deck's sound gives at the patch's ``position``. From the meter
(``dem.floc_meter.FlocMeter``, samples every ``measure.bed_every`` from t = 0):

- X(t): the bound fraction of the fine spheres over the panel at each sample;
- k_b [1/s], the first-order break-up rate of X(t) = X(0) exp(−k_b t), by **maximum
  likelihood on counts**: each floc sphere is *intact* until the first sample at which it
  touches no floc sphere (an event); one that leaves the patch while intact is censored there.
  For a constant hazard k_b the likelihood of n events over the intact sphere-time E is
  k_bⁿ exp(−k_b E), so k̂_b = n/E with the Poisson error √n/E (1/E when n = 0)
  (Kalbfleisch & Prentice 2002, §3.6: the exponential model with censoring);
- ``lsq``: the least-squares slope of ln X(t) on t over the samples with X > 0, with its
  ordinary standard error (the samples are correlated, so that error is too small: a cross
  check of the shape, not the estimate);
- the continuum's rate at the same place: the continuum model's law X = X₀ exp(−E_v/E_b)
  (``screening.ultrasound.floc_fraction``) for a parcel absorbing the power density p per
  volume is dX/dt = −(p/E_b) X, so k = p/E_b, with p the Dose's absorbed power averaged over
  the patch's length; and the main job's whole-deck dose E_v = P_a/Q (``continuum_dose``),
  its X₀ exp(−E_v/E_b) and the time E_v/p the patch needs to absorb it; and the dose a parcel
  carried at the water's speed U₀ from the deck's upper edge has absorbed on arriving at the
  patch, ∫₀^position p du/U₀ (``arrival_dose``, its X₀ exp(−D/E_b) ``arrival_fraction``), and
  on leaving the deck (``deck_dose``: P_a/(A U₀) for the tip's section A, the beam's dose,
  which is (W h/A)/(1 − φ) times P_a/Q on a deck whose flow section W h is wider than the
  beam: ``docs/screen.md``, "Flocs on the patch");
- the passage rates of the free (ore) spheres alone (``free_passage``: the floc spheres,
  bound or broken, excluded, as ``scenario.patch.passage_rates``), beside those of all the
  spheres in ``PatchRun.passage``; the floc spheres the undersize sink took, and those of them
  that went through the deck while bound (``passed_bound``: a whole floc, or a piece of one).
"""

from __future__ import annotations

import math

import numpy as np

from sonoscreen.analysis.regression import polynomial_fit

#: The columns of ``floc_table``.
FLOC_COLUMNS = ("time_s", "fines", "bound", "bound_fraction", "intact", "breakups",
                "exposure_s")  # fmt: skip


def _power_at(dose, u) -> np.ndarray:
    """p [W/m³] of the Dose's table at the distances ``u`` [m] down the deck."""
    p = np.asarray(dose.power_density, float)
    return np.interp(u, np.linspace(0.0, dose.length, p.size), p)


def dose_rate(dose, position: float, length: float) -> float:
    """p [W/m³] of ``dose`` (``dem.cohesion.Dose``, its origin at x = −position) averaged over
    u ∈ [position, position + length]; 0 without a dose."""
    if dose is None:
        return 0.0
    p = np.asarray(dose.power_density, float)
    if p.size == 1:
        return float(p[0])
    return float(_power_at(dose, position + np.linspace(0.0, length, 201)).mean())


def continuum_dose(medium) -> float:
    """E_v = P_a/Q [J/m³], the main job's dose of the pulp flow Q = Q_w/(1 − φ) (``dem.wet``),
    of ``medium`` (``dem.wet.WetMedium``); 0 without its sound or its flow."""
    if medium is None or medium.acoustics is None:
        return 0.0
    q = medium.water_rate / (1.0 - medium.solids_volume_fraction)
    return medium.acoustics.acoustic_power / q if q > 0.0 else 0.0


def arrival_dose(dose, position: float, speed: float) -> float:
    """D [J/m³] a parcel carried from the deck's upper edge to ``position`` [m] at ``speed``
    [m/s] has absorbed, ∫₀^position p(u) du / speed (trapezoids on the Dose's table refined
    201-fold); 0 without a dose or a speed."""
    if dose is None or not speed > 0.0:
        return 0.0
    p = np.asarray(dose.power_density, float)
    if p.size == 1:
        return float(p[0]) * position / speed
    u = np.linspace(0.0, position, 201 * p.size)
    v = _power_at(dose, u)
    return float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(u))) / speed


def _lsq(t, bound, fines) -> dict:
    keep = (bound > 0) & (fines > 0)
    if keep.sum() < 3:
        return {"rate": None, "se": None, "samples": int(keep.sum())}
    fit = polynomial_fit(t[keep], np.log(bound[keep] / fines[keep]), 1)
    return {"rate": -float(fit.coefficients[0]), "se": float(fit.standard_errors[0]),
            "samples": int(keep.sum())}  # fmt: skip


def floc_kinetics(setup, ctx, meter, nc: int, window_start: int) -> dict:
    """``PatchRun.flocs`` (module docstring) of a finished patch run with flocs."""
    from sonoscreen.scenario.patch import passage_rates

    fl = setup.flocs
    rule = fl.template.floc
    t = meter.floc_step * ctx.dt
    fines, bound = meter.floc_fines.astype(float), meter.floc_bound.astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(fines > 0, bound / fines, np.nan)
    n, exposure = int(meter.floc_events.sum()), float(meter.floc_exposure.sum())
    k = n / exposure if exposure > 0 else None
    se = math.sqrt(max(n, 1)) / exposure if exposure > 0 else None
    led = ctx.ledger
    floc_rows = meter.material[led.id] == rule.material
    dose = setup.system.dose
    p = dose_rate(dose, setup.position, setup.deck.length)
    eb = dose.breakup_energy if dose is not None else fl.breakup_energy
    e_v = continuum_dose(fl.medium)
    speed = fl.medium.velocity if fl.medium is not None else 0.0
    d_arrive = arrival_dose(dose, setup.position, speed)
    d_deck = arrival_dose(dose, dose.length, speed) if dose is not None else 0.0
    free = passage_rates(ctx, meter, nc, window_start, meter.free_series,
                         meter.material[led.id] == meter.ore_material)  # fmt: skip
    return {
        "fraction_fed": rule.fraction,
        "below": rule.below,
        "spheres": rule.spheres,
        "time": t,
        "fines": meter.floc_fines,
        "bound": meter.floc_bound,
        "bound_fraction": x,
        "intact": meter.floc_intact,
        "breakups": meter.floc_events,
        "censored": meter.floc_censored,
        "exposure": meter.floc_exposure,
        "breakup_rate": k,
        "breakup_rate_se": se,
        "breakup_events": n,
        "intact_exposure": exposure,
        "lsq": _lsq(t, bound, fines),
        "floc_spheres_fed": int(floc_rows.sum()),
        "floc_spheres_passed": int((floc_rows & (led.sink == 0)).sum()),
        "floc_spheres_escaped": int((floc_rows & (led.sink == 1)).sum()),
        "passed_bound": int(meter.passed_bound[0]),
        "breakup_energy": eb,
        "dose_rate": p,
        "continuum_rate": p / eb,
        "continuum_dose": e_v,
        "continuum_fraction": rule.fraction * math.exp(-e_v / eb),
        "time_for_continuum_dose": e_v / p if p > 0 else None,
        "water_speed": speed,
        "arrival_dose": d_arrive,
        "arrival_fraction": rule.fraction * math.exp(-d_arrive / eb),
        "deck_dose": d_deck,
        "free_passage": free,
    }


def floc_table(flocs: dict) -> str:
    """X(t) and the counts behind it as CSV (``FLOC_COLUMNS``), with k_b as comments."""
    k, se = flocs["breakup_rate"], flocs["breakup_rate_se"]
    lines = [
        "# sonoscreen periodic patch: bound fraction of the fine spheres vs time",
        f"# breakup rate k_b [1/s] = {k if k is not None else float('nan'):.9g} +- "
        f"{se if se is not None else float('nan'):.9g} (maximum likelihood on counts)",
        f"# continuum rate p/E_b [1/s] = {flocs['continuum_rate']:.9g}",
        ",".join(FLOC_COLUMNS),
    ]
    for row in zip(flocs["time"], flocs["fines"], flocs["bound"], flocs["bound_fraction"],
                   flocs["intact"], flocs["breakups"], flocs["exposure"], strict=True):  # fmt: skip
        lines.append(",".join(f"{v:.9g}" for v in row))
    return "\n".join(lines) + "\n"
