"""How every function of the compiled engine is compiled: :func:`compiled`, one set of options.

``compiled`` is numba's ``njit`` with

* ``cache=True``: the machine code is kept on disk and loaded by later processes
  (:mod:`refdem.compiled.machine_code` discards it when a source changed);
* ``error_model="numpy"``: a floating-point division follows IEEE 754, as in numpy and so in
  the vectorised engine (x/0 gives ±inf or NaN), instead of numba's default Python error
  model, which tests every divisor and raises ``ZeroDivisionError``. No division of the
  engine has a zero divisor in a valid state, and a non-finite value that one would give
  stops the run at the state check of every step (``docs/scene-format.md#refusals``).
  Every result is the same bit for bit; the Python model's tests made the world geometry of
  a step 2.1 × (dodecagons) and 4.0 × (four-monomer clusters) slower (``docs/engines.md``).

Use it as ``@compiled``, ``@compiled(inline="always")`` or ``compiled(function)``.

``compiled_without_reference_counts`` is ``compiled`` without numba's reference counting of
arrays (its private ``_nrt=False``), for a loop that allocates nothing and only reads and
writes arrays its caller owns. numba counts every binding of an array: each call of an
inlined helper binds its array arguments again, which costs an atomic increment and
decrement of each array's count, and its pruning pass removes such pairs only in
straight-line code. In the overlap loop these two instructions took about 30 % of the time
(``perf``; the loop calls a dozen inlined helpers per pair). The machine code of the
arithmetic is the same, so is every result, bit for bit (``docs/engines.md``). A function
compiled this way must not allocate (numba refuses to compile ``np.empty`` there); the
non-inlined functions it calls are compiled on their own, with their counts.
"""

from __future__ import annotations

import functools

from numba import njit

compiled = functools.partial(njit, cache=True, error_model="numpy")
compiled_without_reference_counts = functools.partial(njit, cache=True, error_model="numpy", _nrt=False)
