"""``sonoscreen screen`` refuses bad input before any work: exit 2, the field named; ``--out``
never takes a user's folder. Nothing here runs the DEM (the runs: tests/physics/test_screen_run)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from sonoscreen.cli import app
from sonoscreen.config import ConfigError
from sonoscreen.errors import InputError

runner = CliRunner()
SHORT = Path(__file__).parents[2] / "examples" / "screen_short.toml"


def test_out_refuses_a_users_folder(tmp_path):
    mine = tmp_path / "thesis"
    mine.mkdir()
    (mine / "chapter1.tex").write_text("mine")
    res = runner.invoke(app, ["screen", str(SHORT), "--out", str(mine)])
    assert isinstance(res.exception, InputError) and str(res.exception).startswith("--out")
    assert sorted(p.name for p in mine.iterdir()) == ["chapter1.tex"]
    res = runner.invoke(app, ["screen", str(SHORT), "--out", str(mine / "chapter1.tex")])
    assert isinstance(res.exception, InputError) and "is a file" in str(res.exception)


def test_resume_needs_a_run(tmp_path):
    res = runner.invoke(app, ["screen", str(SHORT), "--resume"])
    assert isinstance(res.exception, InputError) and "needs --out" in str(res.exception)
    res = runner.invoke(app, ["screen", str(SHORT), "--out", str(tmp_path / "new"), "--resume"])
    assert isinstance(res.exception, InputError) and "no checkpoint" in str(res.exception)


def test_bad_fields_are_named(tmp_path):
    for old, new, field in [
        ('angle = "15 deg"', 'angle = "75 deg"', "deck.angle"),
        ('amplitude = "1.5 mm"', 'amplitude = "25 mm"', "vibration.amplitude"),
        ("count = 150", "count = 0", "feed.count"),
        ('region_lo = ["3 mm", "3 mm", "4 mm"]', 'region_lo = ["3 mm", "3 mm", "0 mm"]',
         "feed.region_lo"),
        ('time_step = "2.5e-5 s"', 'time_step = "1e-3 s"', "time_step"),
    ]:  # fmt: skip
        bad = tmp_path / "bad.toml"
        text = SHORT.read_text()
        assert old in text
        bad.write_text(text.replace(old, new))
        res = runner.invoke(app, ["screen", str(bad), "--out", str(tmp_path / "o")])
        assert isinstance(res.exception, InputError | ConfigError), res.output
        assert field in str(res.exception), str(res.exception)
        assert not (tmp_path / "o").exists()


def test_bad_input_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SHORT.read_text().replace('web = "1 mm"', 'pitch = "3 mm"'))
    exe = Path(sys.executable).with_name("sonoscreen")
    res = subprocess.run([str(exe), "screen", str(bad)], capture_output=True, text=True,
                         timeout=120)  # fmt: skip
    assert res.returncode == 2, res.stderr
    assert "deck" in res.stderr and "leaves no web" in res.stderr
    assert "Traceback" not in res.stderr


def test_a_relative_feed_stream_is_read_beside_the_case(tmp_path, monkeypatch):
    """``feed.stream = "feed.csv"`` names the table beside the case file, whatever the working
    directory (as ``sonoscreen run``'s ``dem_rates``): a class outside the table's sizes is
    refused naming feed.stream and the table found there, before anything runs."""
    sub = tmp_path / "cases"
    sub.mkdir()
    (sub / "feed.csv").write_text("# top_um = 6000\nsieve_um,mass_t_h,fe_pct\n"
                                  "3000,1.0,40\n0,3.0,50\n")  # fmt: skip
    text = SHORT.read_text().replace('basis = "number"', 'basis = "mass"\nstream = "feed.csv"')
    text = text.replace(", fraction = 0.7 }", " }").replace(", fraction = 0.3 }", " }")
    text = text.replace('lower = "2 mm", upper = "2 mm"', 'lower = "2 mm", upper = "2.5 mm"')
    text = text.replace('lower = "5 mm", upper = "5 mm"', 'lower = "7 mm", upper = "7.5 mm"')
    case = sub / "case.toml"
    case.write_text(text)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    res = runner.invoke(app, ["screen", "../cases/case.toml", "--out", "o"])
    assert isinstance(res.exception, InputError), res.output
    msg = str(res.exception)
    assert msg.startswith("feed.classes[1]") and "feed.stream" in msg, msg
    assert "allowed range [0, 6000] um (../cases/feed.csv)" in msg, msg
    assert not (elsewhere / "o").exists()
