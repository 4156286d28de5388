"""The command line: --version, a help that loads no command, and usage errors that name the command."""

from __future__ import annotations

import subprocess
import sys

from pipeline import __version__
from pipeline.cli import main
from pipeline.commands import COMMANDS


def test_version_prints_the_package_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"pickdemo {__version__}"


def test_the_top_level_help_lists_every_command_and_imports_none():
    code = (
        "import sys; from pipeline.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "loaded = [m for m in sys.modules if m.startswith('pipeline.commands.') or m in ('trimesh', 'pybullet', 'matplotlib')]\n"
        "print('LOADED', loaded)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "LOADED []" in out
    for name in COMMANDS:
        assert name in out


def test_a_misspelled_option_is_named_with_the_command_and_a_suggestion(capsys):
    assert main(["bench", "--trails", "3"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "pickdemo bench: error: unrecognized arguments: --trails 3 (did you mean --trials?)"


def test_run_prints_its_result_on_stdout_and_where_it_went_on_stderr(tmp_path, capsys):
    assert main(["run", "--object", "pliers", "--seed", "3", "--out", str(tmp_path)]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("pliers seed 3: SUCCESS") and "place error" in out
    assert "logs: " in err and "SUCCESS" not in err


def test_the_help_names_the_setting_by_its_key(capsys):
    try:
        main(["run", "--help"])
    except SystemExit:
        pass
    text = " ".join(capsys.readouterr().out.split())
    assert "--set detector.grade_deg=10" in text and "detector.grade=" not in text


def test_objects_list_says_what_a_dash_means(tmp_path, capsys, monkeypatch):
    from pipeline.objects import catalog

    monkeypatch.setattr(catalog, "build_dir", lambda: tmp_path / "empty_cache")
    assert main(["objects", "list"]) == 0
    assert "-: not built yet" in capsys.readouterr().out
