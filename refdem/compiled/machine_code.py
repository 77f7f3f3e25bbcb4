"""The compiled engine's on-disk machine code: discarded when any of its sources changed.

numba's cache (``cache=True``) checks only the file of the function it compiled. The step of
:mod:`refdem.compiled.step` links in the overlap, the broad phase and the contact law of
other files, and compile-time constants of :mod:`refdem.geometry`; a change there alone
would leave the step's cached machine code stale, silently running the old law. So the
digest of every source the machine code is made from is kept next to the cache, and when it
differs, every cached function of the engine is compiled again. The check runs when
:mod:`refdem.compiled` is imported, before any compiled function can load its cache.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from numba.core.registry import CPUDispatcher

from refdem import contact, geometry
from refdem.compiled import broad_phase, jit, law, overlap, step, validation

_MODULES = (overlap, broad_phase, law, step, validation)
_SOURCES = (jit, overlap, broad_phase, law, step, contact, geometry)
_DIGEST_NAME = "refdem-compiled-sources.sha256"


def dispatchers() -> list[CPUDispatcher]:
    """Every compiled function of the engine (those of :mod:`refdem.contact` via the law)."""
    found = {}
    for module in _MODULES:
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher):
                found[id(value)] = value
    return list(found.values())


def marker_path() -> Path:
    """The file that holds the digest of the sources the cached machine code was made from."""
    return Path(step.advance._cache._cache_path) / _DIGEST_NAME


@functools.cache
def sources_digest() -> str:
    """SHA-256 of the source files the machine code is compiled from, read once per process
    (at import, by :func:`discard_stale_machine_code`): the sources this process compiles,
    even if the files change while it runs."""
    digest = hashlib.sha256()
    for module in _SOURCES:
        digest.update(Path(module.__file__).read_bytes())
    return digest.hexdigest()


def discard_stale_machine_code() -> bool:
    """Remove the cache index of every engine function when the sources changed.

    Returns whether anything was discarded. A cache directory that cannot be written is
    left alone (numba then compiles in memory, as it does without a cache).
    """
    marker = marker_path()
    digest = sources_digest()
    try:
        if marker.read_text() == digest:
            return False
    except OSError:
        pass
    discarded = False
    for dispatcher in dispatchers():
        index = Path(dispatcher._cache._cache_path) / dispatcher._cache._cache_file._index_name
        try:
            index.unlink()
            discarded = True
        except FileNotFoundError:
            pass
        except OSError:
            return False
    try:
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(digest)
    except OSError:
        pass
    return discarded
