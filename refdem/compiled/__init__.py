"""The compiled engine (numba): the same model as the plain and vectorised engines.

:mod:`~refdem.compiled.overlap` the one-pair overlap, :mod:`~refdem.compiled.broad_phase`
the cell-list candidate pairs, :mod:`~refdem.compiled.law` the contact law of
:mod:`refdem.contact` compiled and applied, :mod:`~refdem.compiled.step` the whole step, and
:mod:`~refdem.compiled.engine` the Python side used by :class:`refdem.simulation.Simulation`
with ``engine="compiled"``, :mod:`~refdem.compiled.machine_code` the guard that discards
cached machine code made from other sources, and :mod:`~refdem.compiled.jit` the options
every function of the engine is compiled with.
"""

import os

# Threads that wait between two steps sleep instead of spinning (GNU OpenMP spins by default,
# which burns a core that other runs of a sweep, or other jobs, need). Set before numba
# starts its threads; a value the user set is kept.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

# before any compiled function loads its cache: a script that imports the overlap or the step
# directly must not run machine code made from older sources
from refdem.compiled.machine_code import discard_stale_machine_code  # noqa: E402

discard_stale_machine_code()
