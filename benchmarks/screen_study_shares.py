"""The study's wet screen case with and without ultrasound, each switch's share (prints JSON).

Runs ``examples/screen_study_ultrasound.toml`` (``sonoscreen screen``, one process, one run at
a time) in four ways for each seed: ultrasound off (``[ultrasound] enabled = false``, the
case of ``examples/screen_study_no_ultrasound.toml``), agitation only (``viscosity =
false``), viscosity only (``agitation = false``) and both on. Seed s sets the case's
``seed`` (the feed's draws) and ``ultrasound.seed`` (the collapse impulses); the four runs of
one seed share the feed's random streams, its first particle and so its time step (their
feeds part only where the particles already in the region differ), so the gains are paired
differences.

Per run: η (the study's efficiency: undersize-sized mass that passed / fed), the fraction
passed per class, the ledger's totals and the wall time; and the oversize grains that went
through the apertures (``oversize_through_apertures``: the soft contacts' limit). Per
configuration: the mean of η over the seeds, its sample standard deviation and range. Per
switch: the gain over ultrasound off, mean ± standard error of the paired differences, and its
share of the gain with both on (gain_switch / gain_both; with the interaction
gain_both − gain_agitation − gain_viscosity).

Figures (PNG, matplotlib Agg) into ``--figures`` (default ``docs/figures``):
``screen_study_stratification.png`` (class fractions vs height above the deck in each
section, ultrasound off and on, pooled over the seeds), ``screen_study_sections.png``
(particles per section vs distance along the deck in cm, the study's Fig. 5, mean over the
seeds with their spread) and ``screen_study_efficiency.png`` (η per configuration, each seed
and the mean ± standard deviation, with each switch's gain; with the floc study's record
``--flocs``, of ``screen_study_flocs.py``, a third panel: its paired gains, the break-up's
among them, ± the replica-based SE). ``--redraw`` draws only that figure, from ``--record``
and ``--flocs``, without running anything. The JSON is also written to
``--record`` (default ``docs/figures/screen_study_shares.json``; the docs quote it and
``tests/unit/test_screen_study_examples.py`` checks that they do).

The sound field along the deck (``dem.sonication.bed_acoustics``: six Keller–Miksis runs,
about 20 s) is the same for every seed and switch; it is computed once per process and reused
(the function is deterministic in its arguments). Set ``NUMBA_NUM_THREADS=1`` on a shared
machine; stdout holds the JSON only, progress goes to stderr.

    NUMBA_NUM_THREADS=1 python benchmarks/screen_study_shares.py --seeds 0 1 2
    python benchmarks/screen_study_shares.py --redraw
"""

from __future__ import annotations

import argparse
import copy
import datetime
import json
import os
import pickle
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "screen_study_ultrasound.toml"
#: The four ways of running the case: name -> the [ultrasound] keys set.
CONFIGS = {
    "off": {"enabled": False},
    "agitation": {"enabled": True, "agitation": True, "viscosity": False},
    "viscosity": {"enabled": True, "agitation": False, "viscosity": True},
    "both": {"enabled": True, "agitation": True, "viscosity": True},
}


def _cache_sound_field() -> None:
    """Compute ``bed_acoustics`` once per set of arguments (it is deterministic)."""
    import sonoscreen.dem.wet as wet

    original = wet.bed_acoustics
    memo: dict[str, object] = {}

    def cached(**kw):
        key = repr(
            sorted((k, np.asarray(v).tolist() if v is not None else None) for k, v in kw.items())
        )
        if key not in memo:
            memo[key] = original(**kw)
        return memo[key]

    wet.bed_acoustics = cached


def case_of(raw: dict, config: str, seed: int, duration: str | None, bubble_number_density=None):
    """The validated case of ``config`` for ``seed`` (``duration`` and the agitation's
    ``bubble_number_density`` override the file's)."""
    from sonoscreen.config.base import validate_config
    from sonoscreen.config.screen import ScreenCase

    d = copy.deepcopy(raw)
    d["seed"] = seed
    if duration is not None:
        d["duration"] = duration
    us = d.setdefault("ultrasound", {})
    us.update(CONFIGS[config])
    us["seed"] = seed
    if bubble_number_density is not None:
        us["bubble_number_density"] = bubble_number_density
    return validate_config(ScreenCase, d, source=f"{CASE.name} ({config}, seed {seed})")


def one_run(case) -> dict:
    """Run ``case``; the numbers this script reports and the record's profiles."""
    from sonoscreen.scenario.screen import run

    t0 = time.perf_counter()
    r = run(case)
    wall = time.perf_counter() - t0
    led = r.ledger["all"]
    nc = len(r.class_diameters)
    fine = [k for k, c in enumerate(case.feed.classes) if c.upper <= case.deck.aperture]
    row = [r.ledger[str(k)] for k in range(nc)]
    through = sum(row[k]["undersize_mass"] + row[k]["through_mass"] for k in fine)
    panel = np.asarray(r.passage["through_by_distance"]).sum(axis=1)
    return {
        "efficiency": r.efficiency,
        "efficiency_through": through / sum(row[k]["fed_mass"] for k in fine),
        "passed_panel_per_class": panel.tolist(),
        "leaked_per_class": [
            row[k]["undersize_number"] - (int(panel[k]) - row[k]["through_number"])
            for k in range(nc)
        ],
        "fraction_passed": list(r.fraction_passed),
        "fraction_passed_mass": list(r.fraction_passed_mass),
        "fed": led["fed_number"],
        "undersize": led["undersize_number"],
        "oversize": led["oversize_number"],
        "escaped": led["escaped_number"],
        "on_deck": led["in_system_number"],
        "through": led["through_number"],
        "fed_per_class": [r.ledger[str(k)]["fed_number"] for k in range(len(r.class_diameters))],
        "undersize_per_class": [
            r.ledger[str(k)]["undersize_number"] for k in range(len(r.class_diameters))
        ],
        "wall_seconds": wall,
        "steps": r.step,
        "time": r.time,
        "time_step": r.time_step,
        "particle_steps_per_second": r.speed["particle_steps_per_second"],
        "_record": r,
    }


def _stats(values: list[float]) -> dict:
    n = len(values)
    sd = statistics.stdev(values) if n > 1 else None
    return {
        "mean": statistics.fmean(values),
        "sd": sd,
        "se": sd / n**0.5 if sd else None,
        "min": min(values),
        "max": max(values),
        "n": n,
    }


def gains(runs: dict[str, list[dict]], key: str = "efficiency") -> dict | None:
    """Each switch's gain in η (``key``) over ultrasound off (paired by seed) and its share
    (None without the off runs; the shares need all four)."""
    eta = {c: [r[key] for r in runs[c]] for c in runs}
    if "off" not in eta:
        return None
    out = {}
    for c in ("agitation", "viscosity", "both"):
        if c in eta:
            out[c] = _stats([a - b for a, b in zip(eta[c], eta["off"], strict=True)])
    if set(eta) != set(CONFIGS):
        return out
    both = out["both"]["mean"]
    inter = [
        b - a - v + o
        for a, v, b, o in zip(
            eta["agitation"], eta["viscosity"], eta["both"], eta["off"], strict=True
        )
    ]
    out["interaction"] = _stats(inter)
    for c in ("agitation", "viscosity", "interaction"):
        out[c]["share_of_both"] = out[c]["mean"] / both if both != 0 else None
    return out


def _pooled_stratification(records) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Class fractions [section, height, class] pooled over runs (weighted by the counts),
    the height edges [m] and the particles per (section, height) (mean over the runs)."""
    shapes = [np.asarray(r.stratification["fractions"], float).shape for r in records]
    ns, nh, nc = (max(s[i] for s in shapes) for i in range(3))
    num = np.zeros((ns, nh, nc))
    cnt = np.zeros((ns, nh))
    for r in records:
        f = np.nan_to_num(np.asarray(r.stratification["fractions"], float))
        c = np.asarray(r.stratification["count"], float)
        num[: f.shape[0], : f.shape[1]] += f * c[:, :, None]
        cnt[: c.shape[0], : c.shape[1]] += c
    edges = max((np.asarray(r.stratification["height_edges"]) for r in records), key=len)
    frac = np.where(cnt[:, :, None] > 0, num / np.maximum(cnt, 1e-300)[:, :, None], np.nan)
    return frac, edges, cnt / len(records)


def figure_stratification(runs, path: Path, diameters) -> None:
    from sonoscreen.io.figures import pyplot, save_figure
    from sonoscreen.report.page_screen import mean_diameter

    plt = pyplot()
    pooled = {c: _pooled_stratification([r["_record"] for r in runs[c]]) for c in ("off", "both")}
    ns = max(p[0].shape[0] for p in pooled.values())
    used = [
        s
        for s in range(ns)
        if any(s < p[2].shape[0] and p[2][s].sum() >= 1.0 for p in pooled.values())
    ]
    used = used or list(range(ns))
    fig, axes = plt.subplots(
        2,
        len(used),
        figsize=(2.1 * len(used) + 1.0, 6.4),
        sharey=True,
        squeeze=False,
        constrained_layout=True,
    )
    sec_edges = np.asarray(runs["off"][0]["_record"].sections["edges"], float)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(diameters)))
    for row, (c, label) in enumerate((("off", "ultrasound off"), ("both", "ultrasound on"))):
        frac, edges, count = pooled[c]
        zc = 0.5 * (edges[:-1] + edges[1:])[: frac.shape[1]]
        md = mean_diameter(np.nan_to_num(frac), np.asarray(diameters))
        for j, s in enumerate(used):
            ax = axes[row, j]
            if s < frac.shape[0]:
                keep = count[s] >= 0.5  # layers holding a particle at least every other sample
                for k in range(frac.shape[2]):
                    ax.plot(
                        frac[s, keep, k],
                        1e6 * zc[keep],
                        "o-",
                        ms=2.5,
                        color=colours[k],
                        label=f"{1e6 * diameters[k]:.0f} µm",
                    )
                ax2 = ax.twiny()
                ax2.plot(1e6 * md[s, keep], 1e6 * zc[keep], "k--", lw=1.0)
                ax2.set_xlim(40, 140)
                ax2.tick_params(labelsize=7)
                if row == 0:
                    ax2.set_xlabel("mean diameter [µm] (dashed)", fontsize=7)
            ax.set_xlim(0, 1)
            ax.grid(alpha=0.3)
            ax.set_title(
                f"{label}\n{100 * sec_edges[s]:.2f}–{100 * sec_edges[s + 1]:.2f} cm"
                if s + 1 < sec_edges.size
                else label,
                fontsize=8,
            )
            ax.set_xlabel("fraction by number [-]", fontsize=8)
            if j == 0:
                ax.set_ylabel("height above the deck [µm]")
    axes[0, 0].legend(fontsize=7, title="class", title_fontsize=7)
    save_figure(fig, path)


def figure_sections(runs, path: Path) -> None:
    from sonoscreen.io.figures import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.8, 4.0), constrained_layout=True)
    styles = {
        "off": ("tab:blue", "ultrasound off"),
        "agitation": ("tab:orange", "agitation only"),
        "viscosity": ("tab:green", "viscosity only"),
        "both": ("tab:red", "both on"),
    }
    for c, (colour, label) in styles.items():
        rec = [r["_record"] for r in runs[c]]
        edges = np.asarray(rec[0].sections["edges"], float)
        counts = np.array([np.asarray(r.sections["count"], float) for r in rec])
        mid = 50.0 * (edges[:-1] + edges[1:])  # [cm]
        err = counts.std(axis=0, ddof=1) if len(rec) > 1 else None
        ax.errorbar(
            mid, counts.mean(axis=0), yerr=err, fmt="o-", ms=3, capsize=3, color=colour, label=label
        )
    ax.set_xlabel("distance along the deck [cm]")
    ax.set_ylabel("particles in the section (time mean) [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def figure_efficiency(runs, gain: dict, gain_through: dict, path: Path, flocs=None) -> None:
    """η per configuration and each switch's gain; with ``flocs`` (the record of
    ``screen_study_flocs.py``) a third panel: the floc break-up's paired gain (``_breakup``)."""
    from sonoscreen.io.figures import pyplot, save_figure

    plt = pyplot()
    names = list(CONFIGS)
    labels = ["off", "agitation\nonly", "viscosity\nonly", "both on"]
    n = 2 if flocs is None else 3
    fig, axes = plt.subplots(
        1, n, figsize=(5.0 * n, 4.2), constrained_layout=True, width_ratios=[1, 1, 1.1][:n]
    )
    panels = (
        ("efficiency", gain, "η: reached the collector [%]"),
        ("efficiency_through", gain_through, "η through the deck by the run's end [%]"),
    )
    for ax, (key, g_key, ylabel) in zip(axes[:2], panels, strict=True):
        for i, c in enumerate(names):
            eta = 100.0 * np.array([r[key] for r in runs[c]])
            sd = eta.std(ddof=1) if eta.size > 1 else 0.0
            ax.bar(i, eta.mean(), 0.6, yerr=sd, capsize=5, color="0.8", edgecolor="k")
            ax.plot(np.full(eta.size, i) + np.linspace(-0.15, 0.15, eta.size), eta, "k.", ms=6)
            if c != "off":
                g = g_key[c]
                se = 100.0 * (g["se"] or 0.0)
                ax.annotate(
                    f"{100 * g['mean']:+.2f} ± {se:.2f}",
                    (i, eta.max() + sd),
                    textcoords="offset points",
                    xytext=(0, 6),
                    ha="center",
                    fontsize=8,
                )
        ax.set_xticks(range(len(names)), labels)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, axis="y")
        hi = max(100.0 * r[key] for c in names for r in runs[c])
        ax.set_ylim(0.0, 1.25 * hi + 1.0)
    if flocs is not None:
        _breakup(axes[2], flocs)
    save_figure(fig, path)


#: the floc record's paired gains drawn (``screen_study_flocs.GAINS``): name -> (config, its
#: reference, label, colour)
FLOC_GAINS = {
    "ultrasound": ("all", "off", "ultrasound\n(all − off)", "tab:red"),
    "breakup": ("all", "no_breakup", "break-up\n(all − no_breakup)", "tab:purple"),
    "replica": ("replica", "no_breakup", "noise\n(replica − no_breakup)", "0.6"),
}


def _breakup(ax, flocs: dict) -> None:
    """The floc study's paired gains [points], at the collector and through the deck: the
    ultrasound's, the break-up's and the replica's (zero in expectation). Bars: mean over the
    seeds ± the replica-based SE (the sd of replica − no_breakup over √n: the noise of a
    paired difference, ``docs/wet_screen_dem.md``); dots: each seed's difference."""
    runs = flocs["runs"]
    for j, key in enumerate(("efficiency", "efficiency_through")):
        noise = flocs[f"gains {key}"]["replica"]["se"]
        for i, (a, b, label, colour) in enumerate(FLOC_GAINS.values()):
            d = 100.0 * np.array([x[key] - y[key] for x, y in zip(runs[a], runs[b], strict=True)])
            x = 4 * j + i
            se = 100.0 * noise
            ax.bar(x, d.mean(), 0.8, yerr=se, capsize=4, color=colour, edgecolor="k",
                   label=label if j == 0 else None)  # fmt: skip
            ax.plot(np.full(d.size, x) + np.linspace(-0.2, 0.2, d.size), d, "k.", ms=5)
            ax.annotate(f"{d.mean():+.2f}\n± {se:.2f}", (x, max(d.max(), d.mean() + se)),
                        textcoords="offset points", xytext=(0, 3), ha="center",
                        fontsize=7)  # fmt: skip
    share = [flocs[f"gains {k}"]["breakup"]["share_of_ultrasound"]
             for k in ("efficiency", "efficiency_through")]  # fmt: skip
    ax.set_xticks([1, 5], ["η at the collector", "η through the deck"])
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_ylabel("paired gain, runs with flocs [points]")
    ax.set_title(
        f"flocs (X₀ = 0.09), {len(flocs['seeds'])} seeds; break-up's share of the\n"
        f"ultrasound's gain {share[0]:+.2f} (collector), {share[1]:+.2f} (through): noise",
        fontsize=8,
    )
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7, loc="upper left")
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.12 * (hi - lo))


def oversize_through(runs: dict[str, list[dict]], case) -> dict:
    """Per configuration and run, the grains larger than the aperture that went through the
    panel's apertures (the meter's passages of the classes whose lower limit is not below the
    aperture), in all and per class: what the soft contacts let through (``docs/screen.md``,
    "Soft contacts and fast grains"; the record's ``oversize_passed`` counts them too)."""
    big = [k for k, c in enumerate(case.feed.classes) if c.lower >= case.deck.aperture]
    return {
        "classes": big,
        "per_run": {c: [sum(r["passed_panel_per_class"][k] for k in big) for r in runs[c]]
                    for c in runs},
        "per_class": {c: [[r["passed_panel_per_class"][k] for k in big] for r in runs[c]]
                      for c in runs},
    }  # fmt: skip


def _arguments(argv: list[str]) -> list[str]:
    """The command line without ``--save``/``--load`` and their files (how the runs ran)."""
    out, skip = [], False
    for x in argv:
        if skip:
            skip = False
        elif x in ("--save", "--load"):
            skip = True
        elif not x.startswith(("--save=", "--load=")):
            out.append(x)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--duration", help="simulated time of each run (default the case's)")
    p.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    p.add_argument("--figures", type=Path, default=ROOT / "docs" / "figures")
    p.add_argument(
        "--record", type=Path, default=ROOT / "docs" / "figures" / "screen_study_shares.json"
    )
    p.add_argument("--bubble-number-density", help="n_b of the agitation (default the case's)")
    p.add_argument("--save", type=Path, help="pickle the runs here (before the figures)")
    p.add_argument("--load", type=Path, help="make the figures and JSON of --save'd runs")
    flocs_json = ROOT / "docs" / "figures" / "screen_study_flocs.json"
    p.add_argument("--flocs", type=Path, default=flocs_json, help="the floc study's record")
    p.add_argument("--redraw", action="store_true", help="only the efficiency figure, no runs")
    a = p.parse_args(argv)
    flocs = json.loads(a.flocs.read_text()) if a.flocs.exists() else None
    if a.redraw:
        rec = json.loads(a.record.read_text())
        path = a.figures / "screen_study_efficiency.png"
        figure_efficiency(rec["runs"], rec["gains"], rec["gains_through"], path, flocs)
        return 0
    from sonoscreen.config.base import read_toml

    _cache_sound_field()
    raw = read_toml(CASE)
    started = datetime.datetime.now(datetime.UTC)
    load0 = os.getloadavg()[0]
    runs: dict[str, list[dict]] = {c: [] for c in a.configs}
    if a.load is not None:
        with open(a.load, "rb") as f:
            runs, started, load0 = pickle.load(f)
    for seed in a.seeds if a.load is None else ():
        for c in a.configs:
            t = time.perf_counter()
            runs[c].append(one_run(case_of(raw, c, seed, a.duration, a.bubble_number_density)))
            r = runs[c][-1]
            print(
                f"{c} seed {seed}: eta {r['efficiency']:.4f} "
                f"(through {r['efficiency_through']:.4f}), {r['fed']} fed, "
                f"{time.perf_counter() - t:.0f} s",
                file=sys.stderr,
                flush=True,
            )
    if a.save is not None:
        with open(a.save, "wb") as f:
            pickle.dump((runs, started, load0), f)
    complete = set(runs) == set(CONFIGS)
    out = {
        "case": str(CASE.relative_to(ROOT)),
        "command": "NUMBA_NUM_THREADS=1 python benchmarks/screen_study_shares.py "
        + " ".join(_arguments(sys.argv[1:] if argv is None else argv)),
        "started": started.isoformat(timespec="seconds"),
        "load_before": load0,
        "load_after": os.getloadavg()[0],
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS"),
        "seeds": a.seeds,
        "duration": next(iter(runs.values()))[0]["time"],
        "time_step": next(iter(runs.values()))[0]["time_step"],
        "class_diameters": list(next(iter(runs.values()))[0]["_record"].class_diameters),
        "runs": {
            c: [{k: v for k, v in r.items() if k != "_record"} for r in runs[c]] for c in runs
        },
        "efficiency": {c: _stats([r["efficiency"] for r in runs[c]]) for c in runs},
        "efficiency_through": {c: _stats([r["efficiency_through"] for r in runs[c]]) for c in runs},
        "bubble_number_density": a.bubble_number_density,
        "oversize_through_apertures": oversize_through(runs, case_of(raw, "off", 0, None)),
        "gains": gains(runs),
        "gains_through": gains(runs, "efficiency_through"),
    }
    if complete:
        a.figures.mkdir(parents=True, exist_ok=True)
        d = out["class_diameters"]
        figure_stratification(runs, a.figures / "screen_study_stratification.png", d)
        figure_sections(runs, a.figures / "screen_study_sections.png")
        figure_efficiency(
            runs,
            out["gains"],
            out["gains_through"],
            a.figures / "screen_study_efficiency.png",
            flocs,
        )
    from sonoscreen.records import jsonable

    a.record.parent.mkdir(parents=True, exist_ok=True)
    a.record.write_text(json.dumps(jsonable(out), indent=1) + "\n")

    print(json.dumps(jsonable(out), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
