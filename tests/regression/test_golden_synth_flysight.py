"""Golden regression: the default population's synthetic FlySight files, byte for byte, as main
wrote them before the IMU-rate option (issue 30 item 7; commit 549f8b5).

These hashes are chute's own output, not an independent reference: they guard the promise that
the IMU-rate option and the vibration left every default-rate output of the default population
unchanged. TRACK.CSV and SENSOR.CSV are compared as written; truth.json as written less its
``folder`` (the temporary path) and the keys added since (``imu_rate_hz``), with sorted keys.
"""

import hashlib
import json

import pytest

from chute.flysight.synth.write import write_synthetic_flysight

#: sha256 of each file, written by main at 549f8b5 (the same script run on this branch)
GOLDEN = {
    (3, "free_fall"): {
        "TRACK.CSV": "b845649164d534842a36832b1a03641aa6e2eb71a9adbf88b3e58af62676de90",
        "SENSOR.CSV": "19ba952d3bf9d1fd1678e0dccd066f74bb219692faeb430d9050e8aab4d89e37",
        "truth": "49f5d71589ee38dab583d54cdd221b27ca6d8a659a9dbcc2806d123622aec32c",
    },
    (4, "hop_and_pop"): {
        "TRACK.CSV": "0303cbeb911f6b14eb1ee85fb3932f4cf15e12a3e6392129c400c9c00520a683",
        "SENSOR.CSV": "e2c937a1420f3f077b5ecd41e59b056ba704027e6f76fb3ef4145463bf330172",
        "truth": "5fbd804a75811b9d5da04dae34f7559137d937ab09c1f44fb8042a02e7935568",
    },
}

#: truth keys added after the golden files were written
ADDED_KEYS = ("imu_rate_hz",)


@pytest.mark.parametrize("seed,kind", list(GOLDEN))
def test_default_population_files_unchanged(tmp_path, seed, kind):
    (truth,) = write_synthetic_flysight(tmp_path, seed, kind=kind)
    got = {n: hashlib.sha256((tmp_path / n).read_bytes()).hexdigest() for n in GOLDEN[seed, kind]
           if n != "truth"}  # fmt: skip
    t = json.loads((tmp_path / "truth.json").read_text())
    assert t["imu_rate_hz"] == pytest.approx(13.0, abs=0.01)  # the default rate is recorded
    t.pop("folder")
    for k in ADDED_KEYS:
        t.pop(k)
    got["truth"] = hashlib.sha256(json.dumps(t, sort_keys=True).encode()).hexdigest()
    assert got == GOLDEN[seed, kind]
