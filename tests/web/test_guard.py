"""``chute serve`` safe to leave running (issue 17): real HTTP to a real ``chute serve``.

No request reads the server's files, the Host header is checked, repeated, NUL- or BOM-holding
parameters are refused, far-out inputs end fast, the pool answers 503 with Retry-After when
full, a request past its deadline answers 504, SIGTERM stops the server within 2 s with the
requests in flight answered 503, and the log holds no traceback.
"""

from __future__ import annotations

import concurrent.futures
import signal
import time

import httpx
import pytest

from tests.web.serve_process import Served

BIG = {  # a dispersion of several seconds
    "weight": "normal(205 lbf, 15 lbf)",
    "k": "lognormal(0.08, 0.3)",
    "n": "200000",
    "sensitivity_n": "200000",
}


@pytest.fixture(scope="module")
def srv():
    s = Served("--allow-host", "chute.test")
    yield s
    s.stop()
    assert "Traceback" not in s.log(), s.log()


def get(srv, path, **params):
    return httpx.get(srv.url + path, params=params, timeout=30)


def error(r, status):
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith("application/json")
    return r.json()["error"]


@pytest.mark.parametrize(
    "value",
    [
        "empirical(/etc/passwd, nosuchcol)",
        "empirical(/etc/passwd, root)",
        "flysight(/etc/hostname)",
    ],
)
def test_no_request_reads_a_file(srv, value):
    e = error(get(srv, "/api/dispersion", n="100", k=value), 400)
    assert e["field"] == "k" and "reads no files" in e["message"]
    assert "root" not in e["message"].replace("root)", "")  # nothing of the file


def test_an_uploaded_sample_is_used(srv, tmp_path):
    files = {"file": ("ks.csv", b"k\n0.07\n0.08\n0.09\n0.1\n")}
    data = {"k": "empirical(ks.csv, k)", "n": "1000", "sensitivity_n": "0"}
    r = httpx.post(srv.url + "/api/dispersion", files=files, data=data, timeout=30)
    assert r.status_code == 200, r.text
    assert r.json()["inputs"] == {"k": "empirical(ks.csv, k)"}


@pytest.mark.parametrize("host", ["evil.example", "evil.example:80", "127.0.0.2", ""])
def test_host_header_is_checked(srv, host):
    r = httpx.get(srv.url + "/api/canopies", headers={"Host": host}, timeout=10)
    assert error(r, 400)["field"] == "host"


@pytest.mark.parametrize("host", ["localhost", "127.0.0.1:1234", "chute.test", "CHUTE.TEST:80"])
def test_loopback_and_allowed_hosts_are_served(srv, host):
    r = httpx.get(srv.url + "/api/canopies", headers={"Host": host}, timeout=10)
    assert r.status_code == 200


@pytest.mark.parametrize(
    "query, field",
    [
        ("weight=205%20lbf&weight=1%20lbf", "weight"),
        ("k=0.08&k=", "k"),
        ("weight=205%00lbf", "weight"),
        ("weight=%EF%BB%BF205%20lbf", "weight"),
    ],
)
def test_bad_queries_are_refused_naming_the_field(srv, query, field):
    r = httpx.get(f"{srv.url}/api/simulate?{query}", timeout=10)
    assert error(r, 400)["field"] == field


def test_a_nul_in_a_form_field_is_refused(srv):
    files = {"track": ("TRACK.CSV", b"x")}
    r = httpx.post(
        srv.url + "/api/flysight", files=files, data={"weight": "190\x00 lbf"}, timeout=10
    )
    assert error(r, 400)["field"] == "weight"


def test_too_many_form_parts_are_refused(srv):
    data = {f"f{i}": "1" for i in range(200)}
    r = httpx.post(
        srv.url + "/api/flysight", files={"track": ("T.CSV", b"x")}, data=data, timeout=10
    )
    assert error(r, 400)["field"] == "form"


def test_an_upload_too_large_is_refused(srv):
    r = httpx.post(
        srv.url + "/api/flysight", files={"track": ("T.CSV", b"0" * (21 << 20))}, timeout=30
    )
    assert r.status_code == 413


@pytest.mark.parametrize(
    "path, params, status, field",
    [
        ("/api/simulate", {"weight": "1e-12 N"}, 400, "weight"),
        ("/api/compare", {"weight": "1e-12 N"}, 400, "weight"),
        ("/api/scaling", {"weight": "1e-12 N"}, 400, "weight"),
        ("/api/simulate", {"sigma_f": "1e5 m^2"}, 422, None),
        ("/api/scaling", {"k": "1e-9"}, 422, None),
        ("/api/dispersion", {"n": "10", "seed": "abc"}, 400, "seed"),
        ("/api/dispersion", {"n": "10", "limit": "-5 g"}, 400, "limit"),
        ("/api/compare", {"c_x": "1e308"}, 400, "c_x"),
        ("/api/compare", {"n_fill": "1e308"}, 400, "n_fill"),
        (
            "/api/map",
            {"x": "altitude", "x_range": "-1e6 m,1e6 m", "y": "v0", "y_range": "20 m/s,60 m/s"},
            400,
            "x_range",
        ),
        (
            "/api/map",
            {"x": "v_ff", "x_range": "1 m/s,1e6 m/s", "y": "k", "y_range": "0.05,0.1"},
            400,
            "x_range",
        ),
    ],
)
def test_far_out_inputs_end_fast_and_clearly(srv, path, params, status, field):
    t = time.monotonic()
    e = error(get(srv, path, **params), status)
    assert time.monotonic() - t <= 2.0
    assert e["field"] == field and e["message"]


def test_scaling_warns_like_explore(srv):
    r = get(srv, "/api/scaling", k="1e-4")
    assert r.status_code == 200 and any(w.startswith("k ") for w in r.json()["warnings"])


def test_busy_deadline_and_clean_shutdown():
    s = Served("--request-timeout", "1.5", "--queue", "0")
    try:
        with concurrent.futures.ThreadPoolExecutor(4) as ex:
            # one heavy worker, no queue: a second heavy request is refused at once
            futs = [ex.submit(get, s, "/api/dispersion", **BIG)]
            time.sleep(0.3)
            busy = get(s, "/api/dispersion", **BIG)
            assert error(busy, 503) and busy.headers["retry-after"] == "2"
            for f in futs:  # past the deadline: 504, the work abandoned
                r = f.result()
                assert "deadline" in error(r, 504)["message"] or "longer" in r.text
        # the pool is free again after the abandoned work stopped
        time.sleep(1.0)
        assert get(s, "/api/simulate").status_code == 200
        # and so is the heavy lane (its worker stopped, or was killed and replaced)
        assert get(s, "/api/dispersion", n="100", k="lognormal(0.08, 0.2)").status_code == 200
        workers = s.children()
        # SIGTERM during a request: the client gets a JSON 503, the server exits within 2 s
        with concurrent.futures.ThreadPoolExecutor(1) as ex:
            f = ex.submit(get, s, "/api/dispersion", **BIG)
            time.sleep(0.5)
            t = time.monotonic()
            s.proc.send_signal(signal.SIGTERM)
            s.proc.wait(timeout=10)
            stopped = time.monotonic() - t
            assert error(f.result(), 503)
        assert stopped <= 2.0, stopped
        assert "Traceback" not in s.log() and "Error" not in s.log(), s.log()
        end = time.monotonic() + 2.0  # no worker left behind (nor multiprocessing's tracker)
        while _alive(workers) and time.monotonic() < end:
            time.sleep(0.1)
        assert workers and not _alive(workers), _alive(workers)
    finally:
        s.stop()


def _alive(pids: list[int]) -> list[int]:
    import psutil

    out = []
    for pid in pids:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                out.append(pid)
        except psutil.NoSuchProcess:
            pass
    return out


def test_worker_processes_die_with_the_server():
    """Issue 17 item 6 for the server's own workers: SIGKILL of ``chute serve`` (no chance to
    clean up) while its heavy worker computes a dispersion (seconds more of work) leaves no
    worker process 2 s later (the issue asks 5 s)."""
    import psutil

    s = Served()
    try:
        workers = s.children()
        heavy = [p for p in map(psutil.Process, workers) if p.nice() > 0]
        assert len(workers) >= 2 and len(heavy) == 1, workers  # both lanes in processes
        cpu0 = sum(heavy[0].cpu_times()[:2])
        with concurrent.futures.ThreadPoolExecutor(1) as ex:
            f = ex.submit(get, s, "/api/dispersion", **BIG)
            end = time.monotonic() + 10.0  # until the worker is well into it
            while sum(heavy[0].cpu_times()[:2]) - cpu0 < 0.5 and time.monotonic() < end:
                time.sleep(0.05)
            s.proc.kill()
            s.proc.wait(timeout=10)
            end = time.monotonic() + 2.0
            while _alive(workers) and time.monotonic() < end:
                time.sleep(0.1)
            assert not _alive(workers), _alive(workers)
            with pytest.raises(httpx.HTTPError):
                f.result()
    finally:
        s.stop()


def _stuck(request):  # a worker's endpoint that never reaches a budget check
    time.sleep(60)


def _quick(request):
    from starlette.responses import Response

    return Response(request.query_params["x"])


def test_a_worker_past_its_deadline_is_killed_and_replaced():
    """Work that ignores the deadline: its worker process is killed 1 s after it
    (``chute.web.procs.GRACE_S``), the caller gets ``budget.Expired``, and a fresh worker
    answers the next request."""
    import threading

    from chute import budget
    from chute.web import procs
    from chute.web.limits import Settings

    lane = procs.ProcessLane(1, 0, ())
    try:
        scope = {"type": "http", "method": "GET", "path": "/", "query_string": b"x=ok"}
        scope["headers"] = []
        lane.wait_ready()  # the task then starts at once: its worker is busy at the deadline
        first = lane.pids()
        stop = threading.Event()
        t = time.monotonic()
        with pytest.raises(budget.Expired, match="deadline"):
            lane.call((_stuck, scope, None, t + 0.5, Settings()), t + 0.5, stop)
        assert time.monotonic() - t <= 0.5 + procs.GRACE_S + 1.5  # (a new worker spawned)
        end = time.monotonic() + 2.0  # SIGTERM sent: the process ends
        while _alive(first) and time.monotonic() < end:
            time.sleep(0.05)
        assert lane.pids() != first and not _alive(first)
        t = time.monotonic() + 30.0
        answer = lane.call((_quick, scope, None, t, Settings()), t, stop)
        assert procs.reraise(answer).body == b"ok"
    finally:
        lane.close()
