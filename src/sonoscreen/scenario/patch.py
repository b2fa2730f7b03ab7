"""What a periodic patch run measures (``sonoscreen screen`` of a case with ``[patch]``).

The patch (``scenario.patch_build``) keeps a steady bed; its purpose is the passage rate per
size class the continuum models take (``screening.calibrate.PassageRates``):

- **passage rate** of class i over the steady window (from ``measure.average_from`` to the
  end), λ_i = n_i / (N̄_i T) [1/s]: n_i the class's particles the ``undersize`` sink took in
  the window (the ledger's exact steps), N̄_i the mean number of them over the panel at the
  meter's samples (``ScreenMeter.series``), T the window. Its standard error is the larger of
  the Poisson error √n_i/(N̄_i T) (1/(N̄_i T) when n_i = 0) and the batch-means error of the
  rates in ``BLOCKS`` consecutive blocks of samples (std/√B), which sees slow drifts and
  correlations the Poisson error misses;
- the **bed**: solids per area [kg/m²], the depth H₉₅ [m] below which 95 % of the particles'
  volume lies (time-averaged height profile, the meter's height bins), class fractions vs
  height (stratification), the coordination number Z, and the **transport speed** down the
  slope relative to the deck, per class and mass-weighted in all [m/s];
- the ledger per class: the bed fed at the start, fed again (refeed), passed, escaped, in the
  system and waiting to be fed again; fed = passed + escaped + in the system, exactly;
- the oversize grains that passed (diameter above the aperture, taken by the undersize sink
  over the whole run: ``scenario.screen.oversize_passed``) and the agitation's largest kick
  against the contacts (``kick``, ``scenario.screen_build.kick_resolution``);
- the run's speed: particle-steps per second and simulated seconds per wall hour;
- with ``[flocs]`` (``flocs``, ``scenario.patch_flocs``): the bound fraction X(t) of the fines
  at the meter's samples, the first-order break-up rate k_b with its error, the continuum's
  k = p/E_b at the patch's dose rate, and the passage rates of the free (ore) spheres alone.

``passage_table`` gives the rates as the CSV rows ``screening.calibrate.read_passage_rates``
reads, with the deck amplitude and H₉₅ as its header comments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sonoscreen.records import Record

#: Blocks of samples for the batch-means error of the passage rates.
BLOCKS = 8


@dataclass(frozen=True, eq=False)
class PatchRun(Record):
    """A periodic patch run's passage rates and bed (SI; see the module docstring)."""

    step: int
    time: float  #: simulated [s]
    time_step: float  #: [s]
    area: float  #: [m²]
    position: float  #: where on the whole deck the patch stands [m]
    amplitude: float  #: the deck's vibration amplitude [m]
    class_diameters: list  #: mean diameter per class of the bed [m]
    ledger: dict  #: per class (and "all")
    passage: dict  #: rates, errors, counts and the window
    bed: dict  #: load, depth, transport speed, Z
    stratification: dict
    speed: dict
    oversize_passed: dict  #: grains larger than the aperture the undersize sink took
    kick: dict | None  #: ``screen_build.kick_resolution`` (None: no agitation)
    flocs: dict | None = None  #: ``scenario.patch_flocs.floc_kinetics`` (None: no flocs)

    def summary(self) -> dict[str, Any]:
        """What ``sonoscreen screen --json`` prints for a patch besides the inputs."""
        d = self.to_dict()
        keep = ("step", "time", "time_step", "area", "position", "class_diameters", "ledger",
                "passage", "bed", "oversize_passed", "kick", "speed", "flocs")  # fmt: skip
        return {k: d[k] for k in keep}

    def floc_table(self) -> str:
        """X(t) of the fines as CSV (``scenario.patch_flocs.floc_table``); flocs only."""
        from sonoscreen.scenario.patch_flocs import floc_table

        return floc_table(self.flocs)

    def passage_table(self) -> str:
        """The passage rates as CSV (``screening.calibrate.RATE_COLUMNS``), classes coarse to
        fine, with comment lines for ``read_passage_rates``'s amplitude and depth."""
        from sonoscreen.screening.calibrate import RATE_COLUMNS

        p = self.passage
        lines = [
            "# sonoscreen periodic patch: passage rate per size class over the steady window "
            f"{p['window'][0]:.6g}-{p['window'][1]:.6g} s",
            f"# amplitude [m] = {self.amplitude:.9g}",
            f"# bed depth H95 [m] = {self.bed['depth_95']:.9g}",
            ",".join(RATE_COLUMNS),
        ]
        order = np.argsort([-d if d else 0.0 for d in self.class_diameters])
        for k in order:
            if self.class_diameters[k] is None:
                continue
            lines.append(f"{self.class_diameters[k]:.9g},{p['rate'][k]:.9g},{p['se'][k]:.9g}")
        return "\n".join(lines) + "\n"


def _fsum(a) -> float:
    return math.fsum(np.asarray(a, float))


def _ledger(ctx, n_classes: int, n_feeds: int) -> dict:
    led = ctx.ledger
    led.check(ctx.ids, ctx.mass, ctx.size_class)
    live = led.removed_step < 0
    waiting = np.isin(led.id, led.pending["id"])
    rows = {}
    for k in [*range(n_classes), "all"]:
        sel = np.ones(led.id.size, bool) if k == "all" else led.size_class == k
        parts = {
            "fed": sel,
            "bed": sel & (led.source < n_feeds),
            "refed": sel & (led.source >= n_feeds),
            "undersize": sel & (led.sink == 0),
            "escaped": sel & (led.sink == 1),
            "in_system": sel & live,
            "pending": sel & waiting,
        }
        rows[str(k)] = {f"{name}_{q}": (int(m.sum()) if q == "number" else _fsum(led.mass[m]))
                        for name, m in parts.items() for q in ("number", "mass")}  # fmt: skip
    return rows


def passage_rates(ctx, meter, nc: int, window_start: int, series=None, rows=None) -> dict:
    """λ_i, their errors and the counts behind them (module docstring); ``series`` (samples,
    classes) counts over the panel (default the meter's) and ``rows`` a mask of the ledger's
    rows that count as passed (default all): the rate of a subset of the spheres."""
    led, dt = ctx.ledger, ctx.dt
    steps = meter.series_step
    keep = steps >= window_start
    series = meter.series if series is None else series
    steps, series = steps[keep], series[keep].astype(float)
    s0, s1 = (int(steps[0]), ctx.step) if steps.size else (ctx.step, ctx.step)
    span = (s1 - s0) * dt
    sel = (led.sink == 0) if rows is None else (led.sink == 0) & rows
    passed = sel & (led.removed_step > s0) & (led.removed_step <= s1)
    n = np.bincount(led.size_class[passed], minlength=nc)[:nc]
    mean = series.mean(axis=0) if steps.size else np.zeros(nc)
    exposure = mean * span
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.where(exposure > 0, n / exposure, np.nan)
        poisson = np.where(exposure > 0, np.sqrt(np.maximum(n, 1)) / exposure, np.nan)
    blocks = np.full(nc, np.nan)
    if steps.size >= 2 * BLOCKS:
        edges = np.linspace(0, steps.size, BLOCKS + 1).astype(int)
        bounds = [int(steps[e]) for e in edges[:-1]] + [s1]
        per = []
        for b in range(BLOCKS):
            a, z = bounds[b], bounds[b + 1]
            m = series[edges[b] : edges[b + 1]].mean(axis=0)
            got = sel & (led.removed_step > a) & (led.removed_step <= z)
            nb = np.bincount(led.size_class[got], minlength=nc)[:nc]
            with np.errstate(divide="ignore", invalid="ignore"):
                per.append(np.where(m > 0, nb / (m * (z - a) * dt), np.nan))
        blocks = np.std(np.array(per), axis=0, ddof=1) / math.sqrt(BLOCKS)
    se = np.fmax(poisson, blocks)
    return {
        "rate": rate,
        "se": se,
        "se_poisson": poisson,
        "se_blocks": blocks,
        "passed_in_window": n,
        "mean_on_deck": mean,
        "window": (s0 * dt, s1 * dt),
        "samples": int(steps.size),
    }


def _bed(setup, meter, ctx, nc: int) -> dict:
    """Load, H₉₅, transport speed and Z of the bed over the samples."""
    led = ctx.ledger
    s = max(meter.samples, 1)
    mass = np.array([_fsum(led.mass[led.size_class == k]) / max((led.size_class == k).sum(), 1)
                     for k in range(nc)])  # fmt: skip
    d3 = meter.diameter[led.id] ** 3
    vol = np.array([math.pi / 6 * d3[led.size_class == k].mean()
                    if np.any(led.size_class == k) else 0.0 for k in range(nc)])  # fmt: skip
    counts = meter.bed.sum(axis=0) / s  # (heights, classes)
    volume = counts @ vol
    cum = np.cumsum(volume)
    depth = math.nan
    if cum.size and cum[-1] > 0:
        i = int(np.searchsorted(cum, 0.95 * cum[-1]))
        below = cum[i - 1] if i > 0 else 0.0
        depth = meter.height_bin * (i + (0.95 * cum[-1] - below) / volume[i])
    n_on = meter.series.sum(axis=0).astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.where(n_on > 0, meter.drift / n_on, np.nan)
        weights = n_on * mass
        total = float(np.nansum(meter.drift * mass) / weights.sum()) if weights.sum() else None
    count = meter.bed.sum(axis=(1, 2))
    z = float(meter.contacts.sum() / count.sum()) if count.sum() else None
    from sonoscreen.scenario.screen import force_pdf_by_section

    pdf = force_pdf_by_section(meter)
    return {
        "force_pdf": {k: v[0] if k != "edges" else v for k, v in pdf.items()},
        "load": float((counts.sum(axis=0) * mass).sum() / setup.area),
        "particles_on_deck": float(counts.sum()),
        "depth_95": depth,
        "transport_speed_by_class": speed,
        "transport_speed": total,
        "coordination_number": z,
    }


def measure_patch(case, setup, ctx, meter, wall, setup_seconds, first_step) -> PatchRun:
    """The record of a finished (or stopped) patch run."""
    from sonoscreen.scenario.patch_flocs import floc_kinetics
    from sonoscreen.scenario.screen import (
        class_diameters,
        measure_speed,
        oversize_passed,
        stratification,
    )

    nc = len(case.feed.classes)
    n_feeds = len(setup.system.population.feeds)
    diam = class_diameters(meter, ctx.ledger, nc)
    # one section: the whole patch
    strat = {k: v if k == "height_edges" else v[0] for k, v in stratification(meter).items()}
    window = math.ceil(case.measure.average_from / ctx.dt)
    speed = measure_speed(ctx, meter, wall, setup_seconds, first_step)
    rate = speed["particle_steps_per_second"]
    speed["simulated_seconds_per_wall_hour"] = (
        3600.0 * ctx.dt * rate / max(ctx.n, 1) if rate else None
    )
    return PatchRun(
        step=ctx.step,
        time=ctx.time,
        time_step=ctx.dt,
        area=setup.area,
        position=setup.position,
        amplitude=case.vibration.amplitude,
        class_diameters=diam,
        ledger=_ledger(ctx, nc, n_feeds),
        passage=passage_rates(ctx, meter, nc, window),
        bed=_bed(setup, meter, ctx, nc),
        stratification=strat,
        speed=speed,
        oversize_passed=oversize_passed(
            meter, ctx.ledger, ctx.ledger.sink == 0, case.deck.aperture, nc
        ),
        kick=setup.kick,
        flocs=None if setup.flocs is None else floc_kinetics(setup, ctx, meter, nc, window),
    )
