"""A checkout's refdem takes ``refdem.verification`` and ``refdem.paper_figures`` from its own
folders, even where another checkout is installed in editable mode (whose import finder would
otherwise answer for those names, and its tests would read the other checkout's documents)."""

from __future__ import annotations

from pathlib import Path

import refdem
import refdem.paper_figures
import refdem.verification


def test_the_folders_installed_inside_refdem_come_from_the_same_tree_as_refdem():
    root = Path(refdem.__file__).resolve().parent.parent
    for module in (refdem.verification, refdem.paper_figures):
        assert Path(module.__file__).resolve().parent.parent == root, module.__file__
