"""The screen job (``sonoscreen screen``): a ``ScreenCase`` -> ``ScreenRun``.

Spheres fed onto an inclined, apertured, vibrating deck (``scenario.screen_build``) are run on
the DEM engine to the case's duration; what passed the deck (the ``undersize`` sink below it)
and what was discharged past its end (``oversize``) make the products. The record holds:

- the ledger per size class, by number and mass: fed = undersize + oversize + escaped + in
  the system (by the identity of the particles, ``dem.population.Ledger.check``); of those in
  the system, ``through`` went through the deck and are still falling to the sink;
- the fraction of each class fed that passed (number and mass);
- the feed's target mass and number per class by the end of the run beside what it fed
  (``feed``, ``scenario.screen_products.feed_account``): a class short beyond the random draw's
  scatter raises a ``FeedShortfallWarning`` (a crowded feed region favours the fines);
- the products as ``screening.streams.Stream`` (``scenario.screen_products``: mean mass flows
  over the simulated time [kg/s], the water of a wet screen split as its input says, Fe by class
  from each particle's density through ``materials.OreMix``, None where unknown), the study's
  efficiency η = undersize-sized mass in the undersize / undersize-sized mass fed (particle by
  particle: diameter < aperture) and ``efficiency_through``, the same counting also what is
  wholly through the deck but still falling to the sink (in a pulp a fine grain needs tens of ms
  to reach it), the partition curve of the particles that left (fraction of each class to the
  oversize) and its d50, Ep (``screening.performance.tromp_from_partition``);
- the bed along the deck (``dem.screen_reporters.ScreenMeter``): mean particle count per
  section vs distance (the study's Fig. 5), class fractions vs height per section
  (stratification), the coordination number Z per section; passages per class vs time and vs
  distance along the deck;
- the oversize grains that passed (``oversize_passed``: diameter above the aperture, in the
  undersize or through the deck): soft contacts can let a fast grain squeeze through an
  aperture it cannot pass, as the agitation's strongest kicks do (``kick``, from
  ``screen_build.kick_resolution``: the largest kick's Hertz overlap against the tolerance);
- the run's speed (particle-steps per second of wall time, compilation excluded).

Pure apart from the run's files in ``out`` (ParaView frames, ``ledger.csv``, checkpoints and
the meter's state); ``progress(step, total)`` is called as the run advances.
"""

from __future__ import annotations

import contextlib
import math
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sonoscreen.config.screen import ScreenCase
from sonoscreen.errors import InputError
from sonoscreen.records import Record
from sonoscreen.scenario.screen_build import SINKS, ScreenSetup, build
from sonoscreen.scenario.screen_products import feed_account, streams, warn_shortfall

Progress = Callable[[int, int], None]


@dataclass(frozen=True, eq=False)
class ScreenRun(Record):
    """A screen run's products and measurements (SI; see the module docstring)."""

    step: int
    time: float  #: simulated [s]
    time_step: float  #: [s]
    class_diameters: list  #: mean diameter fed per class [m]
    ledger: dict  #: per class (and "all"): numbers and masses [kg]
    #: the feed's target per class beside what it fed (``screen_products.feed_account``)
    feed: dict
    fraction_passed: list  #: per class, undersize / fed by number [-]
    fraction_passed_mass: list  #: per class, by mass [-]
    efficiency: float | None  #: η [-] (None without undersize-sized particles fed)
    #: η counting also what is through the deck but still falling to the undersize sink [-]
    efficiency_through: float | None
    undersize: Any  #: ``Stream`` or None
    oversize: Any
    fe_from_density: bool  #: every particle's density gave its Fe grade (``ore_of``)
    #: "undersize", "oversize": Fe grade per class, coarse to fine [-] (None: none of the class
    #: in that product, or a density outside the ore's range: unknown); None: classes overlap
    fe_by_class: dict | None
    partition: Any  #: ``TrompCurve`` or None
    sections: dict
    stratification: dict
    passage: dict
    speed: dict
    #: grains larger than the aperture found below the deck (``oversize_passed``)
    oversize_passed: dict
    kick: dict | None  #: ``screen_build.kick_resolution`` (None: no agitation)

    def to_dict(self) -> dict[str, Any]:
        """As ``Record``'s, with the products' unknown grades as None (``fe_by_class``): their
        ``fe`` per class, and their ``head_grade`` where a class with solids has none."""
        d = super().to_dict()
        for name in ("undersize", "oversize"):
            if d[name] is not None and self.fe_by_class is not None:
                fe = self.fe_by_class[name]
                d[name]["fe"] = fe
                solids = d[name]["solids"]
                if any(g is None and m > 0 for g, m in zip(fe, solids, strict=True)):
                    d[name]["head_grade"] = None
        return d

    def summary(self) -> dict[str, Any]:
        """What ``sonoscreen screen --json`` prints besides the inputs."""
        d = self.to_dict()
        keep = ("step", "time", "time_step", "class_diameters", "ledger", "feed", "fraction_passed",
                "fraction_passed_mass", "efficiency", "efficiency_through", "oversize_passed",
                "kick", "speed")  # fmt: skip
        out = {k: d[k] for k in keep}
        p = d["partition"]
        out["d50"] = p["d50"] if p else None
        out["ep"] = p["ep"] if p else None
        out["partition"] = {k: p[k] for k in ("sizes", "partition")} if p else None
        return out


class _Progress:
    needs = "state"

    def __init__(self, callback: Progress, interval: int, total: int):
        self.callback, self.interval, self.total = callback, interval, total

    def start(self, snapshot) -> None:
        self.callback(int(snapshot.step), self.total)

    def report(self, snapshot) -> None:
        self.callback(int(snapshot.step), self.total)

    def finish(self, snapshot) -> None:
        if snapshot is not None:
            self.callback(int(snapshot.step), self.total)


def _steps(every: float, dt: float, interval: int) -> int:
    """A time [s] as whole population events [steps]."""
    return interval * max(1, round(every / (dt * interval)))


def run(
    case: ScreenCase,
    progress: Progress | None = None,
    resume: bool = False,
    out: str | Path | None = None,
    guard: Callable | None = None,
    threads: int | None = None,
    setup: ScreenSetup | None = None,
) -> ScreenRun:
    """Run ``case`` (from the newest checkpoint in ``out`` with ``resume``); a ``PatchRun``
    (``scenario.patch``) for a case with ``[patch]``.

    ``guard(context)`` is a context manager around the run (the CLI's Ctrl-C handler);
    ``setup`` a ``build(case)`` already made. Raises the engine's ``RunInterrupted`` (a
    checkpoint written) or ``SimulationError``.
    """
    from sonoscreen.dem.checkpoint import read_checkpoint
    from sonoscreen.dem.engine import Context
    from sonoscreen.dem.reporters import (
        CheckpointReporter,
        CountReporter,
        VTKReporter,
        latest_checkpoint,
    )
    from sonoscreen.dem.screen_reporters import ScreenMeter

    t0 = time.perf_counter()
    if setup is None:
        setup = build_case(case)
    system, integrator, dt = setup.system, setup.integrator, setup.dt
    interval = case.event_interval
    ck_every = _steps(case.output.checkpoint_every, dt, interval)
    with contextlib.ExitStack() as stack:
        if out is None:
            if resume:
                raise InputError("resume", "a run without an output folder cannot resume")
            folder = Path(stack.enter_context(tempfile.TemporaryDirectory()))
        else:
            folder = Path(out)
        ck_dir = folder / "checkpoints"
        if resume:
            ck = latest_checkpoint(ck_dir)
            if ck is None:
                raise InputError("--resume", f"no checkpoint in {ck_dir}")
            ctx = Context.from_checkpoint(system, integrator, read_checkpoint(ck), threads,
                                          source=f"checkpoint {ck}")  # fmt: skip
        else:
            if latest_checkpoint(ck_dir) is not None:
                raise InputError(
                    "--out", f"{folder} holds a run: continue it with --resume or choose another"
                )
            ctx = Context(system, integrator, threads or case.threads)
        setup_seconds = time.perf_counter() - t0
        m = case.measure
        meter = (getattr(setup, "meter", None) or ScreenMeter)(  # a patch's flocs: FlocMeter
            setup.deck, len(case.feed.classes), interval,
            _steps(m.bed_every, dt, interval), math.ceil(m.average_from / dt),
            setup.deck.length if case.patch else m.section_length,
            m.height_bin or 2 * system.largest_radius(),
            folder=None if out is None else ck_dir, checkpoint_interval=ck_every,
        )  # fmt: skip
        reporters: list = [meter]
        if out is not None:
            o = case.output
            reporters += [
                CountReporter(folder / "ledger.csv", _steps(o.counts_every, dt, interval)),
                VTKReporter(folder / "vtk", _steps(o.vtk_every, dt, interval)),
                CheckpointReporter(ck_dir, ck_every),
            ]
        if progress is not None:
            every = _steps(case.output.progress_every, dt, interval)
            reporters.append(_Progress(progress, every, setup.steps))
        first = ctx.step
        remaining = setup.steps - first
        t1 = time.perf_counter()
        with guard(ctx) if guard is not None else contextlib.nullcontext():
            ctx.run(max(remaining, 0), reporters)
        wall = time.perf_counter() - t1
    if case.patch is not None:
        from sonoscreen.scenario.patch import measure_patch

        return measure_patch(case, setup, ctx, meter, wall, setup_seconds, first)
    return measure(case, setup, ctx, meter, wall, setup_seconds, first)


def build_case(case: ScreenCase):
    """``build`` for a whole deck, ``scenario.patch_build.build_patch`` for a ``[patch]``."""
    if case.patch is None:
        return build(case)
    from sonoscreen.scenario.patch_build import build_patch

    return build_patch(case)


def _fsum(a) -> float:
    return math.fsum(np.asarray(a, float))


def _ledger(ctx, meter, n_classes: int) -> dict:
    """Per class and in all: fed, undersize, oversize, escaped, in the system and, of those,
    through the deck; numbers and masses [kg]."""
    led = ctx.ledger
    led.check(ctx.ids, ctx.mass, ctx.size_class)
    live = led.removed_step < 0
    through = _through(led, meter)
    rows = {}
    for k in [*range(n_classes), "all"]:
        sel = np.ones(led.id.size, bool) if k == "all" else led.size_class == k
        parts = {"fed": sel}
        for s, name in enumerate(SINKS):
            parts[name] = sel & (led.sink == s)
        parts["in_system"] = sel & live
        parts["through"] = sel & live & through
        row = {}
        for name, mask in parts.items():
            row[f"{name}_number"] = int(mask.sum())
            row[f"{name}_mass"] = _fsum(led.mass[mask])
        rows[str(k)] = row
    return rows


def _through(led, meter) -> np.ndarray:
    """Per ledger row: the particle went wholly through the deck (the meter saw it there)."""
    through = np.zeros(led.id.size, bool)
    seen = led.id < meter.pass_step.size
    through[seen] = meter.pass_step[led.id[seen]] >= 0
    return through


def measure(case, setup, ctx, meter, wall, setup_seconds, first_step) -> ScreenRun:
    """The record of a finished (or stopped) run."""
    from sonoscreen.screening.performance import tromp_from_partition

    nc = len(case.feed.classes)
    led = ctx.ledger
    ledger = _ledger(ctx, meter, nc)
    dia = meter.diameter[led.id]
    diam = class_diameters(meter, led, nc)
    frac = [ledger[str(k)]["undersize_number"] / max(ledger[str(k)]["fed_number"], 1)
            for k in range(nc)]  # fmt: skip
    frac_m = [ledger[str(k)]["undersize_mass"] / ledger[str(k)]["fed_mass"]
              if ledger[str(k)]["fed_mass"] > 0 else None for k in range(nc)]  # fmt: skip
    fine = dia < case.deck.aperture
    fed_fine = _fsum(led.mass[fine])
    eta = _fsum(led.mass[fine & (led.sink == 0)]) / fed_fine if fed_fine > 0 else None
    falling = _through(led, meter) & (led.removed_step < 0)
    eta_through = (
        _fsum(led.mass[fine & ((led.sink == 0) | falling)]) / fed_fine if fed_fine > 0 else None
    )
    left = [(ledger[str(k)]["undersize_mass"], ledger[str(k)]["oversize_mass"]) for k in range(nc)]
    pts = [(diam[k], o / (u + o)) for k, (u, o) in enumerate(left) if u + o > 0]
    tromp = tromp_from_partition(*map(np.array, zip(*pts, strict=True))) if len(pts) >= 2 else None
    under, over, grades, graded = (
        streams(case, setup.deck, meter, led, ctx.time)
        if ctx.time > 0
        else (None, None, None, False)
    )
    speed = measure_speed(ctx, meter, wall, setup_seconds, first_step)
    feed = feed_account(case, setup, ledger, ctx.time)
    warn_shortfall(case, feed)
    return ScreenRun(
        step=ctx.step,
        time=ctx.time,
        time_step=ctx.dt,
        class_diameters=diam,
        ledger=ledger,
        feed=feed,
        fraction_passed=frac,
        fraction_passed_mass=frac_m,
        efficiency=eta,
        efficiency_through=eta_through,
        undersize=under,
        oversize=over,
        fe_from_density=graded,
        fe_by_class=grades,
        partition=tromp,
        sections=_sections(meter, nc),
        stratification=stratification(meter),
        passage=_passage(case, meter, led, ctx, nc),
        speed=speed,
        oversize_passed=oversize_passed(
            meter, led, (led.sink == 0) | falling, case.deck.aperture, nc
        ),
        kick=setup.kick,
    )


def oversize_passed(meter, led, below, aperture: float, n_classes: int) -> dict:
    """The grains larger than ``aperture`` [m] (the square's side or the slot's width) among
    those ``below`` the deck (a ledger mask): their number and mass [kg], in all and per class,
    and the largest diameter [m] (None: none). A rigid deck lets none through; soft contacts
    can (``screen_build.kick_resolution``)."""
    dia = meter.diameter[led.id]
    big = below & (dia > aperture)
    return {
        "number": int(big.sum()),
        "mass": _fsum(led.mass[big]),
        "number_by_class": [int((big & (led.size_class == k)).sum()) for k in range(n_classes)],
        "largest_diameter": float(dia[big].max()) if big.any() else None,
    }


def class_diameters(meter, led, n_classes: int) -> list:
    """Mean diameter of each class fed [m] (None for a class none was fed of)."""
    dia = meter.diameter[led.id]
    return [float(dia[led.size_class == k].mean()) if np.any(led.size_class == k) else None
            for k in range(n_classes)]  # fmt: skip


def measure_speed(ctx, meter, wall, setup_seconds, first_step) -> dict:
    """The run's speed: particle-steps from the ledger (each particle's steps in the system),
    timed from the end of the run's first block (which compiles the step loop) to its end."""
    led = ctx.ledger
    end = np.where(led.removed_step < 0, ctx.step, led.removed_step)
    psteps = int(np.clip(end - np.maximum(led.fed_step, first_step), 0, None).sum())
    timed = [c for c in meter.clock if c[0] > first_step]
    rate = per_cpu = None
    if len(timed) >= 2 and timed[-1][0] > timed[0][0]:
        (s0, t0, c0), (s1, t1, c1) = timed[0], timed[-1]
        span = int(np.clip(np.minimum(end, s1) - np.maximum(led.fed_step, s0), 0, None).sum())
        rate = span / (t1 - t0) if t1 > t0 else None
        per_cpu = span / (c1 - c0) if c1 > c0 else None
    return {
        "steps_run": ctx.step - first_step,
        "wall_seconds": wall,
        "setup_seconds": setup_seconds,
        "particle_steps": psteps,
        "particle_steps_per_second": rate,
        "particle_steps_per_cpu_second": per_cpu,
        "timed_from_step": timed[0][0] if rate else None,
        "threads": ctx.threads,
    }


def _sections(meter, nc) -> dict:
    """Mean particles per section over the bed samples, per class, and Z per section."""
    s = max(meter.samples, 1)
    per_class = meter.bed.sum(axis=1)  # (sections, classes)
    count = per_class.sum(axis=1)
    z = np.where(count > 0, meter.contacts / np.maximum(count, 1), np.nan)
    edges = meter.section_edges
    return {
        "edges": edges,
        "centres": 0.5 * (edges[1:] + edges[:-1]),
        "samples": meter.samples,
        "count": count / s,
        "count_by_class": (per_class / s).T,
        "coordination_number": z,
        "force_pdf": force_pdf_by_section(meter),
    }


def force_pdf_by_section(meter) -> dict:
    """The normalised contact-force PDF per section, P(f) on the meter's bins [-], and its tail
    exponent β = n/Σ(f − 1) over f > 1 with its error β/√n (``dem.diagnostics.force_pdf``;
    NaN where fewer than 2 forces lie above the mean)."""
    from sonoscreen.dem.screen_reporters import FORCE_BINS, FORCE_MAX

    edges = np.linspace(0.0, FORCE_MAX, FORCE_BINS + 1)
    h = meter.force_hist.astype(float)
    total = h.sum(axis=1, keepdims=True)
    n, excess = meter.force_tail[:, 0], meter.force_tail[:, 1]
    ok = (n >= 2) & (excess > 0)
    beta = np.where(ok, n / np.where(ok, excess, 1.0), np.nan)
    return {
        "edges": edges,
        "density": np.where(total > 0, h / np.maximum(total, 1) / np.diff(edges), np.nan),
        "forces": total[:, 0].astype(np.int64),
        "beta": beta,
        "beta_error": np.where(ok, beta / np.sqrt(np.maximum(n, 1)), np.nan),
    }


def stratification(meter) -> dict:
    """Class fractions (by number) vs height above the deck, per section (None: empty)."""
    bed = meter.bed.astype(float)
    total = bed.sum(axis=2, keepdims=True)
    top = int(np.max(np.nonzero(bed.sum(axis=(0, 2)))[0], initial=-1)) + 1
    frac = np.where(total > 0, bed / np.maximum(total, 1), np.nan)[:, :top]
    return {
        "height_edges": meter.height_bin * np.arange(top + 1),
        "fractions": frac,  # [section][height][class]
        "count": bed.sum(axis=2)[:, :top] / max(meter.samples, 1),
    }


def _passage(case, meter, led, ctx, nc) -> dict:
    """Particles through the deck per class vs time (per ``output.counts_every``) and vs
    distance along the deck (the meter's sections), and the passage rate per class [1/s]."""
    dt = ctx.dt
    ids = led.id[led.id < meter.pass_step.size]
    step = meter.pass_step[ids]
    k = led.size_class[ids]
    u = meter.pass_u[ids]
    went = step >= 0
    width = _steps(case.output.counts_every, dt, case.event_interval) * dt
    t_edges = np.arange(0.0, ctx.time + width, width)
    if t_edges.size < 2:
        t_edges = np.array([0.0, max(ctx.time, dt)])
    by_time = np.array([np.histogram(step[went & (k == c)] * dt, t_edges)[0] for c in range(nc)])
    edges = meter.section_edges
    by_u = np.array([np.histogram(u[went & (k == c)], edges)[0] for c in range(nc)])
    return {
        "time_edges": t_edges,
        "through_by_time": by_time,  # [class][time bin]
        "rate_by_time": by_time / np.diff(t_edges),  # [1/s]
        "distance_edges": edges,
        "through_by_distance": by_u,  # [class][section]
    }
