#!/usr/bin/env python3
"""A client for brdfmapd, the brdfmap fitting service (api/openapi.yaml).

Standard library only; when numpy is importable, evaluate() returns an (n, 3) array and
table() an (n, 7) array (else lists of rows). Installable: pip install ./clients/python
(clients/python/README.md).

    from brdfmap_client import Client
    client = Client("http://127.0.0.1:8080", token=None)
    fit = client.upload("measured.csv", quality="draft")
    fit = client.wait(fit["id"], progress=print_progress)
    parameters = client.parameters(fit["id"])
    values = client.evaluate(fit["id"], [[30, 0, 30, 180], [45, 90, 20, 270]])
    rows = client.table(fit["id"], theta_step=15, phi_step=30)   # theta_i, phi_i, ..., r, g, b
    png = client.preview(fit["id"], lights=[(30, 0)], size=256)
    text, notes = client.export(fit["id"], "brdf-explorer")

Every error answer of the service (an RFC 9457 problem document) raises BrdfmapError with its
status, type, title and detail; a service that cannot be reached (connection refused, unknown
host, timeout) raises ConnectionFailed, whose message is one line.

The command line (`python3 brdfmap_client.py --help`) offers the same operations.
"""

import argparse
import json
import math
import os
import socket
import sys
import time
import urllib.error
import urllib.parse
import urllib.request

try:  # optional: arrays from evaluate()
    import numpy
except ImportError:  # pragma: no cover - depends on the machine
    numpy = None

__all__ = ["Client", "BrdfmapError", "ConnectionFailed", "FitFailed"]

FINISHED = ("succeeded", "failed", "cancelled")

_CONTENT_TYPES = {".csv": "text/csv", ".json": "application/json"}


class BrdfmapError(Exception):
    """An error answer of the service: its HTTP status and problem document."""

    def __init__(self, status, problem, method="", url=""):
        self.status = status
        self.problem = problem if isinstance(problem, dict) else {}
        self.type = self.problem.get("type", "about:blank")
        self.title = self.problem.get("title", "")
        self.detail = self.problem.get("detail", "" if isinstance(problem, dict) else str(problem))
        self.request_id = self.problem.get("request_id", "")
        self.method = method
        self.url = url
        super().__init__("%s %s: %d %s: %s" % (method, url, status, self.title, self.detail))


class ConnectionFailed(Exception):
    """The service could not be reached: `url` and the reason, in one line."""

    def __init__(self, url, reason):
        self.url = url
        self.reason = reason
        super().__init__("cannot reach %s: %s" % (url, reason))


class FitFailed(Exception):
    """wait() found the fit failed or cancelled; `fit` is its resource."""

    def __init__(self, fit):
        self.fit = fit
        super().__init__("fit %s %s: %s" % (fit.get("id"), fit.get("status"), fit.get("error", "")))


class Client:
    """One brdfmapd. `token`: the bearer token when the service runs with one."""

    def __init__(self, url="http://127.0.0.1:8080", token=None, timeout=120.0):
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout

    # -- HTTP ---------------------------------------------------------------------------------

    def request(self, method, path, query=None, body=None, headers=None):
        """Sends one request; returns (status, headers, body bytes). Raises BrdfmapError."""
        url = self.url + path
        if query:
            url += "?" + urllib.parse.urlencode(query, doseq=True)
        all_headers = dict(headers or {})
        if self.token:
            all_headers["Authorization"] = "Bearer " + self.token
        req = urllib.request.Request(url, data=body, method=method, headers=all_headers)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as answer:
                return answer.status, answer.headers, answer.read()
        except urllib.error.HTTPError as error:
            raw = error.read()
            try:
                problem = json.loads(raw.decode("utf-8"))
            except ValueError:
                problem = raw.decode("utf-8", "replace")
            raise BrdfmapError(error.code, problem, method, path) from None
        except urllib.error.URLError as error:
            reason = error.reason
            text = getattr(reason, "strerror", None) or str(reason)
            raise ConnectionFailed(self.url, text) from None
        except (ConnectionError, socket.timeout) as error:
            raise ConnectionFailed(self.url, getattr(error, "strerror", None) or str(error) or
                                   type(error).__name__) from None

    def _json(self, method, path, query=None, body=None, headers=None):
        _, _, raw = self.request(method, path, query, body, headers)
        return json.loads(raw.decode("utf-8")) if raw else None

    # -- fits ---------------------------------------------------------------------------------

    def upload(self, table, content_type=None, idempotency_key=None, wait=None, **options):
        """Uploads a table and queues a fit; returns the job resource (a dict).

        `table`: a path or the bytes of the file. `content_type`: text/csv, application/json or
        application/octet-stream; from a path's extension when not given (octet-stream with
        format=auto for other files). `options`: the query parameters of POST /v1/fits
        (quality, density, profile, format, encoding, name, ...). `wait`: seconds (<= 60) to
        wait for the fit within the request (Prefer: wait=N).
        """
        if isinstance(table, (bytes, bytearray)):
            body = bytes(table)
            options.setdefault("name", "upload")
        else:
            with open(table, "rb") as handle:
                body = handle.read()
            options.setdefault("name", os.path.basename(str(table)))
            if content_type is None:
                content_type = _CONTENT_TYPES.get(os.path.splitext(str(table))[1].lower())
        headers = {"Content-Type": content_type or "application/octet-stream"}
        if idempotency_key is not None:
            headers["Idempotency-Key"] = idempotency_key
        if wait is not None:
            headers["Prefer"] = "wait=%d" % wait
        query = {k: _query_value(v) for k, v in options.items() if v is not None}
        return self._json("POST", "/v1/fits", query, body, headers)

    def get(self, fit_id):
        """The job resource: status, progress, timings and, when finished, `result`."""
        return self._json("GET", "/v1/fits/" + fit_id)

    def list(self, status=None, limit=None):
        """Every fit, newest first (follows the pages)."""
        query = {}
        if status:
            query["status"] = status
        if limit:
            query["limit"] = limit
        path = "/v1/fits"
        while True:
            page = self._json("GET", path, query)
            for fit in page["fits"]:
                yield fit
            following = page.get("links", {}).get("next")
            if not following:
                return
            parts = urllib.parse.urlsplit(following)
            path, query = parts.path, urllib.parse.parse_qs(parts.query)

    def delete(self, fit_id):
        """Cancels a queued or running fit (returns its resource, status cancelled; a running
        fit may still read as running for a moment until its worker stops) or removes a
        finished one (returns None)."""
        status, _, raw = self.request("DELETE", "/v1/fits/" + fit_id)
        return json.loads(raw.decode("utf-8")) if status == 200 and raw else None

    def wait(self, fit_id, timeout=None, interval=0.5, progress=None):
        """Polls until the fit is finished; returns the resource of a succeeded fit.

        `progress(fit)` is called with the resource after every poll (also the last one).
        Raises FitFailed when the fit failed or was cancelled, TimeoutError after `timeout`
        seconds (None: no limit).
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            fit = self.get(fit_id)
            if progress is not None:
                progress(fit)
            if fit["status"] in FINISHED:
                if fit["status"] != "succeeded":
                    raise FitFailed(fit)
                return fit
            if deadline is not None and time.monotonic() >= deadline:
                raise TimeoutError("fit %s still %s after %g s" % (fit_id, fit["status"], timeout))
            time.sleep(interval)

    # -- results ------------------------------------------------------------------------------

    def result(self, fit_id):
        """The fit.json document of a finished fit (schema brdfmap.fit/1)."""
        fit = self.get(fit_id)
        if "result" not in fit:
            raise BrdfmapError(409, {"title": "Conflict",
                                     "detail": "fit %s is %s: no result yet" % (fit_id, fit["status"])},
                               "GET", "/v1/fits/" + fit_id)
        return fit["result"]

    def parameters(self, fit_id):
        """The fitted parameters: rho_d, fresnel_r0, fresnel_rise, lobes."""
        return self.result(fit_id)["parameters"]

    def evaluate(self, fit_id, directions):
        """f_r (r, g, b) at direction pairs [theta_i, phi_i, theta_o, phi_o] in degrees.

        `directions`: a sequence of 4-sequences or an (n, 4) array. Returns a list of [r, g, b]
        lists, or an (n, 3) numpy array when numpy is importable.
        """
        rows = [[float(v) for v in row] for row in (directions.tolist() if hasattr(directions, "tolist")
                                                   else directions)]
        body = json.dumps({"directions": rows}).encode("utf-8")
        values = self._json("POST", "/v1/fits/%s/evaluate" % fit_id, body=body,
                            headers={"Content-Type": "application/json"})["values"]
        if numpy is not None:
            return numpy.asarray(values, dtype=float).reshape(len(values), 3)
        return values

    def table(self, fit_id, **grid):
        """The fitted BRDF on a grid (theta_step, phi_step, theta_max in degrees) as rows
        theta_i, phi_i, theta_o, phi_o (degrees), r, g, b: an (n, 7) numpy array when numpy is
        importable, else a list of lists of floats."""
        rows = _csv_rows(self.table_file(fit_id, "csv", **grid).decode("utf-8"))
        if numpy is not None:
            return numpy.asarray(rows, dtype=float).reshape(len(rows), 7)
        return rows

    def table_file(self, fit_id, format="csv", **grid):
        """The same grid as a file's bytes: format csv, json or utia."""
        query = {"format": format}
        query.update({k: _query_value(v) for k, v in grid.items() if v is not None})
        return self.request("GET", "/v1/fits/%s/table" % fit_id, query)[2]

    def preview(self, fit_id, lights=None, size=None, format="png", **extra):
        """A sphere preview's bytes (PNG or EXR). `lights`: (theta, phi[, r, g, b[, omega]])
        tuples in degrees; `extra`: tangent, source, exposure."""
        query = {}
        if lights:
            query["light"] = [",".join(_query_value(v) for v in light) for light in lights]
        if size is not None:
            query["size"] = size
        query.update({k: _query_value(v) for k, v in extra.items() if v is not None})
        return self.request("GET", "/v1/fits/%s/preview.%s" % (fit_id, format), query)[2]

    def plot(self, fit_id, kind="distribution", size=None):
        """A plot's PNG bytes: kind `distribution` or `slices`."""
        query = {"size": size} if size is not None else None
        return self.request("GET", "/v1/fits/%s/plots/%s.png" % (fit_id, kind), query)[2]

    def export(self, fit_id, to):
        """An export (mitsuba, pbrt, materialx, merl, albedo, brdf-explorer, rgl, rgl-spectral):
        (bytes, notes)."""
        _, headers, body = self.request("GET", "/v1/fits/%s/export" % fit_id, {"to": to})
        return body, headers.get("X-Export-Notes", "")

    # -- service ------------------------------------------------------------------------------

    def openapi(self):
        """The service's own API description (YAML text)."""
        return self.request("GET", "/openapi.yaml")[2].decode("utf-8")

    def ready(self):
        """True when /readyz answers 200 (False also when the service cannot be reached)."""
        try:
            self.request("GET", "/readyz")
            return True
        except (BrdfmapError, ConnectionFailed):
            return False


def _csv_rows(text):
    """The value rows of a brdfmap CSV table (comments and the header skipped) as floats."""
    rows = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#") or line.startswith("theta_i"):
            continue
        rows.append([math.nan if v.strip() == "nan" else float(v) for v in line.split(",")])
    return rows


def _query_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


# -- command line ----------------------------------------------------------------------------


def _print_progress(fit):
    progress = fit.get("progress")
    if progress:
        fraction = progress.get("fraction")
        share = "" if fraction is None else " %3.0f%%" % (100.0 * fraction)
        print("%s %s%s stage %s iteration %s" % (fit["id"], fit["status"], share, progress.get("stage"),
                                                progress.get("iteration")), file=sys.stderr)
    else:
        print("%s %s" % (fit["id"], fit["status"]), file=sys.stderr)


def _options(pairs):
    options = {}
    for pair in pairs or []:
        if "=" not in pair:
            raise SystemExit("--option expects NAME=VALUE, got %r" % pair)
        name, value = pair.split("=", 1)
        options[name] = value
    return options


def _write(data, path):
    if path in (None, "-"):
        sys.stdout.buffer.write(data)
    else:
        with open(path, "wb") as handle:
            handle.write(data)


def _directions(path):
    handle = sys.stdin if path == "-" else open(path, encoding="utf-8")
    rows = []
    with handle:
        for number, line in enumerate(handle, 1):
            line = line.strip()
            if not line or line.startswith("#") or line.startswith("theta_i"):
                continue
            fields = line.split(",")
            try:
                row = [float(v) for v in fields]
            except ValueError:
                raise SystemExit("%s, line %d: expected 4 comma-separated numbers" % (path, number))
            if len(row) != 4:
                raise SystemExit("%s, line %d: expected 4 comma-separated numbers" % (path, number))
            rows.append(row)
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description="brdfmapd client")
    parser.add_argument("--url", default=os.environ.get("BRDFMAP_URL", "http://127.0.0.1:8080"),
                        help="service URL (default $BRDFMAP_URL or http://127.0.0.1:8080)")
    parser.add_argument("--token-file", help="file whose first line is the bearer token "
                        "(default: $BRDFMAP_TOKEN)")
    commands = parser.add_subparsers(dest="command", required=True)

    upload = commands.add_parser("upload", help="upload a table and queue a fit; prints the fit id")
    upload.add_argument("file")
    upload.add_argument("--wait", action="store_true", help="wait for the fit, showing progress")
    upload.add_argument("--option", "-O", action="append", metavar="NAME=VALUE",
                        help="a fit option or upload parameter (quality=draft, format=utia, ...)")
    upload.add_argument("--idempotency-key")
    upload.add_argument("--content-type")

    for name, text in (("status", "the job resource as JSON"), ("wait", "wait for a fit, showing progress"),
                       ("parameters", "the fitted parameters as JSON"), ("result", "the fit.json document"),
                       ("delete", "cancel or remove a fit")):
        command = commands.add_parser(name, help=text)
        command.add_argument("id")
    commands.add_parser("list", help="the fits, newest first")

    evaluate = commands.add_parser("evaluate", help="f_r at direction pairs (CSV theta_i,phi_i,theta_o,phi_o)")
    evaluate.add_argument("id")
    evaluate.add_argument("directions", help="CSV file, or - for stdin")

    preview = commands.add_parser("preview", help="a sphere preview (PNG or EXR)")
    preview.add_argument("id")
    preview.add_argument("-o", "--out", required=True)
    preview.add_argument("--light", action="append", help="THETA,PHI[,R,G,B[,OMEGA]] degrees")
    preview.add_argument("--size", type=int)
    preview.add_argument("--format", choices=["png", "exr"], default="png")

    export = commands.add_parser("export", help="an export for renderers")
    export.add_argument("id")
    export.add_argument("--to", required=True,
                        help="mitsuba, pbrt, materialx, merl, albedo, brdf-explorer, rgl or rgl-spectral")
    export.add_argument("-o", "--out", required=True)

    args = parser.parse_args(argv)
    token = os.environ.get("BRDFMAP_TOKEN")
    if args.token_file:
        with open(args.token_file, encoding="utf-8") as handle:
            token = handle.readline().strip()
    client = Client(args.url, token)
    try:
        if args.command == "upload":
            fit = client.upload(args.file, content_type=args.content_type,
                                idempotency_key=args.idempotency_key, **_options(args.option))
            if args.wait:
                fit = client.wait(fit["id"], progress=_print_progress)
            print(fit["id"])
        elif args.command == "status":
            print(json.dumps(client.get(args.id), indent=1))
        elif args.command == "wait":
            client.wait(args.id, progress=_print_progress)
        elif args.command == "parameters":
            print(json.dumps(client.parameters(args.id), indent=1))
        elif args.command == "result":
            print(json.dumps(client.result(args.id), indent=1))
        elif args.command == "delete":
            client.delete(args.id)
        elif args.command == "list":
            for fit in client.list():
                print(fit["id"], fit["status"], fit.get("created_at", ""))
        elif args.command == "evaluate":
            rows = _directions(args.directions)
            print("theta_i,phi_i,theta_o,phi_o,r,g,b")
            for row, value in zip(rows, client.evaluate(args.id, rows)):
                print(",".join("%g" % v for v in row) + "," + ",".join("%.9g" % v for v in value))
        elif args.command == "preview":
            lights = [light.split(",") for light in args.light] if args.light else None
            _write(client.preview(args.id, lights=lights, size=args.size, format=args.format), args.out)
        elif args.command == "export":
            data, notes = client.export(args.id, args.to)
            _write(data, args.out)
            if notes:
                print(notes, file=sys.stderr)
    except BrdfmapError as error:
        print("error: %s" % error, file=sys.stderr)
        return 1
    except (FitFailed, ConnectionFailed) as error:
        print("error: %s" % error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
