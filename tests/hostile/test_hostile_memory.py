#!/usr/bin/env python3
"""Memory bounded per request against the real brdfmapd (issue 28, D4, D5, D7, D8): for each
hostile case the daemon's VmRSS may grow at most 64 MiB above its idle value while the case runs
(the peak is VmHWM, reset through /proc/PID/clear_refs before it, and samples every 20 ms) and
must be back within 32 MiB of idle 10 s after it ended.

Usage: test_hostile_memory.py BRDFMAPD [unittest arguments]
"""
import array
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest

from daemon_helpers import free_port, read_until_closed, stop_process, wait_until_listening

BRDFMAPD = None
GROWTH_MIB = 64
AFTER_MIB = 32
SETTLE_S = 10


def status_value(pid, key):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
    return -1.0


class Daemon:
    def __init__(self, *extra):
        self.dir = tempfile.mkdtemp(prefix="brdfmap-memory-")
        self.extra = extra
        self.log = open(os.path.join(self.dir, "d.log"), "w")
        self.start()

    def start(self):
        self.port = free_port()
        self.proc = subprocess.Popen(
            [BRDFMAPD, "--port", str(self.port), "--data-dir", os.path.join(self.dir, "data"),
             "--log-level", "warn", *self.extra], stdout=self.log, stderr=subprocess.STDOUT)
        wait_until_listening(self.proc, self.port)

    def terminate(self):
        stop_process(self.proc, 20)

    def restart(self):
        """SIGTERM, then a new daemon on the same data directory (nothing kept in memory)."""
        self.terminate()
        self.start()

    def stop(self):
        self.terminate()
        self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)

    def rss(self):
        return status_value(self.proc.pid, "VmRSS")


def status_of(answer):
    try:
        return int(answer.split(b" ", 2)[1])
    except (IndexError, ValueError):
        return 0


def request(port, method, path, body=None, ctype=None, timeout=120):
    """One request (Connection: close) read to its end: (status, body)."""
    head = f"{method} {path} HTTP/1.1\r\nHost: h\r\nConnection: close\r\n"
    if ctype:
        head += f"Content-Type: {ctype}\r\n"
    if body is not None:
        head += f"Content-Length: {len(body)}\r\n"
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        try:
            s.sendall(head.encode() + b"\r\n" + (body or b""))
        except OSError:
            pass
        parts = []
        while True:
            try:
                chunk = s.recv(1 << 20)
            except OSError:
                break
            if not chunk:
                break
            parts.append(chunk)
    finally:
        s.close()
    out = b"".join(parts)
    return status_of(out), out.split(b"\r\n\r\n", 1)[-1]


def stream(port, head, pieces):
    """Sends `head` and `pieces` until the daemon stops reading; returns the answer's status."""
    s = socket.create_connection(("127.0.0.1", port), timeout=30)
    try:
        s.sendall(head)
        for piece in pieces:
            s.sendall(piece)
    except OSError:
        pass
    answer = read_until_closed(s)
    s.close()
    return status_of(answer)


def unread(port, requests, hold=10.0):
    """Sends each raw request on its own connection with a small receive buffer, reads nothing
    for `hold` seconds, then closes them all."""
    socks = []
    for data in requests:
        s = socket.socket()
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        s.connect(("127.0.0.1", port))
        s.sendall(data)
        socks.append(s)
    time.sleep(hold)
    for s in socks:
        s.close()


def small_table(extra=0):
    rows = b"".join(b"%d,0,%d,180,0.5,0.4,0.3\n" % (ti, to) for ti in range(0, 80, 10) for to in range(0, 80, 10))
    return b"theta_i,phi_i,theta_o,phi_o,r,g,b\n" + rows + b"%d,90,5,0,0.5,0.4,0.3\n" % extra


def merl_file(level):
    """A MERL .binary (90 x 90 x 180 values per channel, scaled as MERL's reader expects)."""
    n = 90 * 90 * 180
    header = array.array("i", [90, 90, 180]).tobytes()
    values = b"".join(array.array("d", [level * 1500.0 * (1 + 0.1 * c)]).tobytes() * n for c in range(3))
    return header + values


def post_fit(port, body, query="?quality=draft", ctype="text/csv"):
    status, answer = request(port, "POST", "/v1/fits" + query, body, ctype)
    if status != 202:
        raise AssertionError(f"upload answered {status}: {answer[:300]!r}")
    return json.loads(answer)["id"]


def wait_fit(port, job, timeout=600):
    deadline = time.time() + timeout
    while time.time() < deadline:
        status, answer = request(port, "GET", "/v1/fits/" + job)
        if status == 200 and json.loads(answer)["status"] == "succeeded":
            return
        time.sleep(0.2)
    raise AssertionError(f"fit {job} did not succeed")


class MemoryCase(unittest.TestCase):
    def measure(self, daemon, name, attack, growth=GROWTH_MIB):
        """Runs `attack` and checks the growth bounds (`growth` above idle at the peak, None: the
        peak not checked); returns (idle, peak, after) in MiB."""
        time.sleep(0.5)
        idle = daemon.rss()
        pid = daemon.proc.pid
        hwm = True
        try:
            with open(f"/proc/{pid}/clear_refs", "w") as f:
                f.write("5")  # VmHWM := VmRSS
        except OSError:
            hwm = False
        peak = idle
        running = True

        def sample():
            nonlocal peak
            while running:
                peak = max(peak, daemon.rss())
                time.sleep(0.02)
        sampler = threading.Thread(target=sample)
        sampler.start()
        try:
            attack()
        finally:
            running = False
            sampler.join()
        if hwm:
            peak = max(peak, status_value(pid, "VmHWM"))
        time.sleep(SETTLE_S)
        after = daemon.rss()
        print(f"{name}: VmRSS idle {idle:.1f} MiB, peak {peak:.1f} MiB, {SETTLE_S} s after {after:.1f} MiB "
              f"(RssAnon {status_value(pid, 'RssAnon'):.1f} MiB)", flush=True)
        if growth is not None:
            self.assertLessEqual(peak - idle, growth, f"{name}: grew {peak - idle:.1f} MiB")
        self.assertLessEqual(after - idle, AFTER_MIB, f"{name}: {after - idle:.1f} MiB not returned")
        return idle, peak, after


class BoundedBodies(MemoryCase):
    """D4 and D5: bodies bounded while they are read, JSON refused at the first sign."""

    @classmethod
    def setUpClass(cls):
        cls.d = Daemon("--workers", "1", "--render-slots", "2")
        cls.small = Daemon("--workers", "0", "--max-upload-bytes", str(1 << 20))
        cls.job = post_fit(cls.d.port, small_table())
        wait_fit(cls.d.port, cls.job)

    @classmethod
    def tearDownClass(cls):
        cls.d.stop()
        cls.small.stop()

    def test_d4_chunked_200_mib_on_livez(self):
        piece = b"100000\r\n" + b"x" * 0x100000 + b"\r\n"
        head = b"POST /livez HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n"
        self.measure(self.d, "D4 chunked 200 MiB on POST /livez",
                     lambda: self.assertEqual(stream(self.d.port, head, (piece for _ in range(200))), 413))

    def test_d4_chunk_size_line_without_end(self):
        head = (b"POST /v1/fits HTTP/1.1\r\nHost: h\r\nContent-Type: text/csv\r\n"
                b"Transfer-Encoding: chunked\r\n\r\n")
        self.measure(self.small, "D4 a 200 MiB chunk-size line, 1 MiB upload limit",
                     lambda: self.assertEqual(stream(self.small.port, head, (b"0" * 0x100000 for _ in range(200))), 400))

    def test_d5_json_body_of_brackets(self):
        body = b"[" * (60 << 20)
        self.measure(self.d, "D5 60 MiB of '['",
                     lambda: self.assertEqual(request(self.d.port, "POST", "/v1/fits", body, "application/json")[0], 400))

    def test_d5_evaluate_past_the_row_limit(self):
        rows = 4500000
        json_body = b'{"directions": [' + (b"[1,0,2,3]," * rows)[:-1] + b"]}"  # 42.9 MiB
        csv_body = b"theta_i,phi_i,theta_o,phi_o\n" + b"1,0,2,3\n" * rows
        path = f"/v1/fits/{self.job}/evaluate"
        for name, body, ctype in [("JSON", json_body, "application/json"), ("CSV", csv_body, "text/csv")]:
            with self.subTest(body=name):
                self.measure(self.d, f"D5 evaluate with 4.5 M {name} rows",
                             lambda: self.assertEqual(request(self.d.port, "POST", path, body, ctype)[0], 413))


class LargeResponses(MemoryCase):
    """D7: large responses streamed or held once, not per connection."""

    @classmethod
    def setUpClass(cls):
        cls.d = Daemon("--workers", "1", "--render-slots", "2")
        cls.job = post_fit(cls.d.port, small_table())
        wait_fit(cls.d.port, cls.job)

    @classmethod
    def tearDownClass(cls):
        cls.d.stop()

    def get(self, path):
        return f"GET {path} HTTP/1.1\r\nHost: h\r\n\r\n".encode()

    def test_d7_clients_that_do_not_read_a_merl_export(self):
        self.measure(self.d, "D7 20 clients that do not read a MERL export",
                     lambda: unread(self.d.port, [self.get(f"/v1/fits/{self.job}/export?to=merl")] * 20))

    def test_d7_clients_that_do_not_read_tables_at_the_sample_cap(self):
        # 16 x 88 x 16 x 88 = 1,982,464 samples (the cap is 2,000,000): about 165 MB as JSON.
        grids = [f"theta_step=5&theta_max=75&phi_step={step}&format={fmt}"
                 for step, fmt in [("4.1", "json"), ("4.2", "json"), ("4.3", "json"), ("4.4", "json"),
                                   ("4.1", "csv"), ("4.2", "csv"), ("4.3", "csv"), ("4.4", "csv")]]
        self.measure(self.d, "D7 8 clients that do not read a table at the sample cap",
                     lambda: unread(self.d.port, [self.get(f"/v1/fits/{self.job}/table?{g}") for g in grids], 15))

    def test_d7_clients_that_do_not_read_an_evaluation(self):
        body = b'{"directions": [' + (b"[10,0,20,180]," * 200000)[:-1] + b"]}"
        req = (f"POST /v1/fits/{self.job}/evaluate HTTP/1.1\r\nHost: h\r\nContent-Type: application/json\r\n"
               f"Content-Length: {len(body)}\r\n\r\n").encode() + body
        self.measure(self.d, "D7 8 clients that do not read a 200,000-row evaluation",
                     lambda: unread(self.d.port, [req] * 8, 15))

    def test_a_large_table_reads_back_whole(self):
        status, body = request(self.d.port, "GET",
                               f"/v1/fits/{self.job}/table?theta_step=5&theta_max=75&phi_step=15&format=json")
        self.assertEqual(status, 200)
        # A chunked body: undo the framing.
        if not body.lstrip().startswith(b"{"):
            out, rest = b"", body
            while rest:
                size, rest = rest.split(b"\r\n", 1)
                n = int(size.split(b";")[0], 16)
                if n == 0:
                    break
                out, rest = out + rest[:n], rest[n + 2:]
            body = out
        samples = json.loads(body)["samples"]
        self.assertEqual(len(samples), 16 * 24 * 16 * 24)
        self.assertEqual(samples[0][:4], [0, 0, 0, 0])


class QueuedUploads(MemoryCase):
    """Accepted uploads that wait for a worker keep their parsed tables within a budget only
    (jobs/job_manager.h): a queue of large uploads held every table until it ran."""

    @classmethod
    def setUpClass(cls):
        cls.d = Daemon("--workers", "0")

    @classmethod
    def tearDownClass(cls):
        cls.d.stop()

    def test_large_uploads_waiting_in_the_queue(self):
        row = b"10.5,20.25,30.125,40.0625,0.5,0.25,0.125\n"
        body = b"theta_i,phi_i,theta_o,phi_o,r,g,b\n" + row * ((60 << 20) // len(row))
        statuses = []

        def upload(i):
            statuses.append(request(self.d.port, "POST", "/v1/fits?quality=draft",
                                    body + b"%d,0,%d,180,0.5,0.5,0.5\n" % (i, i), "text/csv", timeout=300)[0])

        def attack():
            threads = [threading.Thread(target=upload, args=(i,)) for i in range(8)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            self.assertEqual(statuses, [202] * 8)
        # Eight 60 MiB bodies are read at once (each bounded by --max-upload-bytes, not their
        # sum): only what stays is checked here.
        self.measure(self.d, "8 accepted 60 MiB uploads waiting for a worker", attack, growth=None)


class MeasuredTables(MemoryCase):
    """D8: the measured table parsed inside the render slots and not once per request, also by
    a daemon restarted on the fits' data directory (nothing of them in its memory)."""

    @classmethod
    def setUpClass(cls):
        cls.d = Daemon("--workers", "2", "--render-slots", "2", "--render-cache-bytes", "0")
        cls.jobs = [post_fit(cls.d.port, merl_file(level), "?quality=draft&format=merl",
                             "application/octet-stream") for level in (0.2, 0.3)]
        for job in cls.jobs:
            wait_fit(cls.d.port, job, timeout=900)
        cls.small = post_fit(cls.d.port, small_table())
        wait_fit(cls.d.port, cls.small)
        cls.first_plot()
        # The plots as the daemon that ran the fits draws them (from the tables it held).
        cls.plots = {job: cls.plot(job) for job in cls.jobs}

    @classmethod
    def plot(cls, job):
        status, body = request(cls.d.port, "GET", f"/v1/fits/{job}/plots/slices.png?size=96")
        if status != 200:
            raise AssertionError(f"the slice plot of {job} answered {status}")
        return body

    @classmethod
    def first_plot(cls):
        # The first plot of a process opens the OpenImageIO plug-in (some 110 MiB of shared
        # libraries mapped, once): a plot of a small fit first, so that idle is a daemon that
        # has drawn a plot, as it was when every process loaded them at start.
        status, _ = request(cls.d.port, "GET", f"/v1/fits/{cls.small}/plots/slices.png?size=64")
        if status != 200:
            raise AssertionError(f"the first plot answered {status}")

    def restart(self):
        self.d.restart()
        self.first_plot()

    @classmethod
    def tearDownClass(cls):
        cls.d.stop()

    def concurrent(self, paths, statuses):
        out = []

        def one(p):
            out.append(request(self.d.port, "GET", p)[0])
        threads = [threading.Thread(target=one, args=(p,)) for p in paths]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(set(out), statuses, out)

    def test_d8_concurrent_slice_plots_of_merl_fits(self):
        paths = [f"/v1/fits/{self.jobs[i % 2]}/plots/slices.png?size=128" for i in range(20)]
        self.measure(self.d, "D8 20 concurrent slice plots of MERL fits (render-slots 2)",
                     lambda: self.concurrent(paths, {200}))

    def test_d8_measured_previews_that_answer_409(self):
        paths = [f"/v1/fits/{self.jobs[i % 2]}/preview.png?source=measured&size=64" for i in range(40)]
        self.measure(self.d, "D8 40 measured previews of MERL fits (409)",
                     lambda: self.concurrent(paths, {409}))

    def test_d8_slice_plots_after_a_restart(self):
        # A cold daemon: the first plots of a stored MERL fit had parsed its whole upload (35 MB
        # read, 93 MB of samples): +152 MiB.
        self.restart()
        paths = [f"/v1/fits/{self.jobs[i % 2]}/plots/slices.png?size=96" for i in range(20)]
        self.measure(self.d, "D8 after a restart: 20 concurrent slice plots of MERL fits",
                     lambda: self.concurrent(paths, {200}))
        # Drawn from the view stored with the fit: the same bytes.
        for job in self.jobs:
            self.assertEqual(self.plot(job), self.plots[job])

    def test_d8_a_damaged_plot_view_is_not_used(self):
        # A stored view cut short is not read: the plot parses the upload (one at a time) and
        # stores the view again, whole.
        path = os.path.join(self.d.dir, "data", "jobs", self.jobs[0], "plot_view")
        with open(path, "rb") as f:
            whole = f.read()
        with open(path, "r+b") as f:
            f.truncate(len(whole) // 2)
        self.restart()
        self.assertEqual(self.plot(self.jobs[0]), self.plots[self.jobs[0]])
        with open(path, "rb") as f:
            self.assertEqual(f.read(), whole)

    def test_d8_measured_previews_after_a_restart(self):
        # A cold daemon did not know that the uploads are not gridded: it parsed them to say 409.
        self.restart()
        paths = [f"/v1/fits/{self.jobs[i % 2]}/preview.png?source=measured&size=64" for i in range(40)]
        self.measure(self.d, "D8 after a restart: 40 measured previews of MERL fits (409)",
                     lambda: self.concurrent(paths, {409}))


if __name__ == "__main__":
    BRDFMAPD = sys.argv.pop(1)
    unittest.main(verbosity=2)
