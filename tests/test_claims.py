"""The numbers of the documents agree with the committed outputs they report.

Each registered claim (``verification.claims.CLAIMS``: document, block, generator) is one
test: the block in the document must be exactly what the generator renders from the committed
run folders and ``results.json``. A missing document, block or output is a failure, never a
skip. ``python -m verification.claims --write`` rewrites the blocks after new runs.
"""

from __future__ import annotations

import pytest

from refdem.verification import claims


@pytest.mark.parametrize("claim", claims.CLAIMS, ids=lambda claim: f"{claim.document}:{claim.block or 'all'}")
def test_document_block_matches_the_committed_outputs(claim):
    text = (claims.ROOT / claim.document).read_text()
    assert claims.current_block(text, claim.block) == claim.generator().strip("\n"), (
        f"{claim.document} [{claim.block or 'whole document'}] disagrees with the committed outputs; "
        "rerun `python -m verification.claims --write` after checking the new numbers")


def test_every_registered_block_has_its_markers():
    for claim in claims.CLAIMS:
        if claim.block is not None:
            text = (claims.ROOT / claim.document).read_text()
            claims.current_block(text, claim.block)


def test_a_changed_number_is_detected():
    claim = next(claim for claim in claims.CLAIMS if claim.block == "protocols")
    text = (claims.ROOT / claim.document).read_text()
    block = claims.current_block(text, claim.block)
    changed = block.replace("runs finished", "runs finished (edited)", 1)
    assert changed != block
    assert claims.current_block(claims.replaced(text, claim.block, changed), claim.block) != claim.generator()
