#!/usr/bin/env python3
"""A frozen database under brdfmapd --store postgres (issue 28, D9): PostgreSQL SIGSTOPped for
12 s while waves of 70 database-bound requests (status reads, lists, readiness, tables, uploads,
DELETEs) keep coming and /livez is asked every 20 ms. Every request is answered, 503 or success,
within 2 s; /livez answers 200 throughout with p99 <= 50 ms; no 503 names the database's host or
port; the replica answers again by itself after the thaw and no acknowledged job is lost.

The server listens on TCP 127.0.0.1 (so that an address in a problem detail would show) from a
cluster made by initdb in a temporary folder, as the user nobody when run as root.

Usage: test_frozen_database.py BRDFMAPD [unittest arguments]
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest

from daemon_helpers import free_port, stop_process

BRDFMAPD = None
FREEZE_S = 12.0
PG_BINDIR = os.environ.get("BRDFMAP_PG_BINDIR", "/usr/lib/postgresql/15/bin")


def request(port, method, path, body=None, timeout=30):
    """(status, body) of one request with Connection: close; status 0 when it failed."""
    head = f"{method} {path} HTTP/1.1\r\nHost: h\r\nConnection: close\r\n"
    if body is not None:
        head += f"Content-Type: text/csv\r\nContent-Length: {len(body)}\r\n"
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
            s.sendall(head.encode() + b"\r\n" + (body or b""))
            parts = []
            while True:
                chunk = s.recv(65536)
                if not chunk:
                    break
                parts.append(chunk)
    except OSError:
        return 0, b""
    answer = b"".join(parts)
    try:
        status = int(answer.split(b" ", 2)[1])
    except (IndexError, ValueError):
        status = 0
    return status, answer.split(b"\r\n\r\n", 1)[-1]


def table(extra):
    rows = b"".join(b"%d,0,%d,180,0.5,0.4,0.3\n" % (ti, to) for ti in range(0, 80, 10) for to in range(0, 80, 10))
    return b"theta_i,phi_i,theta_o,phi_o,r,g,b\n" + rows + b"5,90,5,0,0.%04d,0.4,0.3\n" % extra


class Postgres:
    def __init__(self):
        self.dir = tempfile.mkdtemp(prefix="brdfmap-frozen-pg-")
        self.as_nobody = os.geteuid() == 0
        if self.as_nobody:
            os.chmod(self.dir, 0o755)
            shutil.chown(self.dir, "nobody")
        self.port = free_port()
        self.run(f"{PG_BINDIR}/initdb -D {self.dir}/data -U brdfmap -A trust -E UTF8 --no-locale --no-sync")
        with open(f"{self.dir}/data/postgresql.conf", "a") as conf:
            conf.write(f"\nlisten_addresses = '127.0.0.1'\nport = {self.port}\n"
                       f"unix_socket_directories = '{self.dir}'\nfsync = off\nmax_connections = 60\n")
        self.run(f"{PG_BINDIR}/pg_ctl -D {self.dir}/data -l {self.dir}/server.log -w -t 60 start")
        self.run(f"{PG_BINDIR}/createdb -h 127.0.0.1 -p {self.port} -U brdfmap brdfmap")
        self.url = f"postgresql://brdfmap@127.0.0.1:{self.port}/brdfmap"
        self.frozen = []

    def run(self, command):
        prefix = "runuser -u nobody -- " if self.as_nobody else ""
        subprocess.run(f"cd {self.dir} && {prefix}{command}", shell=True, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def freeze(self):
        with open(f"{self.dir}/data/postmaster.pid") as f:
            postmaster = int(f.readline())
        pids = [postmaster]
        for name in os.listdir("/proc"):
            if name.isdigit():
                try:
                    with open(f"/proc/{name}/stat") as f:
                        stat = f.read()
                except OSError:
                    continue
                if int(stat[stat.rfind(")") + 2:].split()[1]) == postmaster:
                    pids.append(int(name))
        for pid in pids:
            os.kill(pid, signal.SIGSTOP)
            self.frozen.append(pid)

    def thaw(self):
        for pid in self.frozen:
            try:
                os.kill(pid, signal.SIGCONT)
            except ProcessLookupError:
                pass
        self.frozen = []

    def stop(self):
        self.thaw()
        try:
            self.run(f"{PG_BINDIR}/pg_ctl -D {self.dir}/data -m fast -w -t 60 stop")
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


class FrozenDatabase(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not os.access(f"{PG_BINDIR}/initdb", os.X_OK):
            raise unittest.SkipTest(f"no PostgreSQL server binaries in {PG_BINDIR} (Debian postgresql-15)")
        cls.pg = Postgres()
        cls.port = free_port()
        cls.log = tempfile.TemporaryFile()
        env = dict(os.environ, BRDFMAP_DATABASE_URL=cls.pg.url)
        cls.proc = subprocess.Popen([BRDFMAPD, "--store", "postgres", "--port", str(cls.port), "--workers", "1",
                                     "--replica-id", "frozen", "--log-level", "warn"],
                                    stdout=cls.log, stderr=subprocess.STDOUT, env=env)
        deadline = time.time() + 30
        while request(cls.port, "GET", "/readyz", timeout=1)[0] != 200:
            if time.time() > deadline or cls.proc.poll() is not None:
                cls.tearDownClass()
                raise RuntimeError("brdfmapd --store postgres did not get ready")
            time.sleep(0.1)

    @classmethod
    def tearDownClass(cls):
        cls.pg.thaw()
        stop_process(cls.proc, 20)
        cls.pg.stop()

    def test_every_request_answered_within_2_s_and_livez_at_once(self):
        acknowledged = []
        for i in range(4):
            status, body = request(self.port, "POST", "/v1/fits?quality=draft", table(i))
            self.assertEqual(status, 202, body[:300])
            acknowledged.append(json.loads(body)["id"])
        job = acknowledged[0]
        deadline = time.time() + 120
        while time.time() < deadline:
            status, body = request(self.port, "GET", "/v1/fits/" + job)
            if status == 200 and json.loads(body)["status"] == "succeeded":
                break
            time.sleep(0.2)
        paths = [("GET", "/v1/fits/" + job), ("GET", "/v1/fits"), ("GET", "/readyz"),
                 ("GET", f"/v1/fits/{job}/table"), ("GET", "/v1/fits?limit=5"), ("POST", "/v1/fits?quality=draft"),
                 ("GET", "/v1/fits/0123456789abcdef"), ("DELETE", "/v1/fits/" + acknowledged[-1])]
        answers, livez = [], []
        lock = threading.Lock()
        probing = True

        def probe():
            while probing:
                t0 = time.monotonic()
                status, _ = request(self.port, "GET", "/livez", timeout=5)
                livez.append((time.monotonic() - t0, status))
                time.sleep(0.02)

        def one(i):
            method, path = paths[i % len(paths)]
            t0 = time.monotonic()
            status, body = request(self.port, method, path, table(100 + i) if method == "POST" else None)
            with lock:
                answers.append((method + " " + path, status, time.monotonic() - t0, body))

        prober = threading.Thread(target=probe)
        prober.start()
        time.sleep(0.5)
        livez.clear()
        self.pg.freeze()
        frozen_at = time.monotonic()
        waves = 0
        try:
            while time.monotonic() - frozen_at < FREEZE_S - 2.5:
                clients = [threading.Thread(target=one, args=(i,)) for i in range(70)]
                for c in clients:
                    c.start()
                for c in clients:
                    c.join()
                waves += 1
            while time.monotonic() - frozen_at < FREEZE_S:
                time.sleep(0.05)
        finally:
            frozen_livez = list(livez)
            self.pg.thaw()
            probing = False
            prober.join()

        statuses = {}
        for _, status, _, _ in answers:
            statuses[status] = statuses.get(status, 0) + 1
        seconds = sorted(a[2] for a in answers)
        probes = sorted(s for s, _ in frozen_livez)
        p99 = probes[int(0.99 * (len(probes) - 1))]
        print(f"frozen {FREEZE_S:.0f} s: {waves} waves, {len(answers)} requests, statuses {statuses}, slowest "
              f"{seconds[-1]:.3f} s; /livez {len(probes)} probes, p50 {1000 * probes[len(probes) // 2]:.1f} ms, "
              f"p99 {1000 * p99:.1f} ms, max {1000 * probes[-1]:.1f} ms", flush=True)
        self.assertGreaterEqual(waves, 3)
        for what, status, took, body in answers:
            with self.subTest(request=what):
                self.assertIn(status, (200, 202, 204, 404, 409, 503), body[:300])
                self.assertLess(took, 2.0, f"{what} took {took:.2f} s")
                if status == 503:
                    # No internal address (the random request id and the instance, the path
                    # with a random fit id, left out: their hex digits may spell a port by chance).
                    problem = json.loads(body)
                    problem.pop("request_id", None)
                    problem.pop("instance", None)
                    text = json.dumps(problem)
                    self.assertNotIn("127.0.0.1", text)
                    self.assertNotIn(str(self.pg.port), text)
                    self.assertNotIn("brdfmap@", text)
        self.assertTrue(all(status == 200 for _, status in frozen_livez), "a /livez failed")
        self.assertLessEqual(p99, 0.050, f"/livez p99 {1000 * p99:.1f} ms")
        # Back by itself, nothing acknowledged lost.
        deadline = time.time() + 20
        while time.time() < deadline and request(self.port, "GET", "/v1/fits/" + job)[0] != 200:
            time.sleep(0.1)
        status, body = request(self.port, "GET", "/v1/fits?limit=1000")
        self.assertEqual(status, 200)
        listed = {fit["id"] for fit in json.loads(body)["fits"]}
        accepted = [json.loads(b)["id"] for w, s, _, b in answers if s == 202]
        self.assertTrue(set(acknowledged[:-1]) <= listed)
        self.assertTrue(set(accepted) <= listed)


if __name__ == "__main__":
    BRDFMAPD = sys.argv.pop(1)
    unittest.main(verbosity=2)
