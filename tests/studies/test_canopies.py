"""The catalog against the paper's size laws (issue 18, item 2): consistent, or explained."""

from __future__ import annotations

import pytest

from chute import api
from chute.catalog import canopies
from chute.cli.main import main
from chute.studies.canopies import SIZE_LAW_TOLERANCE, size_law_check


@pytest.mark.parametrize("canopy", canopies(), ids=lambda c: c.name)
def test_each_canopy_follows_the_size_laws_or_says_why(canopy):
    check = size_law_check(canopy)
    for name in ("sigma0", "k"):
        assert canopy.provenance.get(name), f"{canopy.name}: no provenance for {name}"
    if canopy.t_ep_s is not None:
        assert canopy.provenance.get("t_ep")
    close = abs(check.a_max_reference_g - check.a_max_size_laws_g) <= (
        SIZE_LAW_TOLERANCE * check.a_max_size_laws_g
    )
    if close:
        assert check.note.startswith(("follows", "the reference"))
    else:
        # a difference names the inputs that are not the size laws' and where they come from
        assert "than the size laws predict" in check.note
        assert "paper" in check.note or "assumed" in check.note


def test_the_sabre_120_is_explained_by_its_sigma0():
    check = size_law_check(next(c for c in canopies() if c.name == "Sabre 120"))
    assert check.a_max_reference_g < check.a_max_size_laws_g  # the softer opening of the issue
    assert check.note.startswith("opens softer") and "Sigma0 20 ft^2" in check.note
    assert "16 ft^2" in check.note and "K " not in check.note and "t_ep" not in check.note


def test_canopies_json_and_table_show_both_a_max(capsys):
    rows = api.canopies().to_dict()["canopies"]
    assert all(
        {"a_max_reference_g", "a_max_size_laws_g", "size_laws_note"} <= r.keys() for r in rows
    )
    sabre = next(r for r in rows if r["name"] == "Sabre 150")
    assert sabre["a_max_reference_g"] == pytest.approx(4.646, abs=5e-4)
    assert main(["canopies"]) == 0
    out = capsys.readouterr().out
    assert "size laws [g]" in out and "Sabre 120: opens softer" in out


def test_canopies_help_has_a_description(capsys):
    assert main(["canopies", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "reference deployment" in out and "size laws predict" in out


def test_the_catalog_imports_nothing_that_simulates():
    """The size-law checks simulate, so they live above the catalog (chute.studies.canopies);
    the catalog keeps no alias to them (an alias would import the studies layer: issue 29's
    layering wins over the one-release alias here)."""
    import chute.catalog

    for name in ("size_law_check", "SIZE_LAW_TOLERANCE"):
        assert not hasattr(chute.catalog, name)


def test_the_plain_catalog_has_no_checks_and_the_checked_one_is_the_api_result():
    from chute.catalog import catalog
    from chute.studies.canopies import checked_catalog

    plain = catalog()
    assert plain.checks == () and [c.name for c in plain.canopies] == [c.name for c in canopies()]
    checked = checked_catalog()
    assert [c.name for c in checked.checks] == [c.name for c in canopies()]
    assert checked.to_dict() == api.canopies().to_dict()
