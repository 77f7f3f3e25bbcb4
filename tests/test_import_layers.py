"""The refdem modules import each other in layers: no module imports, even indirectly, itself.

The sources are parsed, not imported. Every ``import refdem...`` and ``from refdem... import``
counts, relative ones resolved, wherever it stands: an import inside a function makes its
module depend on the other as much as one at the top does, only later. The modules are those
of ``refdem/`` and of the folders that pyproject.toml installs inside the refdem namespace
(``[tool.setuptools.package-dir]``: ``verification/`` as ``refdem.verification``,
``paper_figures/`` as ``refdem.paper_figures``).

Above the core (every other module of ``refdem/``, ``refdem.biaxial`` and ``refdem.compiled``
among them) the packages stand in the layers of :data:`LAYERS`, and a module imports only from
its own layer and the layers below it.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent

LAYERS = (
    ("refdem",),
    ("refdem.campaigns",),
    ("refdem.paper_figures", "refdem.verification"),
    ("refdem.cli",),
)
"""Packages from the bottom layer up: the core (every module of no higher layer), the campaign
library, the figure and verification scripts, the command line."""


def package_folders(root: Path = ROOT) -> dict[str, Path]:
    """Package name -> source folder: ``refdem`` and the ``package-dir`` entries of pyproject.toml."""
    with (root / "pyproject.toml").open("rb") as file:
        configuration = tomllib.load(file)
    mapped = configuration.get("tool", {}).get("setuptools", {}).get("package-dir", {})
    folders = {"refdem": root / "refdem"}
    folders.update({name: root / folder for name, folder in mapped.items() if name.startswith("refdem.")})
    return folders


def module_files(folders: dict[str, Path]) -> dict[str, Path]:
    """Dotted module name -> source file of every ``.py`` file in ``folders``.

    A package's ``__init__.py`` is the module of the package's own name.
    """
    modules = {}
    for package, folder in folders.items():
        for path in sorted(folder.rglob("*.py")):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join([package] + parts)] = path
    return modules


def _known_module(name: str, modules: dict[str, Path]) -> str | None:
    """``name`` or its longest prefix that is a module of ``modules``; None outside them."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def imported_modules(module: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The modules of ``modules`` that ``module`` (source ``path``) imports, anywhere in its source.

    Parameters
    ----------
    module : str
        Dotted name of the importing module.
    path : pathlib.Path
        Its source file (a package's ``__init__.py`` resolves relative imports inside it).
    modules : dict of str to pathlib.Path
        Every module considered, from :func:`module_files`.

    Returns
    -------
    set of str
        ``from package import name`` gives ``package.name`` when that is a module, else
        ``package``; ``import a.b.c`` gives the longest of a.b.c, a.b, a that is a module.
    """
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            found.update(_known_module(alias.name, modules) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module
            for alias in node.names:
                submodule = f"{source}.{alias.name}"
                found.add(submodule if submodule in modules else _known_module(source, modules))
    found.discard(None)
    found.discard(module)
    return found


def import_graph(folders: dict[str, Path]) -> dict[str, set[str]]:
    """Module -> the modules it imports, for every module of ``folders``."""
    modules = module_files(folders)
    return {module: imported_modules(module, path, modules) for module, path in modules.items()}


def layer_of(module: str, layers=LAYERS) -> int:
    """Index in ``layers`` of the highest layer holding ``module`` or one of its parent packages."""
    for index in reversed(range(len(layers))):
        if any(module == package or module.startswith(package + ".") for package in layers[index]):
            return index
    raise ValueError(f"{module} is in no layer of {layers}")


def upward_imports(graph: dict[str, set[str]], layers=LAYERS) -> list[str]:
    """Every import of a module of a higher layer than the importing one's.

    Parameters
    ----------
    graph : dict of str to set of str
        Module -> imported modules, from :func:`import_graph`.
    layers : tuple of tuple of str
        Packages from the bottom layer up (:data:`LAYERS`).

    Returns
    -------
    list of str
        ``"importer -> imported"``, sorted; empty when every import points to the importer's
        layer or below.
    """
    return sorted(f"{module} -> {imported}" for module, imports in graph.items() for imported in imports
                  if layer_of(imported, layers) > layer_of(module, layers))


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle ``[a, b, ..., a]`` through every group of modules that import each other.

    Parameters
    ----------
    graph : dict of str to set of str
        Module -> imported modules, from :func:`import_graph`.

    Returns
    -------
    list of list of str
        Empty when the imports form layers. Each strongly connected group of two or more
        modules (Tarjan's algorithm) gives one cycle through its first module in sorted order.
    """
    index: dict[str, int] = {}
    lowest: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[set[str]] = []

    def visit(module: str) -> None:
        index[module] = lowest[module] = len(index)
        stack.append(module)
        on_stack.add(module)
        for imported in sorted(graph.get(module, ())):
            if imported not in index:
                visit(imported)
                lowest[module] = min(lowest[module], lowest[imported])
            elif imported in on_stack:
                lowest[module] = min(lowest[module], index[imported])
        if lowest[module] == index[module]:
            group = set()
            while True:
                member = stack.pop()
                on_stack.discard(member)
                group.add(member)
                if member == module:
                    break
            if len(group) > 1:
                groups.append(group)

    recursion_limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(recursion_limit, 10 * len(graph) + 100))
    try:
        for module in sorted(graph):
            if module not in index:
                visit(module)
    finally:
        sys.setrecursionlimit(recursion_limit)
    return sorted(_cycle_in(group, graph) for group in groups)


def _cycle_in(group: set[str], graph: dict[str, set[str]]) -> list[str]:
    """The shortest cycle through the first module of ``group`` inside ``group`` (breadth first)."""
    start = min(group)
    previous = {start: None}
    frontier = [start]
    while frontier:
        following = []
        for module in frontier:
            for imported in sorted(graph[module] & group):
                if imported == start:
                    path = [module]
                    while previous[path[-1]] is not None:
                        path.append(previous[path[-1]])
                    return path[::-1] + [start]
                if imported not in previous:
                    previous[imported] = module
                    following.append(imported)
        frontier = following
    raise AssertionError(f"{sorted(group)} is not strongly connected")


def test_no_refdem_module_imports_itself_through_others():
    cycles = import_cycles(import_graph(package_folders()))
    assert not cycles, "import cycles among refdem modules:\n" + "\n".join(" -> ".join(cycle) for cycle in cycles)


def test_no_module_imports_a_higher_layer():
    upward = upward_imports(import_graph(package_folders()))
    assert not upward, "imports of a higher layer (LAYERS):\n" + "\n".join(upward)


def test_geometry_is_the_bottom_layer():
    graph = import_graph(package_folders())
    assert graph["refdem.geometry"] == set(), f"refdem.geometry imports {sorted(graph['refdem.geometry'])}"


def test_the_graph_sees_top_level_relative_and_function_level_imports():
    graph = import_graph(package_folders())
    assert "refdem.geometry" in graph["refdem.compiled.overlap"]
    assert "refdem.compiled.overlap" in graph["refdem.overlap_batch"], "the import inside overlap_many"
    assert "refdem.compiled.machine_code" in graph["refdem.compiled"], "a package's __init__.py"
    assert "refdem.verification.suite" in graph, "the folders pyproject.toml installs inside refdem"


def test_a_cycle_through_relative_imports_is_found_and_named(tmp_path):
    package = tmp_path / "refdem"
    (package / "inner").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "bottom.py").write_text("import math\n")
    (package / "low.py").write_text("from . import bottom\n\ndef later():\n    from .inner import high\n")
    (package / "inner" / "__init__.py").write_text("from .high import value\n")
    (package / "inner" / "high.py").write_text("from ..low import later\nfrom refdem.bottom import *\nvalue = 1\n")
    graph = import_graph({"refdem": package})
    assert graph["refdem.low"] == {"refdem.bottom", "refdem.inner.high"}
    assert graph["refdem.inner"] == {"refdem.inner.high"}
    assert graph["refdem.inner.high"] == {"refdem.low", "refdem.bottom"}
    assert import_cycles(graph) == [["refdem.inner.high", "refdem.low", "refdem.inner.high"]]
    (package / "low.py").write_text("from . import bottom\n")
    assert import_cycles(import_graph({"refdem": package})) == []


def test_an_import_of_a_higher_layer_is_found_and_named(tmp_path):
    package = tmp_path / "refdem"
    for folder in ("campaigns", "paper_figures", "verification", "cli"):
        (package / folder).mkdir(parents=True)
        (package / folder / "__init__.py").write_text("")
    (package / "__init__.py").write_text("")
    (package / "core.py").write_text("def later():\n    from refdem.paper_figures import figure\n")
    (package / "campaigns" / "runs.py").write_text("from ..verification import check\nfrom refdem import core\n")
    (package / "paper_figures" / "figure.py").write_text("from refdem.cli import main\nfrom refdem.campaigns import runs\n")
    (package / "verification" / "check.py").write_text("import refdem.cli.main\nfrom ..paper_figures import figure\n")
    (package / "cli" / "main.py").write_text("from refdem.paper_figures import figure\nfrom refdem import core\n")
    assert upward_imports(import_graph({"refdem": package})) == [
        "refdem.campaigns.runs -> refdem.verification.check",
        "refdem.core -> refdem.paper_figures.figure",
        "refdem.paper_figures.figure -> refdem.cli.main",
        "refdem.verification.check -> refdem.cli.main",
    ]
    (package / "core.py").write_text("import math\n")
    (package / "campaigns" / "runs.py").write_text("from refdem import core\n")
    (package / "paper_figures" / "figure.py").write_text("from refdem.campaigns import runs\n")
    (package / "verification" / "check.py").write_text("from ..paper_figures import figure\n")
    assert upward_imports(import_graph({"refdem": package})) == []
