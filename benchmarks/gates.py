"""Performance gates: a ratio of two costs measured in one run, checked against a threshold.

A gate never compares an absolute time with a stored one (that depends on the machine and its
load). It times two workloads side by side, alternating them round by round so that both see
the same load of a shared machine, and checks the ratio of their costs: a speed-up must stay
at or above a minimum, a growth factor at or below a maximum. Every gate prints one line::

    [gate] plain/vectorized step, N = 350: ratio 69.3, threshold >= 40: pass

The gate tests of ``benchmarks/`` (``test_gate_*``) use this module; ``.ci/run`` runs them
with ``python -m pytest benchmarks/ -k gate -s``.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass


class GateFailure(AssertionError):
    """A measured ratio is on the wrong side of its threshold."""


@dataclass(frozen=True)
class GateResult:
    """One checked gate.

    Attributes
    ----------
    name : str
        What is compared, e.g. ``"plain/vectorized step, N = 350"``.
    ratio : float
        The measured ratio (numerator cost / denominator cost).
    threshold : float
        The limit it was checked against.
    at_least : bool
        True: the ratio must be ≥ threshold (a speed-up); False: ≤ threshold (a growth factor).
    """

    name: str
    ratio: float
    threshold: float
    at_least: bool

    @property
    def passed(self) -> bool:
        return self.ratio >= self.threshold if self.at_least else self.ratio <= self.threshold

    @property
    def line(self) -> str:
        relation = ">=" if self.at_least else "<="
        verdict = "pass" if self.passed else "FAIL"
        return f"[gate] {self.name}: ratio {self.ratio:.3g}, threshold {relation} {self.threshold:.3g}: {verdict}"


def check(name: str, ratio: float, *, at_least: float | None = None, at_most: float | None = None) -> GateResult:
    """Print the gate's line and raise :class:`GateFailure` if ``ratio`` breaks its threshold.

    Exactly one of ``at_least`` (a speed-up that must not fall) and ``at_most`` (a cost growth
    that must not rise) is given.
    """
    if (at_least is None) == (at_most is None):
        raise ValueError("give exactly one of at_least and at_most")
    result = GateResult(name, float(ratio), float(at_least if at_most is None else at_most), at_most is None)
    print(result.line)
    if not result.passed:
        raise GateFailure(result.line)
    return result


def alternated_seconds(
    workloads: Mapping[str, Callable[[], object]], rounds: int, warm_calls: int = 1, timed_calls: int = 1,
    clock: Callable[[], float] = time.process_time,
) -> dict[str, list[float]]:
    """Per-round seconds of one call of each workload, by ``clock``.

    Every round calls each workload in turn ``warm_calls`` times untimed, then ``timed_calls``
    times timed, and keeps the fastest timed call of the round. The workloads of one round run
    within a short time of each other, so they see nearly the same load; the warm calls let a
    small workload recover its caches after a large one ran just before it. The default clock
    is the CPU time of this process, which leaves out the time the process waits while other
    jobs have the cores (wall-clock time would inflate a long call, which is preempted more
    often, more than a short one); what load still changes, the caches and memory bandwidth
    shared with other jobs, the alternation gives to both sides.

    Returns
    -------
    dict
        Same keys as ``workloads``: a list of ``rounds`` seconds each, in round order.
    """
    samples: dict[str, list[float]] = {key: [] for key in workloads}
    for _ in range(rounds):
        for key, workload in workloads.items():
            for _ in range(warm_calls):
                workload()
            fastest = float("inf")
            for _ in range(timed_calls):
                start = clock()
                workload()
                fastest = min(fastest, clock() - start)
            samples[key].append(fastest)
    return samples


def paired_ratio(samples: Mapping[str, list[float]], numerator: str, denominator: str) -> float:
    """Median over the rounds of ``samples[numerator][i] / samples[denominator][i]``.

    Pairing by round divides costs measured under the same load; the median discards the
    rounds in which another job's burst hit only one side.
    """
    return statistics.median(top / bottom for top, bottom in zip(samples[numerator], samples[denominator]))

