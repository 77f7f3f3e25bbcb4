"""The quick verification suite (``refdem verify --quick``): one test per check.

Each check module is run once (module-scoped fixture, results cached by module name) and every
result it returns is a separate test, so that a failure names the check and its numbers.
The tolerances live in the check modules, each with its one-line reason.
"""

from __future__ import annotations

import pytest

from refdem.verification.suite import CHECKS, run_check

_CACHE: dict[str, list] = {}


def _results(module: str, out_dir):
    if module not in _CACHE:
        _CACHE[module] = run_check(module, "quick", out_dir)
    return _CACHE[module]


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("verification")


@pytest.mark.parametrize("module", CHECKS)
def test_check_module(module, report_dir):
    results = _results(module, report_dir)
    assert results, f"{module} returned no results"
    failed = [result for result in results if not result.passed]
    message = "; ".join(
        f"{result.name}: measured {result.measured:.6g} vs expected {result.expected:.6g} "
        f"({result.comparison}, tolerance {result.tolerance:.3g}: {result.tolerance_reason}) "
        f"{result.details.get('error', '')}"
        for result in failed
    )
    assert not failed, message


def test_results_carry_reasons(report_dir):
    for module in CHECKS:
        for result in _results(module, report_dir):
            assert result.tolerance_reason.strip(), f"{result.name} has no tolerance reason"
