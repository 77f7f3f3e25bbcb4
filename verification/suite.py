"""Run the verification checks and write ``report.md``, ``results.json`` and the figures.

``run_suite("quick", out_dir)`` is the CI variant (a few minutes); ``"full"`` is the committed
report (``docs/verification``), which also runs the accuracy-cost study
(:mod:`refdem.verification.accuracy_cost`).
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import platform
import time
import traceback
from pathlib import Path

from refdem.io import atomic_write_text
from refdem.verification import core

CHECKS = (
    "contact_time",
    "restitution",
    "energy_balance",
    "sound_speed",
    "sound_packing",
    "composite_vs_solid",
    "friction",
    "integrator_order",
    "stress_agreement",
)
"""Check modules in report order; each has ``run(mode, out_dir, engine) -> list[CheckResult]``.
A module that does not exist is listed in the report as missing, never as passed."""


def run_check(name: str, mode: str, out_dir, engine: str = core.DEFAULT_ENGINE) -> list[core.CheckResult]:
    """Run one check module; an exception becomes a failed result naming it."""
    start = time.perf_counter()
    try:
        module = importlib.import_module(f"refdem.verification.{name}")
    except ModuleNotFoundError as error:
        if error.name != f"refdem.verification.{name}":
            raise
        return [core.make_result(f"{name}.missing", float("nan"), 0.0, 0.0, "check module missing", "abs",
                                 {"error": str(error)})]
    try:
        return list(module.run(mode, out_dir, engine))
    except Exception as error:  # a crashing check is a failing check, reported with its traceback
        return [core.make_result(f"{name}.error", float("nan"), 0.0, 0.0, "the check raised", "abs",
                                 {"error": f"{type(error).__name__}: {error}", "traceback": traceback.format_exc()},
                                 seconds=time.perf_counter() - start)]


def run_suite(mode: str, out_dir, engine: str = core.DEFAULT_ENGINE, checks=CHECKS,
              progress=None) -> list[core.CheckResult]:
    """Run ``checks`` in ``mode`` ("quick" | "full") and write the report into ``out_dir``.

    Parameters
    ----------
    progress : callable (str) -> None, optional
        Receives one line per finished check (the CLI prints it).

    Returns
    -------
    list of CheckResult
    """
    core.check_mode(mode)
    unknown = [name for name in checks if name not in CHECKS]
    if unknown:
        raise ValueError(f"unknown check {unknown[0]!r} (known: {', '.join(CHECKS)})")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results, timings = [], {}
    for name in checks:
        check_start = time.perf_counter()
        check_results = run_check(name, mode, out_dir, engine)
        timings[name] = time.perf_counter() - check_start
        results.extend(check_results)
        if progress is not None:
            failed = sum(not result.passed for result in check_results)
            progress(f"{name}: {len(check_results) - failed}/{len(check_results)} passed in {timings[name]:.1f} s")
    accuracy_summary = None
    if mode == "full":
        from refdem.verification import accuracy_cost

        accuracy_start = time.perf_counter()
        accuracy_summary = accuracy_cost.run_study(out_dir, engine)
        timings["accuracy_cost"] = time.perf_counter() - accuracy_start
        if progress is not None:
            progress(f"accuracy_cost: {timings['accuracy_cost']:.1f} s")
    total = time.perf_counter() - start
    write_report(results, out_dir, mode, engine, timings, total, accuracy_summary)
    return results


def write_report(results, out_dir, mode, engine, timings, total_seconds, accuracy_summary=None) -> None:
    """``results.json`` (everything) and ``report.md`` (a table per check module, rendered from
    ``results.json`` by :func:`report_markdown`, so that the committed pair always agrees)."""
    out_dir = Path(out_dir)
    payload = {
        "mode": mode, "engine": engine, "total_seconds": total_seconds, "timings": timings,
        "python": platform.python_version(), "machine": platform.machine(),
        "passed": all(result.passed for result in results),
        "accuracy_summary": accuracy_summary,
        "results": [result.as_dict() for result in results],
    }
    text = json.dumps(payload, indent=1, default=str)
    atomic_write_text(out_dir / "results.json", text)
    atomic_write_text(out_dir / "report.md", report_markdown(json.loads(text)))


def report_markdown(payload: dict) -> str:
    """The Markdown report of a ``results.json`` payload."""
    fields = {field.name for field in dataclasses.fields(core.CheckResult)}
    results = [core.CheckResult(**{key: value for key, value in entry.items() if key in fields})
               for entry in payload["results"]]
    mode, engine, timings = payload["mode"], payload["engine"], payload["timings"]
    failed = [result for result in results if not result.passed]
    lines = [
        f"# refdem verification report ({mode})",
        "",
        f"Engine `{engine}`; {len(results) - len(failed)}/{len(results)} checks passed; "
        f"total wall-clock {payload['total_seconds']:.0f} s (Python {payload['python']}).",
        f"Regenerate with `{regenerate_command(mode, engine)}`.",
        "",
        "Per check: the measured error, what the rule allows, and their ratio: allowed / error for "
        "`abs` and `at_most` (how much room the tolerance leaves), measured / required for `at_least` "
        "(orders). A ratio above 10 is explained in the tolerance's reason, which then gives the derived bound "
        "with its numbers. Rows whose ratio reads *precondition* are guards that the thing under test happened "
        "(not tolerances on an error) and have no ratio.",
        "",
    ]
    for module in dict.fromkeys(result.name.split(".")[0] for result in results):
        members = [result for result in results if result.name.split(".")[0] == module]
        lines += [f"## {module} ({timings.get(module, 0.0):.1f} s)", "",
                  "| check | measured | expected | tolerance | rule | error | allowed | ratio | passed | why this tolerance |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for result in members:
            error, allowed, ratio = result.margin()
            lines.append(
                f"| `{result.name}` | {result.measured:.6g} | {result.expected:.6g} | {result.tolerance:.3g} | "
                f"{result.comparison} | {error:.3g} | {allowed:.3g} | {_ratio_text(result, error, ratio)} | "
                f"{'yes' if result.passed else '**NO**'} | {result.tolerance_reason} |")
        figures = dict.fromkeys(path for result in members for path in result.figures)
        for path in figures:
            lines += ["", f"![{module}]({Path(path).name})"]
        errors = [result.details.get("error") for result in members if "error" in result.details]
        for error in errors:
            lines += ["", f"Error: `{error}`"]
        lines.append("")
    if payload.get("accuracy_summary") is not None:
        lines += ["## accuracy cost", "", f"See [accuracy_cost.md](accuracy_cost.md). {payload['accuracy_summary']}", ""]
    return "\n".join(lines)


def regenerate_command(mode: str, engine: str, out: str = "DIR") -> str:
    """The ``refdem verify`` command line that writes a report of ``mode`` with ``engine``."""
    option = "" if engine == core.DEFAULT_ENGINE else f" --engine {engine}"
    return f"refdem verify --{mode}{option} --out {out}"


def _ratio_text(result, error, ratio) -> str:
    """The report's ratio cell: *precondition* for guards, ∞ (error 0) for an exact result."""
    if result.precondition:
        return "*precondition*"
    if error == 0 and ratio == float("inf"):
        return "∞ (error 0)"
    return f"{ratio:.3g}"
