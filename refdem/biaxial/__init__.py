"""The paper's biaxial compression test (paper §3, Fig. 5; docs/biaxial.md).

A cell of particles between a fixed floor, a lid and two side walls under the constant
pressure σ3 (servo of paper eqs. 4–5). :mod:`refdem.biaxial.pipeline` shows the whole
experiment on one page; its stages live in one module each:

- :mod:`~refdem.biaxial.cell`: the cell's parameters, presets and wall layout;
- :mod:`~refdem.biaxial.generation`: the particles;
- :mod:`~refdem.biaxial.preparation`: the preparation protocols, checked against
  :mod:`~refdem.biaxial.criteria`;
- :mod:`~refdem.biaxial.compression`: the compression at constant lid speed;
- :mod:`~refdem.biaxial.evaluation`: every per-run measure;
- :mod:`~refdem.biaxial.summary`: the run's ``summary.json``.
"""
