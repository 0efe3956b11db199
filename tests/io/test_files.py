"""The file sources (chute.io.files): the file system, and a request's uploads that give only
themselves; and the dispersion study reading its files through the source it is handed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from chute.errors import InputError
from chute.io.files import NO_FILES_NAMED, FileSource, LocalFiles, Uploads, file_source
from chute.studies.dispersion import samples as dp
from chute.studies.dispersion.inputs import config_keywords, spec_from_scenario
from chute.studies.dispersion.run import dispersion_study

KS = b"k\n0.07\n0.08\n0.09\n0.1\n"


def test_local_files_read_the_file_system(tmp_path):
    (tmp_path / "a.bin").write_bytes(b"\x00abc\xff")
    assert LocalFiles().read(str(tmp_path / "a.bin"), "weight") == b"\x00abc\xff"
    assert isinstance(LocalFiles(), FileSource) and isinstance(Uploads({}), FileSource)
    assert isinstance(file_source(None), LocalFiles)
    up = Uploads({"x": b"1"})
    assert file_source(up) is up


@pytest.mark.parametrize("what, words", [("missing.csv", "not found"), ("", "is a directory")])
def test_local_files_refuse_naming_the_field(tmp_path, what, words):
    with pytest.raises(InputError) as exc:
        LocalFiles().read(str(tmp_path / what), "k")
    assert exc.value.field == "k" and words in exc.value.message


def test_uploads_give_only_their_files_by_name(tmp_path):
    (tmp_path / "ks.csv").write_bytes(b"on the server's disk")
    up = Uploads({"ks.csv": KS})
    assert up.read("ks.csv", "k") == KS
    for name in ("KS.csv", str(tmp_path / "ks.csv"), "./ks.csv", "/etc/passwd", ""):
        with pytest.raises(InputError) as exc:
            up.read(name, "weight")
        assert exc.value.field == "weight" and exc.value.message == NO_FILES_NAMED
        assert "reads no files named in a request" in exc.value.message


def test_uploads_are_a_frozen_record_of_their_own_copy():
    given = {"a.csv": b"12"}
    up = Uploads(given)
    given["b.csv"] = b"3"  # the caller's dict changes afterwards
    with pytest.raises(InputError):
        up.read("b.csv", "k")
    with pytest.raises(TypeError):
        up.files["c.csv"] = b"4"  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        up.files = {}  # type: ignore[misc]
    assert up.to_dict() == {"source": "uploads", "files": {"a.csv": 2}}
    assert LocalFiles().to_dict() == {"source": "local"}


def _k_values(spec, n=400):
    return set(np.round(dp.scenario_arrays(spec, dp.uniforms(spec, 0, n))["k"], 12))


def test_the_dispersion_reads_its_samples_from_the_source_it_is_given(tmp_path):
    (tmp_path / "ks.csv").write_bytes(b"k\n0.2\n0.3\n")  # on disk: other values
    scen = {"k": "empirical(ks.csv, k)"}
    spec = spec_from_scenario(scen, n=400, seed=0, files=Uploads({"ks.csv": KS}))
    assert _k_values(spec) == {0.07, 0.08, 0.09, 0.1}
    disk = {"k": f"empirical({tmp_path / 'ks.csv'}, k)"}
    assert _k_values(spec_from_scenario(disk, n=400, seed=0)) == {0.2, 0.3}  # LocalFiles
    fly = b'{"jumps": [{"k": 0.05}, {"k": 0.06}, {"file": "x", "error": "no opening"}]}'
    spec = spec_from_scenario(
        {"k": "flysight('jumps.json')"}, n=400, seed=0, files=Uploads({"jumps.json": fly})
    )
    assert _k_values(spec) == {0.05, 0.06}


@pytest.mark.parametrize("form", ["empirical({path}, k)", "flysight({path})"])
def test_the_dispersion_study_with_uploads_reads_no_file_on_disk(tmp_path, form):
    path = tmp_path / "ks.csv"
    path.write_bytes(KS)  # a readable file: refused all the same
    with pytest.raises(InputError) as exc:
        dispersion_study(
            {"k": form.format(path=path)},
            n=100,
            seed=0,
            sensitivity_n=0,
            progress=False,
            files=Uploads({"ks.csv": KS}),
        )
    assert exc.value.field == "k" and exc.value.message == NO_FILES_NAMED


def test_the_dispersion_study_with_an_upload(tmp_path):
    res = dispersion_study(
        {"k": "empirical(ks.csv, k)"},
        n=200,
        seed=0,
        sensitivity_n=0,
        human_n=0,
        progress=False,
        files=Uploads({"ks.csv": KS}),
    )
    assert res.to_dict()["inputs"] == {"k": "empirical(ks.csv, k)"}
    assert res.to_dict()["counts"]["ok"] == 200


def test_a_config_file_read_through_the_source(tmp_path):
    toml = b'n = 300\nlimits = "5 g"\n[scenario]\nweight = "normal(205 lbf, 15 lbf)"\n'
    names = ("weight", "k")
    got = config_keywords("run.toml", names, files=Uploads({"run.toml": toml}))
    assert got == {"n": 300, "limit": ["5 g"], "weight": "normal(205 lbf, 15 lbf)"}
    (tmp_path / "run.toml").write_bytes(toml)
    assert config_keywords(str(tmp_path / "run.toml"), names) == got  # the file system
    with pytest.raises(InputError) as exc:
        config_keywords(str(tmp_path / "run.toml"), names, files=Uploads({}))
    assert exc.value.field == "config" and exc.value.message == NO_FILES_NAMED
    with pytest.raises(InputError) as exc:
        config_keywords("bad.toml", names, files=Uploads({"bad.toml": b"n = = 1"}))
    assert exc.value.field == "config" and "as TOML" in exc.value.message
