#!/usr/bin/env python3
"""The Python client (clients/python/brdfmap_client.py) against a real brdfmapd.

Usage: test_client.py BRDFMAPD BRDFMAP_CLI [unittest arguments]

Starts brdfmapd on a free loopback port (--port 0) with a temporary data directory and a
bearer token, makes a small synthetic table with the CLI, and runs the client's operations and
its command line against the daemon.
"""

import json
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLIENT = os.path.join(ROOT, "clients", "python", "brdfmap_client.py")
sys.path.insert(0, os.path.dirname(CLIENT))

import brdfmap_client  # noqa: E402
from brdfmap_client import BrdfmapError, Client  # noqa: E402

TOKEN = "client-test-token"
# The Debian interpreter, whose site packages hold setuptools and wheel (the package's build).
SYSTEM_PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DAEMON = CLI = DAEMON_ARG = None


class Daemon:
    """brdfmapd as a child process on a free port."""

    def __init__(self, binary):
        self.work = tempfile.mkdtemp(prefix="brdfmap-client-")
        self.log = open(os.path.join(self.work, "daemon.log"), "wb")
        env = dict(os.environ, BRDFMAP_TOKEN=TOKEN)
        self.process = subprocess.Popen(
            [binary, "--host", "127.0.0.1", "--port", "0", "--data-dir", os.path.join(self.work, "var"),
             "--workers", "2"],
            stdout=subprocess.PIPE, stderr=self.log, env=env)
        line = self.process.stdout.readline().decode("utf-8", "replace")
        match = re.match(r"brdfmapd listening on (http://127\.0\.0\.1:\d+)", line)
        if not match:
            self.stop()
            raise RuntimeError("brdfmapd did not start: %r (log: %s)" % (line, self.log_text()))
        self.url = match.group(1)

    def log_text(self):
        self.log.flush()
        with open(os.path.join(self.work, "daemon.log"), "rb") as handle:
            return handle.read().decode("utf-8", "replace")[-4000:]

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()
        shutil.rmtree(self.work, ignore_errors=True)


def setUpModule():
    global DAEMON
    DAEMON = Daemon(os.path.realpath(DAEMON_ARG))


def tearDownModule():
    if DAEMON is not None:
        DAEMON.stop()


class ClientTest(unittest.TestCase):
    """One shared fit of a synthetic anisotropic GGX table (draft quality)."""

    fit_id = None

    @classmethod
    def setUpClass(cls):
        cls.client = Client(DAEMON.url, token=TOKEN)
        cls.table = os.path.join(DAEMON.work, "demo.csv")
        subprocess.run([CLI, "synth", "--model", "ggx", "--grid", "15,75,30", "--alpha-x", "0.3", "--alpha-y", "0.15",
                        "--out", cls.table], check=True, stdout=subprocess.DEVNULL)
        cls.progress = []
        fit = cls.client.upload(cls.table, quality="draft")
        cls.accepted = fit
        cls.finished = cls.client.wait(fit["id"], timeout=300, interval=0.2, progress=cls.progress.append)
        cls.fit_id = fit["id"]

    def test_upload_is_accepted_and_waits_to_success(self):
        self.assertRegex(self.accepted["id"], r"^[0-9a-f]{16}$")
        self.assertIn(self.accepted["status"], ("queued", "running", "succeeded"))
        self.assertEqual(self.finished["status"], "succeeded")
        # The progress callback saw every poll, the last one finished.
        self.assertGreaterEqual(len(self.progress), 1)
        self.assertEqual(self.progress[-1]["status"], "succeeded")
        self.assertEqual(self.finished["result"]["schema"], "brdfmap.fit/1")

    def test_parameters_have_the_fitted_fields(self):
        parameters = self.client.parameters(self.fit_id)
        for key in ("rho_d", "fresnel_r0", "fresnel_rise"):
            self.assertEqual(len(parameters[key]), 3, key)
            self.assertTrue(all(isinstance(v, float) or isinstance(v, int) for v in parameters[key]), key)
        self.assertEqual(len(parameters["lobes"]), 1)
        lobe = parameters["lobes"][0]
        self.assertEqual(lobe["form"], "elliptical")
        # The synthetic table's lobe is anisotropic (0.3 by 0.15): so is the fit.
        self.assertGreater(lobe["alpha_x"], 0.0)
        self.assertGreater(lobe["alpha_y"], 0.0)
        ratio = max(lobe["alpha_x"], lobe["alpha_y"]) / min(lobe["alpha_x"], lobe["alpha_y"])
        self.assertGreater(ratio, 1.5)

    def test_evaluate_returns_one_value_per_direction(self):
        directions = [[30, 0, 30, 180], [45, 90, 20, 270], [10, 0, 60, 200], [0, 0, 0, 0], [60, 30, 50, 210]]
        values = self.client.evaluate(self.fit_id, directions)
        rows = values.tolist() if hasattr(values, "tolist") else values
        self.assertEqual(len(rows), len(directions))
        for row in rows:
            self.assertEqual(len(row), 3)
            self.assertTrue(all(math.isfinite(v) and v >= 0.0 for v in row))
        # Reciprocity: swapping the directions gives the same value.
        swapped = self.client.evaluate(self.fit_id, [[45, 90, 20, 270], [20, 270, 45, 90]])
        swapped = swapped.tolist() if hasattr(swapped, "tolist") else swapped
        for a, b in zip(swapped[0], swapped[1]):
            self.assertAlmostEqual(a, b, delta=1e-9 * max(abs(a), 1.0))
        # The specular peak is brighter than off-specular.
        self.assertGreater(rows[0][1], rows[2][1])

    def test_evaluate_returns_an_array_when_numpy_is_there(self):
        if brdfmap_client.numpy is None:
            self.assertIsInstance(self.client.evaluate(self.fit_id, [[30, 0, 30, 180]]), list)
        else:
            values = self.client.evaluate(self.fit_id, brdfmap_client.numpy.array([[30, 0, 30, 180]] * 2))
            self.assertEqual(values.shape, (2, 3))

    def test_previews_and_plots_are_png(self):
        png = self.client.preview(self.fit_id, lights=[(30, 0)], size=64)
        self.assertTrue(png.startswith(PNG_SIGNATURE))
        self.assertTrue(self.client.plot(self.fit_id, "slices", size=256).startswith(PNG_SIGNATURE))

    def test_exports(self):
        shader, notes = self.client.export(self.fit_id, "brdf-explorer")
        self.assertTrue(shader.startswith(b"analytic\n"))
        self.assertIn(b"vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)", shader)
        self.assertIn("BRDF Explorer", notes)
        material, notes = self.client.export(self.fit_id, "mitsuba")
        self.assertIn(b"<bsdf", material)
        self.assertIn("relRMS", notes)
        with self.assertRaises(BrdfmapError) as caught:
            self.client.export(self.fit_id, "povray")
        self.assertEqual(caught.exception.status, 400)
        self.assertIn("brdf-explorer", caught.exception.detail)

    def test_table(self):
        text = self.client.table_file(self.fit_id, theta_step=30, phi_step=90).decode("utf-8")
        lines = [line for line in text.splitlines() if not line.startswith("#")]
        self.assertEqual(lines[0], "theta_i,phi_i,theta_o,phi_o,r,g,b")
        # table() is the same grid as rows of numbers (an array when numpy is there).
        rows = self.client.table(self.fit_id, theta_step=30, phi_step=90)
        if brdfmap_client.numpy is not None:
            self.assertEqual(rows.shape, (len(lines) - 1, 7))
            rows = rows.tolist()
        self.assertEqual(len(rows), len(lines) - 1)
        self.assertGreater(len(rows), 10)
        first = [float(v) for v in lines[1].split(",")]
        for a, b in zip(rows[0], first):
            self.assertAlmostEqual(a, b, delta=1e-12 * max(1.0, abs(b)))
        # The values are the fit's own: evaluate() at the row's directions gives them.
        value = self.client.evaluate(self.fit_id, [rows[5][:4]])
        value = value.tolist() if hasattr(value, "tolist") else value
        for a, b in zip(value[0], rows[5][4:]):
            self.assertAlmostEqual(a, b, delta=1e-6 * max(1.0, abs(b)))

    def test_a_refused_connection_is_one_line(self):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            closed = "http://127.0.0.1:%d" % probe.getsockname()[1]
        with self.assertRaises(brdfmap_client.ConnectionFailed) as caught:
            Client(closed, timeout=5).get(self.fit_id)
        self.assertIn(closed, str(caught.exception))
        self.assertNotIn("\n", str(caught.exception))
        self.assertFalse(Client(closed, timeout=5).ready())
        env = dict(os.environ, BRDFMAP_URL=closed)
        failed = subprocess.run([sys.executable, CLIENT, "list"], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, timeout=60)
        self.assertEqual(failed.returncode, 1)
        lines = failed.stderr.decode().strip().splitlines()
        self.assertEqual(len(lines), 1, failed.stderr.decode())
        self.assertTrue(lines[0].startswith("error: cannot reach " + closed), lines[0])

    def test_the_package_installs_and_runs(self):
        # pip install ./clients/python offline: a venv that sees the system's setuptools.
        venv = os.path.join(DAEMON.work, "venv")
        subprocess.run([SYSTEM_PYTHON, "-m", "venv", "--system-site-packages", venv], check=True,
                       stdout=subprocess.DEVNULL)
        python = os.path.join(venv, "bin", "python")
        # A copy, so that the build's files (build/, *.egg-info) stay out of the source tree.
        source = os.path.join(DAEMON.work, "client-source")
        shutil.copytree(os.path.join(ROOT, "clients", "python"), source,
                        ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
        installed = subprocess.run(
            [python, "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-deps",
             "--quiet", "--disable-pip-version-check", source],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=300)
        self.assertEqual(installed.returncode, 0, installed.stdout.decode())
        # The module comes from the venv, not from the source folder.
        where = subprocess.run([python, "-c", "import brdfmap_client; print(brdfmap_client.__file__)"],
                               cwd=DAEMON.work, check=True, stdout=subprocess.PIPE).stdout.decode()
        self.assertTrue(where.strip().startswith(venv), where)
        env = dict(os.environ, BRDFMAP_URL=DAEMON.url, BRDFMAP_TOKEN=TOKEN)
        listed = subprocess.run([os.path.join(venv, "bin", "brdfmap-client"), "list"], env=env,
                                cwd=DAEMON.work, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
        self.assertEqual(listed.returncode, 0, listed.stderr.decode())
        self.assertIn(self.fit_id, listed.stdout.decode())

    def test_a_bad_table_raises_with_the_problem_detail(self):
        with self.assertRaises(BrdfmapError) as caught:
            self.client.upload(b"theta_i,phi_i,theta_o,phi_o,r,g,b\n10,0,10,180,0.5\n", content_type="text/csv",
                               name="broken.csv")
        error = caught.exception
        self.assertEqual(error.status, 400)
        self.assertIn("line 2", error.detail)
        self.assertIn("broken.csv", error.detail)
        self.assertIn(error.detail, str(error))
        self.assertTrue(error.type.startswith("/problems/"))

    def test_an_unknown_option_is_refused(self):
        with self.assertRaises(BrdfmapError) as caught:
            self.client.upload(self.table, quality="best")
        self.assertEqual(caught.exception.status, 400)
        self.assertIn("quality", caught.exception.detail)

    def test_no_token_is_a_401(self):
        with self.assertRaises(BrdfmapError) as caught:
            Client(DAEMON.url).get(self.fit_id)
        self.assertEqual(caught.exception.status, 401)

    def test_unknown_fit_is_a_404(self):
        with self.assertRaises(BrdfmapError) as caught:
            self.client.get("0123456789abcdef")
        self.assertEqual(caught.exception.status, 404)

    def test_idempotent_upload_returns_the_first_job(self):
        first = self.client.upload(self.table, quality="draft", idempotency_key="client-test-1")
        again = self.client.upload(self.table, quality="draft", idempotency_key="client-test-1")
        self.assertEqual(first["id"], again["id"])
        with self.assertRaises(BrdfmapError) as caught:
            self.client.upload(self.table, quality="standard", idempotency_key="client-test-1")
        self.assertEqual(caught.exception.status, 422)
        # Deleting a queued or running fit cancels it; a finished one is removed.
        deleted = self.client.delete(first["id"])
        if deleted is None:
            with self.assertRaises(BrdfmapError) as caught:
                self.client.get(first["id"])
            self.assertEqual(caught.exception.status, 404)
        else:
            self.assertEqual(deleted["status"], "cancelled")
            with self.assertRaises(brdfmap_client.FitFailed) as caught:
                self.client.wait(first["id"], timeout=60, interval=0.1)
            self.assertEqual(caught.exception.fit["status"], "cancelled")

    def test_list_contains_the_fit(self):
        self.assertIn(self.fit_id, [fit["id"] for fit in self.client.list()])

    def test_openapi_is_the_repository_file(self):
        with open(os.path.join(ROOT, "api", "openapi.yaml"), encoding="utf-8") as handle:
            self.assertEqual(self.client.openapi(), handle.read())

    def run_cli(self, *args, check=True):
        env = dict(os.environ, BRDFMAP_URL=DAEMON.url, BRDFMAP_TOKEN=TOKEN)
        return subprocess.run([sys.executable, CLIENT] + list(args), env=env, check=check,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=300)

    def test_command_line(self):
        done = self.run_cli("upload", self.table, "--wait", "-O", "quality=draft")
        fit_id = done.stdout.decode().strip()
        self.assertRegex(fit_id, r"^[0-9a-f]{16}$")
        self.assertIn("succeeded", done.stderr.decode())
        parameters = json.loads(self.run_cli("parameters", fit_id).stdout)
        self.assertEqual(len(parameters["rho_d"]), 3)
        directions = os.path.join(DAEMON.work, "directions.csv")
        with open(directions, "w", encoding="utf-8") as handle:
            handle.write("theta_i,phi_i,theta_o,phi_o\n30,0,30,180\n45,90,20,270\n")
        lines = self.run_cli("evaluate", fit_id, directions).stdout.decode().splitlines()
        self.assertEqual(lines[0], "theta_i,phi_i,theta_o,phi_o,r,g,b")
        self.assertEqual(len(lines), 3)
        self.assertEqual(len(lines[1].split(",")), 7)
        out = os.path.join(DAEMON.work, "cli.brdf")
        self.run_cli("export", fit_id, "--to", "brdf-explorer", "-o", out)
        with open(out, "rb") as handle:
            self.assertTrue(handle.read().startswith(b"analytic\n"))
        png = os.path.join(DAEMON.work, "cli.png")
        self.run_cli("preview", fit_id, "-o", png, "--light", "30,0", "--size", "32")
        with open(png, "rb") as handle:
            self.assertTrue(handle.read().startswith(PNG_SIGNATURE))
        failed = self.run_cli("parameters", "0123456789abcdef", check=False)
        self.assertEqual(failed.returncode, 1)
        self.assertIn("404", failed.stderr.decode())


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: test_client.py BRDFMAPD BRDFMAP_CLI [unittest arguments]")
    DAEMON_ARG = sys.argv[1]
    CLI = os.path.realpath(sys.argv[2])
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
