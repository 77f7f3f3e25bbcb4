"""Files: atomic writes, CSV time series, npz states, VTK PolyData for ParaView.

Every file is written to a temporary name in the same folder and then renamed over the
target (``os.replace`` is atomic on POSIX), so an interrupted run never leaves a half-written
file and nothing already written is lost.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def write_csv(path: str | Path, rows: list[dict]) -> Path:
    """Write ``rows`` (dicts with the same keys, in order) as CSV with a header, atomically."""
    buffer = io.StringIO()
    if rows:
        writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({key: _csv_value(value) for key, value in row.items()})
    return atomic_write_text(path, buffer.getvalue())


def _csv_value(value):
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, np.integer):
        return int(value)
    return value


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read a CSV written by :func:`write_csv` into columns of floats (or strings)."""
    with open(path, newline="", encoding="utf-8") as stream:
        rows = list(csv.DictReader(stream))
    if not rows:
        return {}
    columns = {}
    for key in rows[0]:
        values = [row[key] for row in rows]
        try:
            columns[key] = np.array([float(value) for value in values])
        except ValueError:
            columns[key] = np.array(values)
    return columns


def write_figure_png(path: str | Path, figure, dpi: int = 120, colours: int | None = None) -> Path:
    """Render a matplotlib ``Figure`` to PNG at ``path``, atomically (no pyplot state needed).

    Log axes are labelled at the powers of ten only (:func:`refdem.log_axes.label_decades`).
    ``colours``: quantise to a palette of this many colours (a picture of many polygons then
    takes a third of the bytes).
    """
    from refdem.log_axes import label_decades

    for axes in figure.axes:
        label_decades(axes)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    if colours is not None:
        from PIL import Image

        buffer.seek(0)
        quantised = Image.open(buffer).convert("RGB").quantize(colours)
        buffer = io.BytesIO()
        quantised.save(buffer, format="png", optimize=True)
    return atomic_write_bytes(path, buffer.getvalue())


def save_npz(path: str | Path, arrays: dict) -> Path:
    """``numpy.savez`` of ``arrays`` to ``path``, atomically."""
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return atomic_write_bytes(path, buffer.getvalue())


def load_npz(path: str | Path) -> dict:
    """Load an npz file fully into a dict of arrays.

    Raises ValueError naming the file when it is not a readable npz archive (truncated,
    overwritten, or not written by refdem); a missing file raises FileNotFoundError.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise ValueError(f"{path} is not a readable state file ({error})") from None


def write_vtp(path: str | Path, polygons: list[np.ndarray], cell_data: dict[str, np.ndarray] | None = None,
              cell_type: str = "polys") -> Path:
    """Write polygons (or polylines) as VTK XML PolyData (``.vtp``, ASCII) that ParaView opens.

    Parameters
    ----------
    polygons : list of ndarray, each (n_k, 2)
        World vertices of each monomer, or of each line (z = 0 is added).
    cell_data : dict of name -> ndarray (K,) or (K, c)
        Per-cell values (e.g. body index, contact force magnitude; c = 3 for vectors that
        ParaView should treat as such).
    cell_type : {"polys", "lines"}
        Closed polygons or open polylines (e.g. contact segments).
    """
    if cell_type not in ("polys", "lines"):
        raise ValueError(f"cell_type must be 'polys' or 'lines', got {cell_type!r}")
    counts_by_type = {"polys": 0, "lines": 0}
    counts_by_type[cell_type] = len(polygons)
    section = {"polys": "Polys", "lines": "Lines"}[cell_type]
    points = np.concatenate(polygons) if polygons else np.zeros((0, 2))
    counts = np.array([len(polygon) for polygon in polygons], dtype=np.int64)
    offsets = np.cumsum(counts)
    connectivity = np.arange(len(points), dtype=np.int64)
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">',
        "<PolyData>",
        f'<Piece NumberOfPoints="{len(points)}" NumberOfVerts="0" NumberOfLines="{counts_by_type["lines"]}" '
        f'NumberOfStrips="0" NumberOfPolys="{counts_by_type["polys"]}">',
        "<Points>",
        '<DataArray type="Float64" NumberOfComponents="3" format="ascii">',
        " ".join(f"{x!r} {y!r} 0" for x, y in points.tolist()),
        "</DataArray>",
        "</Points>",
        f"<{section}>",
        '<DataArray type="Int64" Name="connectivity" format="ascii">',
        " ".join(map(str, connectivity.tolist())),
        "</DataArray>",
        '<DataArray type="Int64" Name="offsets" format="ascii">',
        " ".join(map(str, offsets.tolist())),
        "</DataArray>",
        f"</{section}>",
    ]
    if cell_data:
        lines.append("<CellData>")
        for name, values in cell_data.items():
            values = np.asarray(values, dtype=float)
            components = 1 if values.ndim == 1 else values.shape[1]
            lines.append(f'<DataArray type="Float64" Name="{name}" NumberOfComponents="{components}" format="ascii">')
            lines.append(" ".join(repr(value) for value in values.ravel().tolist()))
            lines.append("</DataArray>")
        lines.append("</CellData>")
    lines += ["</Piece>", "</PolyData>", "</VTKFile>", ""]
    return atomic_write_text(path, "\n".join(lines))
