"""Every FMU's reference results (reference/<Id>_ref.csv) are what the built FMU gives
over its default experiment: a change of behaviour fails here and shows as a diff after
`python -m uuvtmv.reference_results --update`."""

import os

import numpy as np
import pytest

from uuvtmv import reference_results as rr


@pytest.mark.parametrize("model", rr.MODELS)
def test_reference_results_are_current(model):
    ref, _ = rr.paths(model)
    assert os.path.exists(ref), f"{ref} is missing: run `python -m uuvtmv.reference_results --update`"
    names, rows = rr.regenerate(model)
    old_names, old_rows = rr.read_table(ref)
    assert old_names == names, f"{model}: outputs changed: {sorted(set(names) ^ set(old_names))}"
    assert old_rows.shape == rows.shape, f"{model}: {old_rows.shape} rows x columns, now {rows.shape}"
    close = np.isclose(old_rows, rows, rtol=1e-10, atol=1e-12, equal_nan=True)
    if not close.all():
        r, c = np.argwhere(~close)[0]
        pytest.fail(
            f"{model}: {names[c]} at t = {rows[r, 0]} s is {rows[r, c]!r}, reference {old_rows[r, c]!r} "
            f"({(~close).sum()} values differ); if the change is intended, run "
            "`python -m uuvtmv.reference_results --update` and commit the diff"
        )


def test_the_plant_reference_is_the_papers_separation():
    """The plant's reference run is the paper's k_m = 5 separation: it releases, exits
    and reports Table 5's launch time."""
    names, rows = rr.read_table(rr.paths("UuvTmvSeparation")[0])
    col = {n: rows[:, i] for i, n in enumerate(names)}
    assert col["phase"][-1] == 2
    assert abs(col["t_L"][-1] - rr.PAPER["table5"]["t_L"]) < 0.02 * rr.PAPER["table5"]["t_L"]
