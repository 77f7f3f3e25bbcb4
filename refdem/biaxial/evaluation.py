"""Every per-run measure of a biaxial run, from its records (docs/biaxial.md §5).

- :func:`packing_record`: the prepared packing as the compression's first sample shows it;
- :func:`run_measures`: the strength measures of the compression
  (:func:`refdem.metrics.compression_measures`: peak and residual deviator q, peak σ1,
  friction angle, stiffness, strains at the peak and at the minimal volume, σ3 statistics).

Every table of the project (README, ``docs/results/``) takes its measures from here and says
which one it shows: :data:`STRENGTHS` names the two strengths a verdict is decided on.
"""

from __future__ import annotations

from refdem.metrics import Measures, compression_measures

STRENGTHS = {
    "peak_deviator": "peak q",
    "residual_deviator": "residual q (mean over 7–10 % strain)",
}
"""The strength measures of the verdicts: field of :class:`refdem.metrics.Measures` -> name."""

PACKING_COLUMNS = {
    "packing_fraction": None,
    "coordination": "Z",
    "mechanical_coordination": "Z_m",
    "rattler_fraction": "rattler_fraction",
    "orientation_order": "orientation_order",
    "fabric_a": "fabric_a",
    "fabric_direction": "fabric_direction",
    "aspect": None,
    "sigma1": "sigma1",
    "sigma3_left": "sigma3_left",
    "sigma3_right": "sigma3_right",
    "rms_speed": "rms_speed",
    "unbalanced_force": "unbalanced_force",
}
"""The fields of a packing record and the compression CSV column each is read from."""


def packing_record(first_row: dict, solid_area: float) -> dict:
    """The prepared packing as the compression's first CSV row ``first_row`` (step 0) shows
    it: packing fraction (particle area / cell area), coordination Z (particle–particle
    contacts per particle), mechanical coordination Z_m and rattler fraction, the orientation
    order ⟨cos 2θ⟩ of the long axes, the contact-normal fabric a and its direction [rad],
    height/width, the wall stresses [N/m], rms speed [m/s] and unbalanced-force ratio."""
    record = {name: float(first_row[column]) for name, column in PACKING_COLUMNS.items() if column is not None}
    record["packing_fraction"] = solid_area / float(first_row["volume"])
    record["aspect"] = float(first_row["height"]) / float(first_row["width"])
    return {name: record[name] for name in PACKING_COLUMNS}


def run_measures(columns: dict, solid_area: float) -> Measures:
    """The measures of one compression from its CSV ``columns`` (first row: the prepared
    packing)."""
    prepared_volume = float(columns["volume"][0])
    return compression_measures(columns, solid_area, prepared_volume, float(columns["Z"][0]))


def first_row(columns: dict) -> dict:
    """The first sample of CSV ``columns`` as a row."""
    return {key: values[0] for key, values in columns.items()}
