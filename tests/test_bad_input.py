"""Every example file, spoiled in every way, is refused with a one-line message and exit status 2.

Each file of ``examples/`` (scenes, the ``[biaxial_cell]`` file, the sweeps) is mutated by
hypothesis: a value of the wrong type, NaN or inf, a negative or zero value where the model
needs a positive one, an unknown key, a truncated file, binary garbage. ``refdem run`` /
``refdem sweep`` runs in-process with the consumers (the runner, the biaxial cell and its
pictures, the sweep pool and its report) replaced by recorders, so that a mutation that slipped through would show as
a call, not as a simulation; a refused file must reach none of them and leave no output folder.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import re
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from refdem import runner
from refdem.cli import biaxial as biaxial_cli
from refdem.cli import figures as figures_cli
from refdem.cli import main
from refdem.scene import read_toml

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EXAMPLE_FILES = sorted(EXAMPLES.glob("*.toml"))

POSITIVE_KEYS = {
    "youngs_modulus", "density", "wall_density", "dt", "dt_fraction", "every", "rectangle", "dodecagon",
    "regular_polygon", "count", "columns", "spacing", "elongation", "base_radius", "particles", "monomers",
    "lid_speed", "side_pressure", "max_strain", "output_every", "max_settle_time",
    "servo_mass_factor", "tangential_stiffness", "damping_cap", "max_overlap_fraction",
}
"""Keys whose values must be positive: zero and negative values are refused."""
NON_NEGATIVE_KEYS = {
    "damping", "friction", "tangential_damping", "duration", "steps", "checkpoint_every", "constriction",
    "seed", "pressure",
}
"""Keys whose values must not be negative (zero allowed)."""
INTEGER_KEYS = {"count", "columns", "seed", "monomers", "every", "checkpoint_every", "steps", "particles",
                "output_every", "gear_values"}
"""Keys whose values must be integers: a value with a fraction is refused."""

QUICK = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def kind_of(path: Path) -> str:
    if path.name.startswith("sweep_"):
        return "sweep"
    return "cell" if "biaxial_cell" in read_toml(path) else "scene"


def command(example: Path, path: Path, out: Path) -> list[str]:
    """The command that runs ``path``, a copy of ``example``, into ``out``."""
    if kind_of(example) == "sweep":
        return ["sweep", str(path), "--out", str(out)]
    return ["run", str(path), "--out", str(out), "--quiet"]


# ------------------------------------------------------------------ writing TOML


def _inline(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_inline(item) for item in value) + "]"
    return "{" + ", ".join(f"{_key(key)} = {_inline(item)}" for key, item in value.items()) + "}"


def _key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def toml_text(document: dict) -> str:
    """TOML of a document: top-level values, then tables, then arrays of tables; deeper
    tables inline."""
    lines, tables = [], []
    for key, value in document.items():
        if isinstance(value, dict) or (isinstance(value, list) and value and all(isinstance(v, dict) for v in value)):
            tables.append((key, value))
        else:
            lines.append(f"{_key(key)} = {_inline(value)}")
    for key, value in tables:
        for table in [value] if isinstance(value, dict) else value:
            lines.append(f"[{_key(key)}]" if isinstance(value, dict) else f"[[{_key(key)}]]")
            lines += [f"{_key(name)} = {_inline(item)}" for name, item in table.items()]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ mutations


def nodes(node, path=()):
    """Every value below ``node`` with its path (keys and list indices), containers included."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, value in items:
        yield path + (key,), value
        yield from nodes(value, path + (key,))


def key_of(path) -> str:
    """The name of the key a value sits under (the last key of its path)."""
    return [step for step in path if isinstance(step, str)][-1]


def with_value(document: dict, path, value) -> dict:
    changed = copy.deepcopy(document)
    node = changed
    for step in path[:-1]:
        node = node[step]
    node[path[-1]] = value
    return changed


def is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


WRONG_TYPES = {
    "number": ["abc", True, [1.0], {"x": 1}],
    "str": [True, [1], {"x": 1}],
    "bool": ["yes", 1, [True]],
    "list": ["abc", 2.0, True],
    "table": ["abc", 2.0, [1.0]],
}
"""Type of a value -> values of other types to put in its place."""


def type_of(value) -> str:
    if isinstance(value, bool):
        return "bool"
    if is_number(value):
        return "number"
    return {str: "str", list: "list", dict: "table"}[type(value)]


# ------------------------------------------------------------------ running


@pytest.fixture
def consumers(monkeypatch):
    """The consumers of a valid file, replaced by recorders: a list of the calls that reached them."""
    calls = []

    def recorder(name, result):
        def record(*args, **kwargs):
            calls.append(name)
            return result(*args, **kwargs)
        return record

    monkeypatch.setattr(runner, "run_with_output", recorder(
        "run_with_output", lambda simulation, out_dir, steps, **kwargs: runner.RunResult(Path(out_dir), [], steps, 0.0)))
    monkeypatch.setattr(biaxial_cli, "run_cell", recorder(
        "run_cell", lambda cell, out_dir, **kwargs: runner.RunResult(Path(out_dir), [], 0, 0.0)))
    monkeypatch.setattr(biaxial_cli, "plot_stress_strain", recorder("plot", lambda csv, png, title: png))
    monkeypatch.setattr(biaxial_cli, "write_run_pictures", recorder("pictures", lambda *args: []))
    monkeypatch.setattr(biaxial_cli, "write_prepared_picture", recorder("prepared picture",
                                                                        lambda *args: Path("prepared.png")))
    monkeypatch.setattr(figures_cli, "run_variants", recorder("run_variants", lambda *args, **kwargs: {}))
    monkeypatch.setattr(figures_cli, "write_sweep_report", recorder("sweep_report", lambda *args: []))
    return calls


def run_file(example: Path, content: bytes, consumers: list) -> tuple[int, str, bool]:
    """Run ``refdem`` on ``content`` written under the example's name; returns the exit
    status, the standard error and whether the output folder exists."""
    consumers.clear()
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / example.name
        path.write_bytes(content)
        out = Path(folder) / "out"
        error = io.StringIO()
        with contextlib.redirect_stderr(error), contextlib.redirect_stdout(io.StringIO()):
            status = main(command(example, path, out))
        return status, error.getvalue(), out.exists()


def assert_refused(example: Path, content: bytes, consumers: list, naming: str | None = None) -> None:
    """Exit status 2, one line ``refdem: error: ...`` (naming ``naming``), nothing run or written."""
    status, error, written = run_file(example, content, consumers)
    message = error.strip()
    assert status == 2, (status, message)
    assert message.startswith("refdem: error: ") and "\n" not in message, message
    assert "Traceback" not in error
    assert not consumers, f"a refused file reached {consumers}"
    assert not written
    if naming is not None:
        assert naming in message, (naming, message)


def document_of(example: Path) -> dict:
    return read_toml(example)


@pytest.fixture(params=EXAMPLE_FILES, ids=lambda path: path.name)
def example(request) -> Path:
    return request.param


def test_every_kind_of_example_file_is_covered():
    assert {kind_of(path) for path in EXAMPLE_FILES} == {"scene", "cell", "sweep"}


def test_the_writer_gives_back_each_example(example):
    assert read_toml_text(toml_text(document_of(example))) == document_of(example)


def read_toml_text(text: str) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "document.toml"
        path.write_text(text)
        return read_toml(path)


def test_each_example_runs_unchanged(example, consumers):
    status, error, _ = run_file(example, toml_text(document_of(example)).encode(), consumers)
    assert status == 0, error
    assert consumers


@QUICK
@given(data=st.data())
def test_a_value_of_the_wrong_type_is_refused(example, consumers, data):
    document = document_of(example)
    path, value = data.draw(st.sampled_from(list(nodes(document))))
    replacement = data.draw(st.sampled_from(WRONG_TYPES[type_of(value)]))
    assert_refused(example, toml_text(with_value(document, path, replacement)).encode(), consumers, key_of(path))


@QUICK
@given(data=st.data())
def test_a_number_with_a_fraction_where_an_integer_belongs_is_refused(example, consumers, data):
    document = document_of(example)
    integers = [(path, value) for path, value in nodes(document) if is_number(value) and key_of(path) in INTEGER_KEYS]
    assert integers, "every example has an integer key"
    path, value = data.draw(st.sampled_from(integers))
    assert_refused(example, toml_text(with_value(document, path, value + 0.5)).encode(), consumers, key_of(path))


@QUICK
@given(data=st.data())
def test_nan_and_inf_are_refused(example, consumers, data):
    document = document_of(example)
    path, _ = data.draw(st.sampled_from([(path, value) for path, value in nodes(document) if is_number(value)]))
    replacement = data.draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    assert_refused(example, toml_text(with_value(document, path, replacement)).encode(), consumers, key_of(path))


@QUICK
@given(data=st.data())
def test_negative_and_zero_values_are_refused_where_the_model_needs_positive_ones(example, consumers, data):
    document = document_of(example)
    signed = [(path, value) for path, value in nodes(document)
              if is_number(value) and key_of(path) in POSITIVE_KEYS | NON_NEGATIVE_KEYS]
    assert signed, "every example has a value that must be positive or non-negative"
    path, value = data.draw(st.sampled_from(signed))
    candidates = [-abs(value) - 1, -1e-9 if isinstance(value, float) else -1]
    if key_of(path) in POSITIVE_KEYS:
        candidates.append(0 if isinstance(value, int) else 0.0)
    replacement = data.draw(st.sampled_from(candidates))
    assert_refused(example, toml_text(with_value(document, path, replacement)).encode(), consumers, key_of(path))


@QUICK
@given(data=st.data())
def test_an_unknown_key_is_refused_and_named(example, consumers, data):
    document = document_of(example)
    tables = [()] + [path for path, value in nodes(document) if isinstance(value, dict)]
    where = data.draw(st.sampled_from(tables))
    key = "unknown_" + data.draw(st.from_regex(r"[a-z]{1,8}", fullmatch=True))
    assert_refused(example, toml_text(with_value(document, where + (key,), 1)).encode(), consumers, key)


@QUICK
@given(data=st.data())
def test_a_file_cut_inside_a_value_is_refused(example, consumers, data):
    text = example.read_bytes()
    assignments = [match.end() for match in re.finditer(rb"^[A-Za-z_]+ *= *", text, flags=re.MULTILINE)]
    cut = data.draw(st.sampled_from(assignments))
    assert_refused(example, text[:cut], consumers)


@QUICK
@given(data=st.data())
def test_a_file_cut_anywhere_is_refused_or_is_a_complete_input(example, consumers, data):
    text = example.read_bytes()
    content = text[:data.draw(st.integers(0, len(text) - 1))]
    status, error, written = run_file(example, content, consumers)
    assert "Traceback" not in error
    if status == 0:
        assert consumers, "a run that succeeds reaches its consumer"
        return
    assert status == 2 and not consumers and not written, (status, error)
    assert error.strip().startswith("refdem: error: ") and "\n" not in error.strip(), error


def test_bodies_set_up_overlapping_are_refused_before_anything_runs(consumers):
    """A file cut before the second square's position puts it on the first (position [0, 0])."""
    example = EXAMPLES / "two_squares.toml"
    text = example.read_bytes()
    assert_refused(example, text[:text.index(b"position = [0.0105")], consumers,
                   "initial state is refused: step 0: runaway overlap between bodies 'left' and 'right'")


@QUICK
@given(garbage=st.binary(min_size=1, max_size=64))
def test_binary_garbage_is_refused(example, consumers, garbage):
    assert_refused(example, garbage, consumers)


@QUICK
@given(data=st.data())
def test_binary_garbage_inside_a_file_is_refused(example, consumers, data):
    text = example.read_bytes()
    where = data.draw(st.integers(0, len(text)))
    garbage = data.draw(st.binary(max_size=16)) + b"\xff" + data.draw(st.binary(max_size=16))
    assert_refused(example, text[:where] + garbage + text[where:], consumers)
