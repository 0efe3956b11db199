"""Trim the shared FlySight samples to a window around the opening (how tests/data was made).

Usage: python trim.py SRC_DIR DEST_DIR. Keeps every header line byte for byte and the data lines
whose UTC time (GNSS rows) or sensor time mapped to UTC (SENSOR rows) falls inside
[opening - BEFORE, opening + AFTER]; the opening times are the ones seen by eye in the data.
"""

import sys
from pathlib import Path

from chute.io.flysight import read_sensor
from chute.io.flysight_parse import parse_utc

BEFORE, AFTER = 30.0, 20.0
#: file -> rough start of the opening seen in the data (velD starts to fall), UTC
OPENINGS = {
    "ssscoring-fs2/TRACK.CSV": "2024-09-17T19:26:01.5Z",
    "ssscoring-fs2/SENSOR.CSV": "2024-09-17T19:26:01.5Z",
    "ssscoring-fs1/R2_11-00-34.csv": "2024-10-12T18:30:01.8Z",
    "ssscoring-fs1/ciurana_17-46-49.CSV": "2019-05-25T18:00:16.2Z",
    "ssscoring-fs1/test-data-01.CSV": "2024-05-10T18:59:33.2Z",
}


def main(src: Path, dest: Path) -> None:
    for name, opening in OPENINGS.items():
        t_open = parse_utc(opening)
        lo, hi = t_open - BEFORE, t_open + AFTER
        lines = (src / name).read_bytes().decode().splitlines(keepends=True)
        if name.endswith("SENSOR.CSV"):
            imu = read_sensor(src / name)
            rate = 1.0 + imu.clock_drift_ppm * 1e-6

            def when(line, imu=imu, rate=rate):
                return imu.clock_offset + rate * float(line.split(",")[1])
        elif name.startswith("ssscoring-fs2"):

            def when(line):
                return parse_utc(line.split(",")[1])
        else:

            def when(line):
                return parse_utc(line.split(",")[0])

        out = []
        in_data = not name.startswith("ssscoring-fs2")
        for i, line in enumerate(lines):
            header = (not in_data) or (not name.startswith("ssscoring-fs2") and i < 2)
            if header:
                out.append(line)
                in_data = in_data or line.startswith("$DATA")
                continue
            try:
                keep = lo <= when(line) <= hi
            except (ValueError, IndexError):
                keep = False
            if keep:
                out.append(line)
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes("".join(out).encode())
        print(f"{name}: {len(lines)} -> {len(out)} lines")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
