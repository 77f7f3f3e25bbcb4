"""refdem: a validation-first reference DEM for soft convex polygons and their rigid clusters.

Reproduces Matuttis, Nawa, Krengel, "Stress-Strain diagrams for non-convex particles". See
``README.md`` for the quick start and ``docs/`` for the scene format and the verification.
"""

import sys
from importlib.machinery import PathFinder
from pathlib import Path


class _SourceTreeFinder:
    """Finds ``refdem.verification`` and ``refdem.paper_figures`` in a source checkout.

    There the two folders sit beside ``refdem/`` (the repository root on sys.path); installed,
    they are inside the package (pyproject.toml, ``package-dir``), and this finder, which
    answers only for those two names and only beside a ``pyproject.toml``, leaves them to the
    ordinary finders. It comes first: the finder of an editable install of another checkout
    would otherwise give this checkout's refdem that checkout's folders (and documents).
    """

    root = Path(__file__).resolve().parent.parent
    names = {"refdem.verification", "refdem.paper_figures"}

    @classmethod
    def find_spec(cls, fullname, path=None, target=None):
        if fullname not in cls.names or not (cls.root / "pyproject.toml").is_file():
            return None
        return PathFinder.find_spec(fullname, [str(cls.root)])


sys.meta_path.insert(0, _SourceTreeFinder)

from refdem.scene import Scene, SceneError  # noqa: E402
from refdem.simulation import Simulation, SimulationError  # noqa: E402

__all__ = ["Scene", "SceneError", "Simulation", "SimulationError"]
__version__ = "0.1.0"
