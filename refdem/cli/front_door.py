"""What the ``refdem`` command line says about itself: its version, description and examples.

Every subcommand's help ends with :func:`epilog` of its name, and ``refdem --help`` ends with
:func:`overview`, one example per subcommand, both from :data:`EXAMPLES`. Parsers that show
them need ``formatter_class=argparse.RawDescriptionHelpFormatter``, which keeps the example
lines as written.
"""

from __future__ import annotations

import sys
from importlib import metadata
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

DESCRIPTION = (
    "refdem: a validation-first reference DEM for soft convex polygons and their rigid clusters.\n"
    "Run a scene or the paper's biaxial test, check the physics, draw the paper's figures, or\n"
    "check another code against the reference data.\n"
    "\n"
    "Errors in the input (a bad scene, a bad argument) end with a one-line message and exit\n"
    "status 2; an interrupted run ends with exit status 130 after writing a checkpoint."
)
"""The description of ``refdem --help``, plain text."""

EXAMPLES: dict[str, tuple[tuple[str, str], ...]] = {
    "shapes": (
        ("refdem shapes --out figures", "the paper's Fig. 1, 3, 4, 6 equivalents as PNG files"),
    ),
    "run": (
        ("refdem run examples/two_squares.toml --out out", "run a TOML scene (docs/scene-format.md)"),
        ("refdem run examples/pile.toml --out pile --resume", "continue after Ctrl-C or a kill"),
        ("refdem run biaxial --out run-biaxial", "the quick biaxial cell, a few minutes"),
        ("refdem run biaxial --paper --elongation 1.4 --constriction 0.2 --out cell",
         "a variant of the paper's 1400-particle cell"),
    ),
    "verify": (
        ("refdem verify --quick --out verification-report", "the quick suite: report.md, results.json, PNGs"),
        ("refdem verify --full --engine compiled", "the full suite and the accuracy-cost study"),
    ),
    "accuracy": (
        ("refdem accuracy --out accuracy", "error against wall-clock time (accuracy_cost.md)"),
    ),
    "figures": (
        ("refdem figures --quick --out results", "the paper's figures from small cells"),
        ("refdem figures --paper --out docs/results/paper", "results.md and figures from finished runs"),
    ),
    "sweep": (
        ("refdem sweep examples/sweep_protocols.toml --workers 2 --out protocols",
         "the runs of a sweep file on two local processes; the same command resumes"),
        ("refdem sweep examples/sweep_paper.toml --scheduler tcp://HOST:8786 --out paper",
         "the paper campaign on a Dask cluster"),
    ),
    "rerun": (
        ("refdem rerun docs/results/paper/runs/solid-e1.0-isotropic-seed1 --steps 3000",
         "repeat the first 3000 steps of a committed run; exit 1 if a CSV row differs"),
    ),
    "conformance": (
        ("refdem conformance examples.conformance.shapely_overlap:shapely_overlap",
         "check an overlap function against the reference kit"),
        ("refdem conformance examples.conformance.wrong_laws:no_damping_cutoff --report law.json",
         "a deliberately wrong contact law: the table names the cases it fails"),
    ),
}
"""Subcommand -> (command line, what it does) examples, the first of each also in :func:`overview`."""


def epilog(command: str) -> str:
    """The examples shown at the end of ``refdem COMMAND --help``.

    Parameters
    ----------
    command : str
        A key of :data:`EXAMPLES`.

    Returns
    -------
    str
        ``"examples:"``, then per example the command line and, indented below it, what it
        does; as argparse's raw epilog.
    """
    lines = ["examples:"]
    for command_line, purpose in EXAMPLES[command]:
        lines += [f"  {command_line}", f"      {purpose}"]
    return "\n".join(lines)


def overview() -> str:
    """The examples shown at the end of ``refdem --help``: the first example of every subcommand.

    Returns
    -------
    str
        A heading and one command line per subcommand, as argparse's raw epilog.
    """
    lines = ["examples (one per command; 'refdem COMMAND --help' gives its options and more):"]
    lines += [f"  {examples[0][0]}" for examples in EXAMPLES.values()]
    return "\n".join(lines)


def refdem_version() -> str:
    """The version of refdem: of the installed distribution, else of the source tree's pyproject.toml.

    Returns
    -------
    str
        The version, e.g. ``"0.1.0"``; ``"unknown"`` when refdem is neither installed nor in a
        source tree with a readable pyproject.toml.
    """
    try:
        return metadata.version("refdem")
    except metadata.PackageNotFoundError:
        return _source_tree_version(Path(__file__).resolve().parents[2] / "pyproject.toml")


def _source_tree_version(pyproject: Path) -> str:
    """``project.version`` of ``pyproject``, or ``"unknown"`` when it cannot be read."""
    try:
        with pyproject.open("rb") as file:
            return str(tomllib.load(file)["project"]["version"])
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return "unknown"
