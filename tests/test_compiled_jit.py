"""The overlap loop runs without numba's reference counts, and so without their atomic
instructions (``refdem.compiled.jit``)."""

from __future__ import annotations

import re

import numpy as np

from refdem.compiled.broad_phase import bounding_boxes
from refdem.compiled.jit import compiled, compiled_without_reference_counts
from refdem.compiled.overlap import HINT_FIELDS, RESULT_FIELDS, bounding_discs, overlap_range, work_buffer
from refdem.compiled.step import advance


def reference_count_calls(options) -> tuple[int, float]:
    """Calls of ``NRT_incref``/``NRT_decref`` in the body of :func:`overlap_range` compiled
    afresh with ``options``, and the area it gives for two unit squares offset by half a side."""
    function = options(cache=False)(overlap_range.py_func)
    x = np.array([[0.0, 1.0, 1.0, 0.0], [0.5, 1.5, 1.5, 0.5]])
    y = np.array([[0.0, 0.0, 1.0, 1.0], [0.5, 0.5, 1.5, 1.5]])
    count = np.array([4, 4])
    lower, upper = bounding_boxes(x, y, count)
    centre, radius = bounding_discs(x, y, count)
    rows = np.zeros((1, RESULT_FIELDS))
    function(x, y, lower, upper, count, np.array([0]), np.array([1]), False, centre, radius, rows,
             np.zeros(1, dtype=np.bool_), np.full((1, HINT_FIELDS), -1), work_buffer(4), 0, 1)
    module = function.inspect_llvm(function.signatures[0])
    body = re.search(r"^define[^\n]*@_ZN6refdem8compiled7overlap13overlap_range.*?^}", module, flags=re.S | re.M)
    return len(re.findall(r"call[^\n]*@NRT_(?:incref|decref)", body.group(0))), rows[0, 0]


def test_the_overlap_loop_is_compiled_without_reference_counts_and_they_would_be_there_otherwise():
    assert overlap_range.targetoptions.get("_nrt") is False
    assert advance.targetoptions.get("_nrt", True)  # the step allocates: it keeps them
    without, area = reference_count_calls(compiled_without_reference_counts)
    assert without == 0 and area == 0.25
    counted, area = reference_count_calls(compiled)
    assert counted > 10 and area == 0.25  # the inlined helpers bind the arrays again and again
