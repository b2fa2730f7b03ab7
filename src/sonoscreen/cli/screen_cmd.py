"""``sonoscreen screen``: run a screen DEM case (TOML): spheres on an apertured vibrating deck.

A case file (``examples/screen_dry_coarse.toml``; ``sonoscreen.config.screen``) describes the
deck, its motion and walls, the feed, the sinks and the materials. Without ``--out`` the run
keeps no files; with it, the run writes ``vtk/particles.pvd`` (+ one ``.vtu`` per frame;
``size_class``, ``tag`` = density), ``ledger.csv`` (fed and removed per sink over time),
``checkpoints/`` (HDF5 and the measurements' state) and at the end ``summary.json``.
``--resume`` continues an interrupted run from its newest checkpoint, bit for bit. Ctrl-C or
SIGTERM stops the run at the end of its current block of steps, writes a resumable checkpoint
and exits with 130 (as ``sonoscreen dem``). The build's warnings (``KickOverlapWarning``: the
agitation's largest kick beyond what the soft contacts resolve) are printed as one line each
on stderr; the record keeps them (``kick``, ``oversize_passed``).
"""

from __future__ import annotations

from pathlib import Path

import typer
from rich.markup import escape

from sonoscreen.cli import app
from sonoscreen.cli.output import JSON_OPTION_HELP, print_json, print_tables, table


def _print_warnings(err, caught) -> None:
    """One line each: what the build or the run found and what to change."""
    for w in caught:
        err.print(f"[yellow]warning[/]: {escape(str(w.message))}", soft_wrap=True)


def _stream_beside_case(case, case_file):
    """A relative ``feed.stream`` of a case file is read beside the file."""
    stream = case.feed.stream
    if stream is None or Path(stream).is_absolute():
        return case
    feed = case.feed.model_copy(update={"stream": str(Path(case_file).parent / stream)})
    return case.model_copy(update={"feed": feed})


def _bar(console):
    """A rich progress bar and the ``progress(step, total)`` callback that drives it."""
    from sonoscreen.io.progress import progress_bar

    bar = progress_bar(console=console)
    task = []

    def progress(step: int, total: int) -> None:
        if not task:
            task.append(bar.add_task("screen", total=total, completed=step))
        bar.update(task[0], completed=step)

    return bar, progress


@app.command()
def screen(
    case_file: str = typer.Argument(..., help="TOML case, e.g. examples/screen_dry_coarse.toml."),
    out_dir: str = typer.Option(None, "--out", help="Output folder (created); none: no files."),
    resume: bool = typer.Option(
        False, "--resume", help="Continue from the newest checkpoint in --out."
    ),
    threads: int = typer.Option(None, help="Threads (default: the case's; on resume, the run's)."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show a progress bar."),
    json_out: bool = typer.Option(False, "--json", help=JSON_OPTION_HELP),
) -> None:
    """Run a screen case: the ledger, products, efficiency, partition curve and bed profile."""
    import contextlib
    import json
    import warnings

    from rich.console import Console

    from sonoscreen.cli.dem_cmd import stop_on_signals
    from sonoscreen.config import load_toml
    from sonoscreen.config.screen import ScreenCase
    from sonoscreen.dem.engine import RunInterrupted, SimulationError
    from sonoscreen.errors import InputError
    from sonoscreen.io.atomic import atomic_output_file, check_output_dir, write_marker
    from sonoscreen.records import jsonable
    from sonoscreen.scenario.screen import build_case, run

    err = Console(stderr=True, highlight=False)
    target = check_output_dir(out_dir, command="screen") if out_dir is not None else None
    if resume and target is None:
        raise InputError("--resume", "needs --out, the folder of the run to continue")
    if threads is not None and threads < 1:
        raise InputError("--threads", f"{threads} is not >= 1")
    case = _stream_beside_case(load_toml(case_file, ScreenCase), case_file)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        setup = build_case(case)
    _print_warnings(err, caught)
    out = None if target is None else Path(out_dir)
    if target is not None and not resume:
        target.path.mkdir(parents=True, exist_ok=True)
        write_marker(target.path, "screen", None)  # the run's folder: --resume may add to it
    bar, callback = _bar(err) if progress else (None, None)
    try:
        with bar if bar is not None else contextlib.nullcontext(), \
                warnings.catch_warnings(record=True) as caught:  # fmt: skip
            warnings.simplefilter("always")
            record = run(case, callback, resume, out, stop_on_signals, threads, setup)
        _print_warnings(err, caught)  # e.g. FeedShortfallWarning, at the end of the run
    except SimulationError as exc:
        where = f"; state in {out}/checkpoints/failed_*.h5" if out else ""
        err.print(f"[bold red]error[/]: {escape(str(exc))} (step {exc.step}{where})")
        raise typer.Exit(3) from None
    except RunInterrupted as exc:
        if out is None:
            err.print(f"interrupted at step {exc.step} of {setup.steps} (no --out: nothing kept)")
        else:
            again = f"sonoscreen screen {case_file} --out {out} --resume"
            err.print(f"interrupted at step {exc.step} of {setup.steps}; checkpoint written in "
                      f"{out}/checkpoints. Resume with:\n  {escape(again)}")  # fmt: skip
        raise typer.Exit(130) from None
    inputs = {"case_file": str(case_file), "case": case.model_dump(), "out": out_dir,
              "resume": resume, "threads": record.speed["threads"]}  # fmt: skip
    payload = {"inputs": inputs, "summary": record.summary()}
    if out is not None:
        with atomic_output_file(out / "summary.json") as tmp:
            full = {"inputs": inputs, "record": record.to_dict()}
            tmp.write_text(json.dumps(jsonable(full), indent=2), encoding="utf-8")
        if case.patch is not None:
            with atomic_output_file(out / "passage_rates.csv") as tmp:
                tmp.write_text(record.passage_table(), encoding="utf-8")
            if record.flocs is not None:  # the fines' bound fraction vs time
                with atomic_output_file(out / "floc_fraction.csv") as tmp:
                    tmp.write_text(record.floc_table(), encoding="utf-8")
    if json_out:
        print_json(payload)
        return
    s = payload["summary"]
    if case.patch is not None:
        _print_patch(s, out)
        return
    rows = []
    for k, d in enumerate(s["class_diameters"]):
        r = s["ledger"][str(k)]
        rows.append((k, 1e3 * d if d else "-", r["fed_number"], 1e3 * r["fed_mass"],
                     r["undersize_number"], r["oversize_number"], r["in_system_number"],
                     r["through_number"], s["fraction_passed"][k]))  # fmt: skip
    a = s["ledger"]["all"]
    rows.append(("all", "", a["fed_number"], 1e3 * a["fed_mass"], a["undersize_number"],
                 a["oversize_number"], a["in_system_number"], a["through_number"], ""))  # fmt: skip
    sp = s["speed"]
    figures = [
        ("simulated time", s["time"], "s"),
        ("time step", s["time_step"], "s"),
        ("efficiency eta (undersize-sized mass passed / fed)", s["efficiency"] or "-", ""),
        ("eta counting what is through the deck, still falling", s["efficiency_through"] or "-",
         ""),
        ("d50 (partition curve)", 1e3 * s["d50"] if s["d50"] else "-", "mm"),
        ("Ep", 1e3 * s["ep"] if s["ep"] else "-", "mm"),
        *_contact_rows(s),
        ("particle-steps/s", sp["particle_steps_per_second"] or "-", ""),
        ("wall time of the run (+ setup incl. compilation)", sp["wall_seconds"],
         f"s (+{sp['setup_seconds']:.3g} s)"),
    ]  # fmt: skip
    cols = ["class", "d [mm]", "fed", "fed [g]", "undersize", "oversize", "on deck",
            "of which through", "fraction passed"]  # fmt: skip
    print_tables(
        table(f"Screen run{' -> ' + str(out) if out else ''}: ledger by number", cols, rows),
        table("Figures", ["quantity", "value", "unit"], figures),
    )


def _contact_rows(s: dict) -> list:
    """Rows of the figures table: oversize grains that passed, the largest kick's overlap."""
    o, k = s["oversize_passed"], s["kick"]
    rows = [
        (
            "oversize grains that passed (d > aperture)",
            o["number"],
            f"largest {1e6 * o['largest_diameter']:.4g} um" if o["largest_diameter"] else "",
        )
    ]
    if k is not None:
        rows.append(
            (
                "largest kick's Hertz overlap / radius (tolerance)",
                k["overlap_fraction"],
                f"at {k['largest_kick']:.3g} m/s "
                f"({k['tolerance']:.3g}{'' if k['resolved'] else ': not resolved'})",
            )
        )
    return rows  # fmt: skip


def _print_patch(s: dict, out) -> None:
    """The tables of a periodic patch run: ledger and passage rate per class, the bed."""
    p, b, sp = s["passage"], s["bed"], s["speed"]
    rows = []
    for k, d in enumerate(s["class_diameters"]):
        r = s["ledger"][str(k)]
        rows.append((k, 1e3 * d if d else "-", r["bed_number"], r["refed_number"],
                     p["passed_in_window"][k], p["mean_on_deck"][k], p["rate"][k],
                     p["se"][k]))  # fmt: skip
    figures = [
        ("simulated time (steady window)", s["time"], f"s ({p['window'][0]:.3g}-"
         f"{p['window'][1]:.3g} s)"),
        ("time step", s["time_step"], "s"),
        ("patch area", 1e6 * s["area"], "mm2"),
        ("bed load on the deck", b["load"], "kg/m2"),
        ("bed depth H95", 1e3 * b["depth_95"] if b["depth_95"] == b["depth_95"] else "-", "mm"),
        ("transport speed (mass-weighted, relative to the deck)",
         b["transport_speed"] if b["transport_speed"] is not None else "-", "m/s"),
        ("coordination number Z", b["coordination_number"] or "-", ""),
        *_contact_rows(s),
        ("particle-steps/s", sp["particle_steps_per_second"] or "-", ""),
        ("simulated seconds per wall hour", sp["simulated_seconds_per_wall_hour"] or "-", "s"),
        ("wall time of the run (+ setup incl. compilation)", sp["wall_seconds"],
         f"s (+{sp['setup_seconds']:.3g} s)"),
    ]  # fmt: skip
    f = s.get("flocs")
    if f is not None and f["breakup_rate"] is not None:  # scenario.patch_flocs
        x = f["bound_fraction"]
        figures += [
            ("fines bound in flocs X, start -> end", f"{x[0]:.4g} -> {x[-1]:.4g}", ""),
            ("floc break-up rate k_b (maximum likelihood)", f"{f['breakup_rate']:.4g} +- "
             f"{f['breakup_rate_se']:.2g}", "1/s"),
            ("continuum rate p/E_b at the patch", f["continuum_rate"], "1/s"),
        ]  # fmt: skip
    cols = ["class", "d [mm]", "bed", "fed again", "passed in window", "on deck",
            "rate [1/s]", "se [1/s]"]  # fmt: skip
    where = f" -> {out} (passage_rates.csv)" if out else ""
    print_tables(
        table(f"Periodic patch{where}: passage rate per class", cols, rows),
        table("Figures", ["quantity", "value", "unit"], figures),
    )
