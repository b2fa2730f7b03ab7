"""Issue 12: what a new user hits, one test per defect (through the installed console script
where the defect was seen there)."""

import math
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sonoscreen.cli import app
from sonoscreen.screening.balance import reconcile
from sonoscreen.screening.partition_fit import fit_partition
from sonoscreen.screening.survey import read_survey

ROOT = Path(__file__).parents[2]
EXAMPLES = ROOT / "examples"
SURVEY = EXAMPLES / "survey_magnetite.csv"
SCRIPT = Path(sys.executable).with_name("sonoscreen")
runner = CliRunner()


def sonoscreen(*args: str, cwd: Path | None = None, timeout: float = 60):
    """Run the installed console script; (exit code, stdout, stderr)."""
    assert SCRIPT.exists(), f"the console script {SCRIPT} is not installed"
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1"}
    env.pop("SONOSCREEN_DEBUG", None)
    p = subprocess.run(
        [str(SCRIPT), *args], capture_output=True, text=True, cwd=cwd, timeout=timeout, env=env
    )
    return p.returncode, p.stdout, p.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["hertz", "--bogus"], "No such option: --bogus"),
        (["bubble", "--cycles", "abc"], "Invalid value for '--cycles'"),
        (["balance"], "Missing argument"),
        (["dem"], "Missing argument"),
        (["frobnicate"], "No such command 'frobnicate'"),
    ],
)
def test_usage_errors_print_usage_and_exit_2(args, message):
    code, _, err = sonoscreen(*args)
    assert code == 2, err
    assert "Traceback" not in err and "Usage: sonoscreen" in err
    assert message in err


def test_version_and_help_show_flags_and_defaults():
    code, out, _ = sonoscreen("--version")
    assert code == 0 and out.startswith("sonoscreen 0.")
    code, out, _ = sonoscreen("balance", "--help")
    assert code == 0
    assert "<bool>" not in out
    assert "--json " in out
    assert "[default: whiten-beta]" in out


def test_help_shows_the_built_in_values_of_case_backed_options():
    """Options that overlay a case file show the value used when neither gives one: the
    study's bubble (R0 = 50 µm at 21.5 kHz, 1 bar) and the map's grid (5-150 µm, 0.2-2 bar)."""
    code, out, _ = sonoscreen("bubble", "--help")
    text = " ".join(out.split())
    assert code == 0
    for shown in ("(50 µm)", "(21.5 kHz)", "(100 kPa)", "(keller-miksis)", "(998.2 kg/m3)"):
        assert f"[default: {shown}]" in text
    code, out, _ = sonoscreen("cavitation-map", "--help")
    text = " ".join(out.split())
    assert code == 0
    for shown in ("(5 µm)", "(150 µm)", "(20 kPa)", "(200 kPa)", "(21.5 kHz)"):
        assert f"[default: {shown}]" in text


def test_every_imported_package_is_declared():
    """A scan of the imports of the package against pyproject.toml's dependencies."""
    import ast

    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = {_dist(d) for d in meta["dependencies"]}
    for extra in meta.get("optional-dependencies", {}).values():
        declared |= {_dist(d) for d in extra}
    imported = set()
    for path in (ROOT / "src" / "sonoscreen").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
    third_party = imported - set(sys.stdlib_module_names) - {"sonoscreen", "__future__"}
    assert third_party, "the scan found no imports"
    assert third_party <= declared, f"imported but not declared: {third_party - declared}"


def _dist(requirement: str) -> str:
    import re

    return re.split(r"[\s\[<>=!~;]", requirement, maxsplit=1)[0].lower().replace("-", "_")


def _exit_code_of(command) -> int:
    """The exit code of ``main()`` running ``command`` as a hidden subcommand."""
    from sonoscreen.cli import main

    app.command("_probe", hidden=True)(command)
    old = sys.argv
    try:
        sys.argv = ["sonoscreen", "_probe"]
        with pytest.raises(SystemExit) as exc:
            main()
        return exc.value.code
    finally:
        sys.argv = old
        app.registered_commands.pop()


def test_a_run_failure_keeps_its_exit_code():
    """typer.Exit(3) (a DEM explosion) exits 3, not 0, through main()."""
    import typer

    def _exit3() -> None:
        raise typer.Exit(3)

    assert _exit_code_of(_exit3) == 3


def test_ctrl_c_inside_an_extensions_import_exits_130(capsys):
    """A Ctrl-C while a pybind11 extension (matplotlib's) initialises reaches main() as
    ``ImportError("initialization failed")`` raised from the KeyboardInterrupt: exit 130 and
    "Aborted!", not an internal error."""

    def _importing() -> None:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise ImportError("initialization failed") from exc

    assert _exit_code_of(_importing) == 130
    err = capsys.readouterr().err
    assert "Aborted!" in err and "internal error" not in err


@pytest.mark.parametrize("after", [0.3, 3.0], ids=["while-loading", "while-running"])
def test_ctrl_c_exits_130(tmp_path, after):
    """SIGINT while the commands load (0.3 s) or during a long bubble run: exit 130 and no
    traceback (``sonoscreen.__main__`` quiets Ctrl-C while typer, pint and numpy import)."""
    case = tmp_path / "long.toml"
    case.write_text('model = "gilmore"\ncycles = 5000\n')
    env = {**os.environ, "COLUMNS": "200"}
    p = subprocess.Popen(
        [str(SCRIPT), "bubble", str(case)], stderr=subprocess.PIPE, text=True, env=env,
        preexec_fn=_terminal_ctrl_c,
    )  # fmt: skip
    time.sleep(after)
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()  # no run of 5000 Gilmore cycles left behind on the test machine
        p.communicate()
        raise
    assert p.returncode == 130, err
    assert "Traceback" not in err


def _terminal_ctrl_c() -> None:
    """The child's Ctrl-C as a terminal's foreground job has it: SIGINT at its default and not
    blocked, whatever the test process has (a pytest-xdist worker may ignore it; the command
    then rightly keeps ignoring it, ``sonoscreen.__main__``)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def test_unit_errors_keep_their_text():
    code, _, err = sonoscreen("bubble", "--amplitude", "1 m")
    assert code == 2
    assert "'1 m' has dimension [length], expected [mass] / [length] / [time] ** 2" in err


def test_fixed_parameters_outside_the_model_are_refused():
    for fix, message in (
        ("alpha=inf", "--fix alpha: inf is not a finite number"),
        ("c=1e300", "--fix c: 1e+300 is outside the allowed range [0, 1]"),
    ):
        code, _, err = sonoscreen("balance", str(SURVEY), "--fix", fix)
        assert code == 2 and message in err, err


def test_fit_at_a_bound_and_failing_chi2_is_flagged():
    rec = reconcile(read_survey(SURVEY))
    keep = rec.feed.solids > 0
    sd = np.maximum(rec.partition_sd[keep], 0.005)
    fit = fit_partition("whiten-white", rec.feed.sizes[keep], rec.partition[keep], sd)
    assert fit.at_bound == ("rf",)
    assert math.isnan(fit.standard_errors["rf"]) and math.isfinite(fit.standard_errors["k"])
    assert fit.fails_chi2 and fit.p_value < 0.01
    res = runner.invoke(app, ["balance", str(SURVEY), "--model", "whiten-white"])
    assert res.exit_code == 0
    rows = {line.split("│")[1].strip(): line for line in res.stdout.splitlines() if "│" in line}
    assert "at bound" in rows["rf"]
    assert "χ² fails" in rows["WSSQ / dof"]
    assert {"d50c on the fitted curve", "d50c / d50 of the data"} <= set(rows)
    assert "rf = 5.5" in res.stderr and "fails the χ² test" in res.stderr
    good = runner.invoke(app, ["balance", str(SURVEY)])
    assert "d50c (model parameter)" in good.stdout and "χ² ok" in good.stdout
    assert "warning" not in good.stderr


def test_unreconcilable_survey_names_the_cells(tmp_path):
    bad = tmp_path / "s.csv"
    bad.write_text(
        SURVEY.read_text().replace(
            "undersize,total,,,67.16,0.3,52.9,", "undersize,total,,,67.16,0.3,529,"
        )
    )
    code, _, err = sonoscreen("balance", str(bad))
    assert code == 2
    assert "s.csv row 15, column flow_t_h (undersize total): the undersize flow 529 t/h" in err
    assert "row 7, column flow_t_h (feed total)" in err
