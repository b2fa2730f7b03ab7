"""The bed along the dry coarse full deck: sections and stratification figures (prints JSON).

Reads the output folder of one run of ``examples/screen_dry_coarse.toml`` (``sonoscreen screen
CASE --out RUN``: the record in ``RUN/summary.json``, the ParaView frames in ``RUN/vtk/``) and
draws, into ``--figures`` (default ``docs/figures``):

- ``screen_dry_sections.png``: the study's Fig. 5 on the full 301 mm deck: the mean particle
  count per 1 cm section vs distance along the deck [cm], in all and by class (the meter's
  samples from ``measure.average_from`` on, every ``measure.bed_every``), and below it the
  particles that passed through each section's apertures over the whole run, by class;
- ``screen_dry_stratification.png``: class fractions by number vs the centre's height above
  the deck's top surface (the meter's bins of ``measure.height_bin``, by default the largest
  diameter), pooled over groups of ``--group`` sections (weighted by the counts), layers
  holding at least half a particle per sample; dashed: the number-mean diameter.

The meter's heights are bins one coarse diameter deep, so the script also takes each class's
mean centre height above the deck per group from the frames at or after ``average_from``
(deck-frame coordinates relative to the moving deck, whose offset each frame records as
``wall_deck``; particles over the panel and above the deck's top surface, as the meter's bed).
stdout: the JSON of the numbers the docs quote.

    python benchmarks/screen_dry_figures.py /tmp/dry_full
"""

from __future__ import annotations

import argparse
import base64
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
_DTYPES = {"Float64": "<f8", "Int64": "<i8", "Int32": "<i4", "UInt8": "u1"}


def read_vtu(path: Path) -> dict[str, np.ndarray]:
    """Point data, ``position`` and field data of one frame of ``dem.vtk_reporter`` (inline
    base64 binary arrays behind a UInt64 byte count; field data in ASCII)."""
    root = ET.parse(path).getroot()
    out: dict[str, np.ndarray] = {}
    for arr in root.iter("DataArray"):
        name, text = arr.get("Name"), (arr.text or "").strip()
        if arr.get("format") == "ascii":
            out[name] = np.array(text.split(), float)
            continue
        raw = base64.b64decode(text)
        a = np.frombuffer(
            raw[8 : 8 + int(np.frombuffer(raw[:8], "<u8")[0])], _DTYPES[arr.get("type")]
        )
        comps = int(arr.get("NumberOfComponents", 1))
        out[name or "position"] = a.reshape(-1, comps) if comps > 1 else a
    return out


def mean_heights(run: Path, case: dict, edges: np.ndarray, group: int, nc: int) -> dict:
    """Mean centre height above the deck [m] per (group of sections, class) over the frames
    from ``measure.average_from`` on, the particle-frames behind each and the frames used."""
    from sonoscreen.dem.deck import deck_frame
    from sonoscreen.dem.vtk_reporter import read_pvd

    deck = case["deck"]
    u_hat, _, n_hat = deck_frame(deck["angle"])
    origin = np.array([0.0, 0.5 * deck["width"], 0.0])
    index, bounds = groups(edges, group)
    ng = bounds.size - 1
    total, count, frames = np.zeros((ng, nc)), np.zeros((ng, nc)), 0
    for t, name in read_pvd(run / "vtk" / "particles.pvd"):
        if t < case["measure"]["average_from"] - 1e-9:
            continue
        f = read_vtu(run / "vtk" / name)
        r = f["position"] - origin - f["wall_deck"]
        u, v, n = r @ u_hat, r[:, 1], r @ n_hat
        on = (u >= 0) & (u <= deck["length"]) & (np.abs(v) <= 0.5 * deck["width"]) & (n >= 0)
        s = np.clip(np.searchsorted(edges, u[on], side="right") - 1, 0, edges.size - 2)
        g = index[s]
        k = f["size_class"][on]
        np.add.at(total, (g, k), n[on])
        np.add.at(count, (g, k), 1)
        frames += 1
    return {
        "group_edges": bounds,
        "mean_height": np.where(count > 0, total / np.maximum(count, 1), np.nan),
        "particle_frames": count,
        "frames": frames,
    }


def groups(edges: np.ndarray, group: int) -> tuple[np.ndarray, np.ndarray]:
    """Each section's group of ``group`` consecutive sections (a last partial group joins the
    one before) and the groups' edges [m]."""
    ns = edges.size - 1
    ng = max(1, ns // group)
    index = np.minimum(np.arange(ns) // group, ng - 1)
    return index, np.append(edges[: ng * group : group], edges[-1])


def pooled(st: dict, edges: np.ndarray, group: int) -> tuple[np.ndarray, np.ndarray]:
    """Class fractions [group, height, class] pooled over groups of sections (weighted by the
    counts) and the mean particles per sample in each (group, height)."""
    frac = np.nan_to_num(np.asarray(st["fractions"], float))
    cnt = np.asarray(st["count"], float)
    index, bounds = groups(edges, group)
    num = np.zeros((bounds.size - 1, *frac.shape[1:]))
    c = np.zeros((bounds.size - 1, frac.shape[1]))
    for s in range(frac.shape[0]):
        num[index[s]] += frac[s] * cnt[s][:, None]
        c[index[s]] += cnt[s]
    return np.where(c[:, :, None] > 0, num / np.maximum(c, 1e-300)[:, :, None], np.nan), c


def figure_sections(rec: dict, path: Path) -> None:
    from sonoscreen.io.figures import pyplot, save_figure

    plt = pyplot()
    sec, pas = rec["sections"], rec["passage"]
    d = 1e3 * np.asarray(rec["class_diameters"])
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, d.size))
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6.8, 6.0), sharex=True, constrained_layout=True)
    edges = 100.0 * np.asarray(sec["edges"])
    mid, width = 0.5 * (edges[1:] + edges[:-1]), np.diff(edges)  # [cm]
    ax.plot(mid, np.asarray(sec["count"]) / width, "ko-", ms=3, label="all")
    for k, n in enumerate(sec["count_by_class"]):
        ax.plot(mid, np.asarray(n) / width, "o-", ms=2.5, color=colours[k], label=f"{d[k]:g} mm")
    ax.set_ylabel("particles on the deck per cm\n(time mean) [1/cm]")
    ax.legend(fontsize=8)
    pe = 100.0 * np.asarray(pas["distance_edges"])
    for k, n in enumerate(pas["through_by_distance"]):
        bx.stairs(np.asarray(n) / np.diff(pe), pe, color=colours[k], label=f"{d[k]:g} mm")
    bx.set_ylabel("passed per cm of deck\nin the whole run [1/cm]")
    bx.legend(fontsize=8)
    bx.set_xlabel("distance along the deck [cm]")
    for a in (ax, bx):
        a.grid(alpha=0.3)
    save_figure(fig, path)


def figure_stratification(rec: dict, heights: dict, group: int, path: Path) -> None:
    from sonoscreen.io.figures import pyplot, save_figure
    from sonoscreen.report.page_screen import mean_diameter

    plt = pyplot()
    st = rec["stratification"]
    d = np.asarray(rec["class_diameters"])
    frac, cnt = pooled(st, np.asarray(rec["sections"]["edges"]), group)
    zc = 0.5e3 * (np.asarray(st["height_edges"])[:-1] + np.asarray(st["height_edges"])[1:])
    md = mean_diameter(np.nan_to_num(frac), d)
    bounds = 100.0 * heights["group_edges"]
    ng = frac.shape[0]
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, d.size))
    fig, axes = plt.subplots(
        1, ng, figsize=(2.0 * ng + 1.0, 4.2), sharey=True, squeeze=False, constrained_layout=True
    )
    for g, ax in enumerate(axes[0]):
        keep = cnt[g] >= 0.5
        for k in range(d.size):
            ax.plot(frac[g, keep, k], zc[keep], "o-", ms=3, color=colours[k],
                    label=f"{1e3 * d[k]:g} mm")  # fmt: skip
        ax2 = ax.twiny()
        ax2.plot(1e3 * md[g, keep], zc[keep], "k--", lw=1.0)
        ax2.set_xlim(2.0, 5.0)
        ax2.tick_params(labelsize=7)
        ax2.set_xlabel("mean diameter [mm] (dashed)", fontsize=7)
        low = 1e3 * (heights["mean_height"][g] - 0.5 * d)  # the lowest point's mean height
        ax.set_xlim(0, 1)
        ax.grid(alpha=0.3)
        ax.set_title(f"{bounds[g]:.0f}–{bounds[g + 1]:.1f} cm\nlowest point [mm]: "
                     + ", ".join(f"{x:.1f}" for x in low), fontsize=8)  # fmt: skip
        ax.set_xlabel("fraction by number [-]", fontsize=8)
    axes[0, 0].set_ylabel("centre height above the deck [mm]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=d.size, fontsize=8,
               title="class (lowest point: mean height of each class's lowest point, frames)",
               title_fontsize=8)  # fmt: skip
    save_figure(fig, path)


def numbers(rec: dict, heights: dict, group: int) -> dict:
    """What the docs quote: per group the 5 mm (coarsest) and 2 mm (finest) fractions in the
    bottom layer and above it, the share of each class above the bottom layer and its mean
    centre height; per section the count."""
    st = rec["stratification"]
    d, edges = np.asarray(rec["class_diameters"]), np.asarray(rec["sections"]["edges"])
    frac, cnt = pooled(st, edges, group)
    bottom = frac[:, 0, :]
    above_n = (np.nan_to_num(frac[:, 1:, :]) * cnt[:, 1:, None]).sum(axis=1)
    above = above_n / np.maximum(cnt[:, 1:].sum(axis=1), 1e-300)[:, None]
    per_class = np.nan_to_num(frac) * cnt[:, :, None]
    lifted = per_class[:, 1:, :].sum(axis=1) / np.maximum(per_class.sum(axis=1), 1e-300)
    sec = rec["sections"]
    return {
        "group_edges_cm": 100.0 * heights["group_edges"],
        "height_bin_mm": 1e3 * float(st["height_edges"][1]),
        "bottom_layer_fractions": bottom,
        "above_bottom_fractions": above,
        "share_above_bottom_layer": lifted,
        "mean_centre_height_mm": 1e3 * heights["mean_height"],
        "mean_lowest_point_mm": 1e3 * (heights["mean_height"] - 0.5 * d),
        "count_by_height": cnt / np.bincount(groups(edges, group)[0])[:, None],
        "particle_frames": heights["particle_frames"],
        "frames": heights["frames"],
        "samples": sec["samples"],
        "count_per_section": sec["count"],
        "count_by_class_per_section": sec["count_by_class"],
        "peak_count": float(np.max(sec["count"])),
        "peak_at_cm": float(100.0 * np.asarray(sec["centres"])[int(np.argmax(sec["count"]))]),
        "fraction_passed": rec["fraction_passed"],
        "efficiency": rec["efficiency"],
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", type=Path, help="the --out folder of `sonoscreen screen`")
    p.add_argument("--figures", type=Path, default=ROOT / "docs" / "figures")
    p.add_argument("--group", type=int, default=5, help="sections pooled per panel")
    a = p.parse_args(argv)
    summary = json.loads((a.run / "summary.json").read_text())
    rec, case = summary["record"], summary["inputs"]["case"]
    nc = len(rec["class_diameters"])
    edges = np.asarray(rec["sections"]["edges"])
    heights = mean_heights(a.run, case, edges, a.group, nc)
    figure_sections(rec, a.figures / "screen_dry_sections.png")
    figure_stratification(rec, heights, a.group, a.figures / "screen_dry_stratification.png")
    from sonoscreen.records import jsonable

    out = {"run": str(a.run), "case": summary["inputs"]["case_file"], "group": a.group}
    print(json.dumps(jsonable({**out, **numbers(rec, heights, a.group)}), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
