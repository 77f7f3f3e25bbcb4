"""The compiled engine's cache is discarded when any source of its machine code changes."""

from pathlib import Path
from types import SimpleNamespace

from refdem import contact
from refdem.compiled import law, machine_code, step


def fake_dispatcher(directory, name):
    cache = SimpleNamespace(_cache_path=str(directory), _cache_file=SimpleNamespace(_index_name=name))
    return SimpleNamespace(_cache=cache)


def test_the_step_and_the_law_of_contact_py_are_among_the_cached_functions():
    found = machine_code.dispatchers()
    assert step.advance in found and step.evaluate in found and law.contact_forces in found
    assert law.elastic_force in found  # compiled from refdem/contact.py
    assert any(module is contact for module in machine_code._SOURCES)


def test_a_changed_digest_discards_every_index_once(tmp_path, monkeypatch):
    indexes = [tmp_path / "step.advance-1.py311.nbi", tmp_path / "contact.elastic_force-2.py311.nbi"]
    for index in indexes:
        index.write_text("cached")
    monkeypatch.setattr(machine_code, "dispatchers",
                        lambda: [fake_dispatcher(tmp_path, index.name) for index in indexes])
    marker = tmp_path / "digest"
    monkeypatch.setattr(machine_code, "marker_path", lambda: marker)
    marker.write_text("the digest of other sources")
    assert machine_code.discard_stale_machine_code()
    assert not any(index.exists() for index in indexes)
    assert marker.read_text() == machine_code.sources_digest()
    indexes[0].write_text("compiled again")
    assert not machine_code.discard_stale_machine_code()  # same sources: the cache is kept
    assert indexes[0].exists()


def test_importing_any_compiled_module_discards_machine_code_of_other_sources(tmp_path):
    """The guard runs on ``import refdem.compiled.overlap`` too, not only with the engine, so
    that a script calling the overlap or the step directly cannot load stale machine code."""
    import os
    import subprocess
    import sys

    environment = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    where = ("from refdem.compiled import machine_code, step; "
             "print(machine_code.marker_path()); print(step.overlap_candidates._cache._cache_file._index_path)")
    marker, index = subprocess.run([sys.executable, "-c", where], env=environment, capture_output=True, text=True,
                                   check=True).stdout.split()
    marker, index = Path(marker), Path(index)
    assert marker.read_text() == machine_code.sources_digest()  # written by the first import
    index.write_text("machine code of other sources")
    marker.write_text("the digest of other sources")
    subprocess.run([sys.executable, "-c", "import refdem.compiled.overlap"], env=environment, check=True)
    assert not index.exists()
    assert marker.read_text() == machine_code.sources_digest()
