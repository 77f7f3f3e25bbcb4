"""What ``refdem`` says about itself: ``--version``, ``--help``, the bare command and its errors."""

from __future__ import annotations

import argparse
import re
import shlex
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

from refdem.cli import build_parser, front_door, main

ROOT = Path(__file__).resolve().parent.parent

MARKUP = re.compile(r"``|:[a-z]+:`")
"""reStructuredText that does not belong in a terminal: double backticks and roles like :func:`x`."""


def subcommand_parsers() -> dict[str, argparse.ArgumentParser]:
    """Subcommand name -> its parser, from the ``refdem`` parser."""
    action = next(action for action in build_parser()._actions if isinstance(action, argparse._SubParsersAction))
    return dict(action.choices)


def run_main(arguments: list[str], capsys) -> tuple[int, str, str]:
    """``main(arguments)`` as the console script runs it: (exit status, stdout, stderr)."""
    try:
        status = main(arguments)
    except SystemExit as exit:
        status = exit.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def run_console(arguments: list[str]) -> subprocess.CompletedProcess:
    """``refdem ARGUMENTS`` in a new Python process, as the console script calls it."""
    code = f"import sys; from refdem.cli import main; sys.exit(main({arguments!r}))"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)


def test_version_prints_the_name_and_the_version_and_exits_0():
    finished = run_console(["--version"])
    assert finished.returncode == 0, finished.stderr
    assert finished.stdout == f"refdem {front_door.refdem_version()}\n"
    assert re.fullmatch(r"refdem \d+\.\d+\S*\n", finished.stdout)


def test_version_falls_back_to_pyproject_when_refdem_is_not_installed(monkeypatch):
    def not_installed(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(front_door.metadata, "version", not_installed)
    pyproject = (ROOT / "pyproject.toml").read_text()
    expected = re.search(r'^version = "([^"]+)"', pyproject, flags=re.MULTILINE).group(1)
    assert front_door.refdem_version() == expected


def test_version_without_a_readable_pyproject_is_unknown(tmp_path):
    assert front_door._source_tree_version(tmp_path / "pyproject.toml") == "unknown"
    (tmp_path / "pyproject.toml").write_text("[project]\nname = 'refdem'\n")
    assert front_door._source_tree_version(tmp_path / "pyproject.toml") == "unknown"


def test_help_is_plain_text(capsys):
    status, out, _ = run_main(["--help"], capsys)
    assert status == 0
    assert not MARKUP.search(out), MARKUP.search(out).group(0)
    assert out.count("\n\n") >= 2, "description, options and examples are separate paragraphs"


@pytest.mark.parametrize("command", sorted(subcommand_parsers()))
def test_help_of_every_subcommand_is_plain_text(command, capsys):
    status, out, _ = run_main([command, "--help"], capsys)
    assert status == 0
    assert not MARKUP.search(out), MARKUP.search(out).group(0)


def test_help_shows_an_example_of_every_subcommand(capsys):
    _, out, _ = run_main(["--help"], capsys)
    examples = out[out.index("examples"):]
    for command in subcommand_parsers():
        assert re.search(rf"^  refdem {command} ", examples, flags=re.MULTILINE), f"no example of {command}"


@pytest.mark.parametrize("command", sorted(subcommand_parsers()))
def test_help_of_every_subcommand_ends_with_examples(command, capsys):
    _, out, _ = run_main([command, "--help"], capsys)
    assert "\nexamples:\n" in out, f"refdem {command} --help has no examples"
    examples = out[out.index("\nexamples:\n"):]
    assert re.search(rf"^  refdem {command} ", examples, flags=re.MULTILINE)


def test_every_subcommand_has_examples_and_every_example_parses():
    assert set(front_door.EXAMPLES) == set(subcommand_parsers())
    parser = build_parser()
    for command, examples in front_door.EXAMPLES.items():
        assert examples, command
        for command_line, purpose in examples:
            words = shlex.split(command_line)
            assert words[:2] == ["refdem", command] and purpose
            assert parser.parse_args(words[1:]).command == command


def test_bare_refdem_prints_the_help_and_exits_2():
    finished = run_console([])
    assert finished.returncode == 2
    assert finished.stderr.startswith("usage: refdem")
    assert "examples" in finished.stderr and "run" in finished.stderr


def test_bare_refdem_from_main(capsys):
    status, out, err = run_main([], capsys)
    assert status == 2 and out == ""
    assert err.startswith("usage: refdem") and "positional arguments" in err


def test_an_unknown_subcommand_names_the_accepted_ones(capsys):
    status, _, err = run_main(["rnu"], capsys)
    assert status == 2
    assert "invalid choice: 'rnu'" in err
    for command in subcommand_parsers():
        assert f"'{command}'" in err


def test_a_bad_choice_names_the_option_and_the_accepted_values(capsys):
    status, _, err = run_main(["run", "examples/two_squares.toml", "--engine", "fast"], capsys)
    assert status == 2
    assert "argument --engine: invalid choice: 'fast'" in err
    assert "'vectorized'" in err and "'plain'" in err and "'compiled'" in err


@pytest.mark.parametrize("option, value, expected", [
    ("--steps", "many", "argument --steps: must be a positive integer, got 'many'"),
    ("--steps", "0", "argument --steps: must be a positive integer, got '0'"),
    ("--until", "soon", "argument --until: must be a positive number, got 'soon'"),
    ("--until", "nan", "argument --until: must be a positive number, got 'nan'"),
    ("--vtk-every", "-5", "argument --vtk-every: must be a positive integer, got '-5'"),
])
def test_a_bad_number_names_the_option_and_what_it_takes(option, value, expected, capsys):
    status, _, err = run_main(["run", "examples/two_squares.toml", option, value], capsys)
    assert status == 2
    assert expected in err
