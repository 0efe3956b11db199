"""A real ``chute serve`` in a subprocess on a free port of 127.0.0.1, for the server tests."""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path


class Served:
    """``chute serve --port 0 ARGS`` with its stderr in a file (the log the tests read)."""

    def __init__(self, *args: str, ready: bool = True, timeout: float = 300.0) -> None:
        self.log_path = Path(tempfile.mkstemp(prefix="chute-serve-", suffix=".log")[1])
        self._log = self.log_path.open("w")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "chute.cli.main", "serve", "--port", "0", *args],
            stdout=subprocess.PIPE,
            stderr=self._log,
            text=True,
        )
        self.t_start = time.monotonic()
        line = self.proc.stdout.readline()
        if not line.startswith("chute serve: http://127.0.0.1:"):
            self.stop()
            raise RuntimeError(f"chute serve did not start: {line!r} {self.log()!r}")
        self.url = line.split()[2].rstrip("/")
        self.t_listening = time.monotonic()
        if ready:
            self.wait_ready(timeout)

    def log(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text()

    def wait_ready(self, timeout: float) -> float:
        """Seconds from start to the log's ready line."""
        end = time.monotonic() + timeout
        while "chute serve: ready" not in self.log():
            if time.monotonic() > end or self.proc.poll() is not None:
                raise RuntimeError(f"chute serve not ready: {self.log()!r}")
            time.sleep(0.1)
        return time.monotonic() - self.t_start

    def rss_mb(self) -> float:
        """Resident memory of the server and of every process it started (the heavy lane's
        workers, multiprocessing's resource tracker) [MiB]: the sum of their RSS, which counts
        the pages they share (the libraries) once per process, so it overstates the total."""
        import psutil

        total = 0
        try:
            root = psutil.Process(self.proc.pid)
            procs = [root, *root.children(recursive=True)]
        except psutil.NoSuchProcess:
            return 0.0
        for p in procs:
            try:
                total += p.memory_info().rss
            except psutil.NoSuchProcess:
                pass
        return total / 2**20

    def children(self) -> list[int]:
        """Pids of the processes the server started (recursively)."""
        import psutil

        return [p.pid for p in psutil.Process(self.proc.pid).children(recursive=True)]

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()
