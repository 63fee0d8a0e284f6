"""scripts/fidelity.py: every number of both papers the project reproduces holds with its tolerance, and the
generated fidelity.md says so."""
from __future__ import annotations

import pytest
from conftest import script_module

fidelity = script_module("fidelity")


@pytest.fixture(scope="module")
def measured():
    return fidelity.measure(fidelity.Scenarios(dt=0.01))


@pytest.mark.parametrize("k", range(len(fidelity.ROWS)), ids=[f"{r.source}: {r.quantity}" for r in fidelity.ROWS])
def test_each_reproduced_number_holds(measured, k):
    row, value = measured[k]
    assert row.holds(value), f"{row.source}, {row.quantity}: ours {value:g} {row.unit}, paper {row.paper}, " \
                             f"held within {row.within}"


def test_the_table_has_every_row_with_the_command_that_made_it(measured):
    text = fidelity.fidelity_markdown(measured, dt=0.01)
    assert fidelity.COMMAND in text
    rows = [line for line in text.splitlines() if line.startswith("| ") and line.endswith(("| ✓ |", "| ✗ |"))]
    assert len(rows) == len(fidelity.ROWS)
    assert all(line.rstrip().endswith("| ✓ |") for line in rows)
    broken = fidelity.fidelity_markdown([(measured[0][0], 9.0)] + measured[1:], dt=0.01)
    assert "| ✗ |" in broken                                   # a number outside its tolerance shows
