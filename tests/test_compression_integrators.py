"""One prepared packing compressed with several integrators (paper_figures/compression_integrators.py)."""

from refdem.biaxial.cell import BiaxialCell
from refdem.paper_figures import compression_integrators
from refdem.biaxial.summary import read_summary
from test_sweep import TINY


def test_one_preparation_is_compressed_with_each_integrator_and_not_redone(tmp_path):
    base = BiaxialCell(**TINY)
    settings = ((3, 0.1), (5, 0.05))
    results = compression_integrators.run(tmp_path, base=base, settings=settings)
    summaries = {setting: read_summary(tmp_path / "runs" / compression_integrators.run_name(*setting))
                 for setting in settings}
    assert {setting: summary["cell"]["gear_values"] for setting, summary in summaries.items()} == {
        (3, 0.1): 3, (5, 0.05): 5}
    # the 5-value compression takes twice the steps of the same strain at half the time step
    assert abs(summaries[(5, 0.05)]["compression"]["steps"] - 2 * summaries[(3, 0.1)]["compression"]["steps"]) <= 2
    text = results.read_text()
    assert "| 3 | T/10 |" in text and "| 5 | T/20 | " in text and "+0.0 %" in text  # the reference row
    csv = tmp_path / "runs" / "gear5-T20" / "compression" / "timeseries.csv"
    before = csv.stat().st_mtime_ns
    compression_integrators.run(tmp_path, base=base, settings=settings)
    assert csv.stat().st_mtime_ns == before
