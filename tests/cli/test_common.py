"""Warnings and notes at the level asked (issue 18, items 3 and 4): once, --quiet, options."""

from __future__ import annotations

import json

from chute.cli.common import cli_text
from chute.cli.main import main


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_the_eq3_note_is_printed_once(capsys):
    rc, out, err = run(capsys, "simulate")
    assert rc == 0 and out.startswith("a_max 4.646 g at t_max 0.4562 s")
    assert (out + err).count("Eq. 3 ratio 1.95 (violated)") == 1


def test_an_input_warning_is_printed_once(capsys):
    rc, out, err = run(capsys, "simulate", "--v-ff", "200 m/s")
    assert rc == 0
    warned = [ln.split("warning: ", 1)[1] for ln in err.splitlines() if "warning: " in ln]
    assert warned and all(w not in out for w in warned)  # on stderr, not again as a note


def test_quiet_hides_warnings_and_notes_json_keeps_them(capsys):
    rc, out, err = run(capsys, "simulate", "--quiet", "--v-ff", "200 m/s")
    assert rc == 0 and err == "" and "\nnote:" not in out
    rc, out, err = run(capsys, "simulate", "--quiet", "--json")
    assert rc == 0 and err == ""
    assert any(w.startswith("Eq. 3 ratio") for w in json.loads(out)["warnings"])


def test_every_command_has_quiet(capsys):
    for cmd in ("canopies", "compare", "dispersion", "sweep", "fit", "size-scaling"):
        assert main([cmd, "--help"]) == 0
        assert "--quiet" in capsys.readouterr().out, cmd


def test_notes_spell_options_as_options(capsys):
    assert cli_text("lengthen glide_duration (or v_ff)") == "lengthen --glide-duration (or --v-ff)"
    assert cli_text("weight 5000 N is high; drag area at v_ff^2") == (
        "--weight 5000 N is high; drag area at v_ff^2"
    )
    rc, out, _ = run(capsys, "simulate", "--model", "sequence", "--glide-duration", "0.5 s")
    assert rc == 0 and "--glide-duration" in out and "glide_duration" not in out
