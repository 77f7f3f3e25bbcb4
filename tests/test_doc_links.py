"""Every relative link of README.md and of the documents under docs/ leads to a file that exists.

Links are markdown links ``[text](path)`` and images ``![text](path)``, outside code blocks
and code spans. Addresses with a scheme (``https:``, ``mailto:``) and pure anchors (``#...``)
are not checked; a ``#anchor`` after a path is dropped and the path checked. A path is
relative to the document that holds it; one that starts with ``/`` is relative to the
repository root, as GitHub reads it.
"""

from __future__ import annotations

import re
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parent.parent

FENCE = re.compile(r"^ {0,3}(```+|~~~+).*?^ {0,3}\1[ \t]*$", re.MULTILINE | re.DOTALL)
"""A fenced code block (its opening fence, up to the same fence closing it)."""
CODE_SPAN = re.compile(r"(`+)(?!`)(?:(?!\n[ \t]*\n).)+?(?<!`)\1(?!`)", re.DOTALL)
"""An inline code span: a run of backticks, its text (within one paragraph), the same run."""
LINK = re.compile(r"!?\[(?:[^\[\]\n]|\[[^\[\]\n]*\])*\]\(\s*(<[^>\n]*>|[^)\s]+)(?:\s+(?:\"[^\"]*\"|'[^']*'))?\s*\)")
"""A markdown link or image with its destination (group 1; angle brackets allowed) and an optional title."""
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def documents() -> list[Path]:
    """README.md and every markdown file under docs/."""
    return [ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))


def relative_links(text: str) -> list[tuple[int, str]]:
    """(line number, destination) of every relative link of a markdown text.

    Parameters
    ----------
    text : str
        The document.

    Returns
    -------
    list of (int, str)
        Destinations outside code blocks and code spans that have no scheme and are not a
        pure ``#anchor``; as written, anchor included.
    """
    blanked = FENCE.sub(_blank, text)
    spans = [match.span() for match in CODE_SPAN.finditer(blanked)]
    links = []
    for match in LINK.finditer(blanked):
        if any(start <= match.start() < end for start, end in spans):
            continue
        destination = match.group(1).strip("<>")
        if not destination or destination.startswith("#") or SCHEME.match(destination):
            continue
        links.append((blanked.count("\n", 0, match.start()) + 1, destination))
    return links


def _blank(match: re.Match) -> str:
    """The matched text with everything but its line breaks replaced by spaces."""
    return re.sub(r"[^\n]", " ", match.group(0))


def link_target(document: Path, destination: str) -> Path:
    """The file a relative link of ``document`` points to (anchor and query dropped)."""
    path = unquote(destination.split("#", 1)[0].split("?", 1)[0])
    return ROOT / path.lstrip("/") if path.startswith("/") else document.parent / path


@pytest.mark.parametrize("document", documents(), ids=lambda path: str(path.relative_to(ROOT)))
def test_every_relative_link_resolves(document):
    broken = [f"{document.relative_to(ROOT)}:{line}: {destination}"
              for line, destination in relative_links(document.read_text(encoding="utf-8"))
              if not link_target(document, destination).exists()]
    assert not broken, "links to files that do not exist:\n" + "\n".join(broken)


def test_links_are_found_where_they_are_and_only_there(tmp_path):
    text = "\n".join([
        "See [the model](model.md#units), ![a figure](figures/a%20b.png 'title') and [`code`](code.md).",
        "Not checked: [web](https://example.org/x.md), [mail](mailto:someone@example.org), [here](#anchor).",
        "Inside code: `[no](no.md)` and",
        "```markdown",
        "[no](fenced.md)",
        "```",
        "and [root](/README.md) and [brackets](<with space.md>). A lone ` backtick",
        "",
        "does not hide [the next paragraph](next.md) from a ` later one.",
    ])
    assert relative_links(text) == [(1, "model.md#units"), (1, "figures/a%20b.png"), (1, "code.md"),
                                     (7, "/README.md"), (7, "with space.md"), (9, "next.md")]
    document = tmp_path / "docs" / "page.md"
    assert link_target(document, "figures/a%20b.png#x") == tmp_path / "docs" / "figures" / "a b.png"
    assert link_target(document, "/README.md") == ROOT / "README.md"
