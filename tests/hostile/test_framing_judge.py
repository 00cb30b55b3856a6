#!/usr/bin/env python3
"""Hostile framing and headers against the real brdfmapd over raw sockets (issue 28, D1-D4, D10,
nosniff): every ambiguous request is answered 400 once and its connection closed, so no byte
after it runs as a further request; bodies are bounded while they are read, chunked or not,
token-exempt routes included; the token is compared as sent; every answer carries nosniff.

Usage: test_framing_judge.py BRDFMAPD
"""
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import unittest

from daemon_helpers import free_port, read_until_closed, stop_process, wait_until_listening

BRDFMAPD = None
TOKEN = "ab%41cd"  # a token with a percent sign: it must be compared as sent


class Daemon:
    def __init__(self, extra_args=(), workers="0"):
        self.dir = tempfile.mkdtemp(prefix="brdfmap-framing-")
        self.port = free_port()
        self.log = open(os.path.join(self.dir, "d.log"), "w")
        self.proc = subprocess.Popen(
            [BRDFMAPD, "--port", str(self.port), "--data-dir", os.path.join(self.dir, "data"),
             "--workers", workers, "--request-timeout", "5", *extra_args],
            stdout=self.log, stderr=subprocess.STDOUT)
        wait_until_listening(self.proc, self.port)

    def stop(self):
        stop_process(self.proc, 15)
        self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)


def exchange(port, data, timeout=8.0):
    """Sends `data`, reads until the server closes or `timeout`. Returns (bytes, closed)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        try:
            s.sendall(data)
        except OSError:
            pass  # the server may refuse before it has read everything
        out = b""
        closed = False
        deadline = time.time() + timeout
        while time.time() < deadline:
            s.settimeout(max(0.05, deadline - time.time()))
            try:
                chunk = s.recv(65536)
            except socket.timeout:
                break
            except ConnectionResetError:
                closed = True
                break
            if not chunk:
                closed = True
                break
            out += chunk
        return out, closed
    finally:
        s.close()


def status_of(answer):
    try:
        return int(answer.split(b" ", 2)[1])
    except (IndexError, ValueError):
        return 0


def headers_of(answer):
    head = answer.split(b"\r\n\r\n", 1)[0].decode("latin-1").split("\r\n")[1:]
    return {line.split(":", 1)[0].strip().lower(): line.split(":", 1)[1].strip()
            for line in head if ":" in line}


def read_response(s):
    """One whole response with a Content-Length body from socket `s`."""
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = s.recv(65536)
        if not chunk:
            return data
        data += chunk
    head, body = data.split(b"\r\n\r\n", 1)
    length = int(headers_of(data).get("content-length", "0"))
    while len(body) < length:
        chunk = s.recv(65536)
        if not chunk:
            break
        body += chunk
    return head + b"\r\n\r\n" + body


SMUGGLED = b"GET /metrics HTTP/1.1\r\nHost: h\r\n\r\n"


class FramingJudge(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.d = Daemon()

    @classmethod
    def tearDownClass(cls):
        cls.d.stop()

    def assert_refused_once(self, request, status=400):
        answer, closed = exchange(self.d.port, request)
        self.assertEqual(status_of(answer), status, answer[:300])
        self.assertEqual(answer.count(b"HTTP/1.1 "), 1, answer[:600])  # no smuggled answer
        self.assertNotIn(b"brdfmap_", answer)  # the metrics never ran
        self.assertTrue(closed, "the connection was left open")
        self.assertIn(b"application/problem+json", answer)
        return answer

    def test_d1_bad_chunk_size_on_every_route_closes(self):
        for method, path in [("POST", "/livez"), ("POST", "/nope"), ("POST", "/v1/fits/abc"),
                             ("POST", "/v1/fits"), ("PUT", "/v1/fits"), ("PATCH", "/readyz")]:
            with self.subTest(method=method, path=path):
                self.assert_refused_once(
                    f"{method} {path} HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n"
                    .encode() + b"zz\r\n" + SMUGGLED)
                self.assert_refused_once(
                    f"{method} {path} HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n"
                    .encode() + b"5 x\r\nhello\r\n0\r\n\r\n" + SMUGGLED)

    def test_d2_chunk_data_not_followed_by_crlf_closes(self):
        for path in ["/v1/fits", "/livez", "/v1/fits/abc/evaluate"]:
            with self.subTest(path=path):
                head = f"POST {path} HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n".encode()
                self.assert_refused_once(head + b"5\r\nhello" + SMUGGLED)
                self.assert_refused_once(head + b"3\r\nhello\r\n0\r\n\r\n" + SMUGGLED)
                # Trailer fields (httplib 0.11.4 cannot read them) are refused too.
                self.assert_refused_once(head + b"5\r\nhello\r\n0\r\nX-T: 1\r\n\r\n" + SMUGGLED)

    def test_d3_ambiguous_heads_close(self):
        body = SMUGGLED
        cases = {
            "whitespace before the colon":
                b"POST /livez HTTP/1.1\r\nHost: h\r\nContent-Length : %d\r\n\r\n" % len(body) + body,
            "tab before the colon":
                b"GET /livez HTTP/1.1\r\nHost: h\r\nContent-Length\t: %d\r\n\r\n" % len(body) + body,
            "obs-fold":
                b"GET /livez HTTP/1.1\r\nHost: h\r\nX-A: 1\r\n Content-Length: %d\r\n\r\n" % len(body) + body,
            "bare LF": b"GET /livez HTTP/1.1\nHost: h\n\n" + body,
            "bare CR": b"GET /livez HTTP/1.1\rHost: h\r\n\r\n" + body,
            "duplicate equal Content-Length":
                b"POST /v1/fits HTTP/1.1\r\nHost: h\r\nContent-Length: 3\r\nContent-Length: 3\r\n\r\nabc" + body,
            "Content-Length list": b"POST /v1/fits HTTP/1.1\r\nHost: h\r\nContent-Length: 3, 3\r\n\r\nabc" + body,
            "chunked twice":
                b"POST /v1/fits HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked, chunked\r\n\r\n0\r\n\r\n" + body,
            "chunked on HTTP/1.0":
                b"POST /v1/fits HTTP/1.0\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n" + body,
            "two Host headers": b"GET /livez HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n" + body,
            "a line without a colon": b"GET /livez HTTP/1.1\r\nHost: h\r\nBroken\r\n\r\n" + body,
            "two spaces in the request line": b"GET  /livez HTTP/1.1\r\nHost: h\r\n\r\n" + body,
        }
        for name, request in cases.items():
            with self.subTest(case=name):
                self.assert_refused_once(request)

    def test_d4_chunked_bodies_bounded_while_read(self):
        # Token-exempt /livez: its body is read by no handler, bounded small.
        answer, closed = exchange(self.d.port, b"POST /livez HTTP/1.1\r\nHost: h\r\n"
                                  b"Transfer-Encoding: chunked\r\n\r\n" + b"c800000\r\n" + b"x" * 65536)
        self.assertEqual(status_of(answer), 413, answer[:300])
        self.assertTrue(closed)
        # Many small chunks add up: refused once past the limit, not after the client is done.
        s = socket.create_connection(("127.0.0.1", self.d.port), timeout=5)
        s.sendall(b"POST /livez HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n")
        sent = 0
        try:
            while sent < (64 << 20):
                s.sendall(b"1000\r\n" + b"y" * 4096 + b"\r\n")
                sent += 4096
        except OSError:
            pass
        answer = read_until_closed(s)
        s.close()
        self.assertEqual(status_of(answer), 413, answer[:300])
        self.assertLess(sent, 8 << 20, "the daemon read far past the body limit")
        # A chunk-size line without an end: refused within its bound.
        s = socket.create_connection(("127.0.0.1", self.d.port), timeout=5)
        s.sendall(b"POST /v1/fits HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n")
        sent = 0
        try:
            while sent < (64 << 20):
                s.sendall(b"0" * 65536)
                sent += 65536
        except OSError:
            pass
        s.close()
        self.assertLess(sent, 8 << 20, "the daemon buffered a chunk-size line without bound")

    def test_d4_first_chunk_sent_with_the_head_bounded_small(self):
        # The first chunk-size line in the same packet as the head is judged before the route's
        # 64 KiB bound is known: a 32 MiB chunk (under --max-upload-bytes) on a route that reads
        # no body was accepted and buffered whole (VmRSS +32 MiB) instead of refused 413.
        for path in (b"/livez", b"/v1/nothing", b"/v1/fits/0123456789abcdef"):
            with self.subTest(path=path):
                s = socket.create_connection(("127.0.0.1", self.d.port), timeout=5)
                s.sendall(b"POST " + path + b" HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n"
                          b"2000000\r\n")
                sent = 0
                try:
                    while sent < (32 << 20):
                        s.sendall(b"z" * 65536)
                        sent += 65536
                except OSError:
                    pass
                answer = read_until_closed(s)
                s.close()
                self.assertEqual(status_of(answer), 413, answer[:300])
                self.assertIn(b"65536", answer)
                self.assertLess(sent, 8 << 20, "the daemon read the chunk past the 64 KiB bound")

    def test_a_good_chunked_request_and_keep_alive_still_work(self):
        s = socket.create_connection(("127.0.0.1", self.d.port), timeout=5)
        s.sendall(b"GET /livez HTTP/1.1\r\nHost: h\r\n\r\n")
        first = read_response(s)
        self.assertEqual(status_of(first), 200, first)
        self.assertNotEqual(headers_of(first).get("connection"), "close")
        s.sendall(b"GET /readyz HTTP/1.1\r\nHost: h\r\n\r\n")
        second = read_response(s)
        self.assertEqual(status_of(second), 200, second)
        s.close()
        table = b"theta_i,phi_i,theta_o,phi_o,r,g,b\n" + b"".join(
            b"%d,0,%d,180,0.5,0.5,0.5\n" % (ti, to) for ti in range(0, 80, 10) for to in range(0, 80, 10))
        chunks = b"".join(b"%x;ext=1\r\n" % len(table[i:i + 100]) + table[i:i + 100] + b"\r\n"
                          for i in range(0, len(table), 100))
        answer, _ = exchange(self.d.port, b"POST /v1/fits HTTP/1.1\r\nHost: h\r\nContent-Type: text/csv\r\n"
                             b"Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n" + chunks + b"0\r\n\r\n")
        self.assertEqual(status_of(answer), 202, answer[:400])

    def test_d10_idempotency_key_compared_as_sent(self):
        table = b"theta_i,phi_i,theta_o,phi_o,r,g,b\n" + b"".join(
            b"%d,0,%d,180,0.5,0.5,0.5\n" % (ti, to) for ti in range(0, 80, 10) for to in range(0, 80, 10))
        ids = []
        for key in [b"key%41", b"keyA", b"key%41"]:
            answer, _ = exchange(self.d.port, b"POST /v1/fits HTTP/1.1\r\nHost: h\r\nContent-Type: text/csv\r\n"
                                 b"Idempotency-Key: " + key + b"\r\nConnection: close\r\nContent-Length: %d\r\n\r\n"
                                 % len(table) + table)
            self.assertIn(status_of(answer), (200, 202), answer[:300])
            ids.append(answer.split(b'"id":"', 1)[1].split(b'"', 1)[0])
        self.assertNotEqual(ids[0], ids[1], "two keys that differ as sent named one job")
        self.assertEqual(ids[0], ids[2], "the same key as sent is a replay")

    def test_nosniff_on_every_answer(self):
        for request in [b"GET /livez HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n",
                        b"GET /nope HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n",
                        b"DELETE /livez HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n",
                        b"GET /v1/fits?bogus=1 HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n",
                        b"GET /livez HTTP/1.1\nHost: h\n\n",
                        b"GET /" + b"a" * 9000 + b" HTTP/1.1\r\nHost: h\r\n\r\n"]:
            with self.subTest(request=request[:40]):
                answer, _ = exchange(self.d.port, request)
                self.assertGreater(status_of(answer), 0, answer)
                self.assertEqual(headers_of(answer).get("x-content-type-options"), "nosniff", answer[:400])


class MeasuredPreviewOfScatteredUpload(unittest.TestCase):
    def test_409_before_and_after_the_upload_is_known_ungridded(self):
        # The second answer comes from what the first parse learnt (no parse of the upload).
        d = Daemon(workers="1")
        try:
            rows = b"theta_i,phi_i,theta_o,phi_o,r,g,b\n" + b"".join(
                b"%.3f,%.3f,%.3f,%.3f,0.3,0.3,0.3\n" % ((i * 7.3) % 80, (i * 53.1) % 360, (i * 3.7) % 80,
                                                        (i * 97.9) % 360) for i in range(400))
            answer, _ = exchange(d.port, b"POST /v1/fits?quality=draft HTTP/1.1\r\nHost: h\r\n"
                                 b"Content-Type: text/csv\r\nConnection: close\r\nContent-Length: %d\r\n\r\n"
                                 % len(rows) + rows)
            self.assertEqual(status_of(answer), 202, answer[:300])
            job = answer.split(b'"id":"', 1)[1].split(b'"', 1)[0].decode()
            deadline = time.time() + 60
            while time.time() < deadline:
                answer, _ = exchange(d.port, f"GET /v1/fits/{job} HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n".encode())
                if b'"status":"succeeded"' in answer:
                    break
                time.sleep(0.1)
            self.assertIn(b'"status":"succeeded"', answer)
            for _ in range(2):
                answer, _ = exchange(d.port, f"GET /v1/fits/{job}/preview.png?source=measured&size=64 HTTP/1.1"
                                     "\r\nHost: h\r\nConnection: close\r\n\r\n".encode())
                self.assertEqual(status_of(answer), 409, answer[:300])
                self.assertIn(b"not-gridded", answer)
        finally:
            d.stop()


class HeaderValuesAsSent(unittest.TestCase):
    """Every header value the service reads is taken as sent: httplib percent-decodes header
    values, so '%22' in If-None-Match would match a quote, 'text%2Fcsv' would be text/csv."""

    @classmethod
    def setUpClass(cls):
        cls.d = Daemon(workers="1")
        table = b"theta_i,phi_i,theta_o,phi_o,r,g,b\n" + b"".join(
            b"%d,0,%d,180,0.5,0.5,0.5\n" % (ti, to) for ti in range(0, 80, 10) for to in range(0, 80, 10))
        cls.table = table
        answer, _ = exchange(cls.d.port, b"POST /v1/fits?quality=draft HTTP/1.1\r\nHost: h\r\n"
                             b"Content-Type: text/csv\r\nConnection: close\r\nContent-Length: %d\r\n\r\n"
                             % len(table) + table)
        cls.job = answer.split(b'"id":"', 1)[1].split(b'"', 1)[0].decode()
        deadline = time.time() + 60
        while time.time() < deadline:
            answer, _ = exchange(cls.d.port, f"GET /v1/fits/{cls.job} HTTP/1.1\r\nHost: h\r\n"
                                 "Connection: close\r\n\r\n".encode())
            if b'"status":"succeeded"' in answer:
                break
            time.sleep(0.1)

    @classmethod
    def tearDownClass(cls):
        cls.d.stop()

    def get(self, path, extra=""):
        answer, _ = exchange(self.d.port, f"GET {path} HTTP/1.1\r\nHost: h\r\n{extra}"
                             "Connection: close\r\n\r\n".encode())
        return answer

    def post(self, path, body, extra):
        answer, _ = exchange(self.d.port, f"POST {path} HTTP/1.1\r\nHost: h\r\n{extra}"
                             f"Connection: close\r\nContent-Length: {len(body)}\r\n\r\n".encode() + body)
        return answer

    def test_if_none_match_as_sent(self):
        path = f"/v1/fits/{self.job}/preview.png?size=16"
        first = self.get(path)
        self.assertEqual(status_of(first), 200, first[:300])
        etag = headers_of(first)["etag"]
        self.assertEqual(status_of(self.get(path, f"If-None-Match: {etag}\r\n")), 304)
        encoded = etag.replace('"', "%22")
        self.assertEqual(status_of(self.get(path, f"If-None-Match: {encoded}\r\n")), 200,
                         "an entity tag that matches only once percent-decoded")

    def test_content_type_as_sent(self):
        answer = self.post("/v1/fits?quality=draft", self.table, "Content-Type: text%2Fcsv\r\n")
        self.assertEqual(status_of(answer), 415, answer[:300])
        self.assertIn(b"text%2fcsv", answer.lower())
        answer = self.post(f"/v1/fits/{self.job}/evaluate", b"theta_i,phi_i,theta_o,phi_o\n10,0,10,180\n",
                           "Content-Type: text%2Fcsv\r\n")
        self.assertEqual(status_of(answer), 415, answer[:300])

    def test_content_encoding_as_sent(self):
        answer = self.post("/v1/fits?quality=draft", self.table,
                           "Content-Type: text/csv\r\nContent-Encoding: identit%79\r\n")
        self.assertEqual(status_of(answer), 415, answer[:300])

    def test_prefer_as_sent(self):
        # 'wait%3D5' is not the preference wait=5: the upload is answered 202 at once.
        answer = self.post("/v1/fits?quality=draft", self.table + b"5,0,5,180,0.5,0.5,0.5\n",
                           "Content-Type: text/csv\r\nPrefer: wait%3D5\r\n")
        self.assertEqual(status_of(answer), 202, answer[:300])
        self.assertNotIn("preference-applied", headers_of(answer))

    def test_request_id_as_sent(self):
        answer = self.get("/livez", "X-Request-ID: abc%41\r\n")
        self.assertNotEqual(headers_of(answer).get("x-request-id"), "abcA")
        answer = self.get("/livez", "X-Request-ID: abc-1\r\n")
        self.assertEqual(headers_of(answer).get("x-request-id"), "abc-1")


class TokenAsSent(unittest.TestCase):
    def test_d10_token_compared_as_sent(self):
        d = None
        token_dir = tempfile.mkdtemp(prefix="brdfmap-token-")
        try:
            path = os.path.join(token_dir, "token")
            with open(path, "w") as f:
                f.write(TOKEN + "\n")
            d = Daemon(["--token-file", path])

            def list_with(auth):
                answer, _ = exchange(d.port, f"GET /v1/fits HTTP/1.1\r\nHost: h\r\nAuthorization: {auth}"
                                     "\r\nConnection: close\r\n\r\n".encode())
                return status_of(answer)

            self.assertEqual(list_with("Bearer " + TOKEN), 200)
            self.assertEqual(list_with("Bearer ab%2541cd"), 401)  # decodes to the token
            self.assertEqual(list_with("Bearer abAcd"), 401)
            answer, closed = exchange(d.port, ("GET /v1/fits HTTP/1.1\r\nHost: h\r\nAuthorization: Bearer x"
                                               "\r\nAuthorization: Bearer " + TOKEN + "\r\n\r\n").encode())
            self.assertEqual(status_of(answer), 400)
            self.assertTrue(closed)
        finally:
            if d:
                d.stop()
            shutil.rmtree(token_dir, ignore_errors=True)


if __name__ == "__main__":
    BRDFMAPD = sys.argv.pop(1)
    unittest.main(verbosity=2)
