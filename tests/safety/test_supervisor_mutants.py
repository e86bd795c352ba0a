"""Mutation test (slow): the model check must kill every one-line mutant of the supervisor.

Each mutant of ``supervisor_mutants.MUTANTS`` changes behavior; the reduced model check must
find a property violation, with its shortest input sequence, for every one of them. The score
(killed / total) is in docs/supervisor.md.
"""

from __future__ import annotations

import pytest

from .model_check import Violation, model_check
from .supervisor_mutants import MUTANTS, Mutant, mutant, mutated_source


def test_every_mutant_applies_to_the_current_source() -> None:
    for m in MUTANTS:
        assert mutated_source(m) != mutated_source.__globals__["SOURCE_PATH"].read_text()


@pytest.mark.slow
@pytest.mark.parametrize("m", MUTANTS, ids=[m.name for m in MUTANTS])
def test_model_check_kills_the_mutant(m: Mutant) -> None:
    module = mutant(m)
    with pytest.raises(Violation) as caught:
        model_check(module.SafetySupervisor, reduced=True)
    assert "shortest input sequence" in str(caught.value)
