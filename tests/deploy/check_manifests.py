#!/usr/bin/env python3
"""Offline checks of deploy/kubernetes/ that kubectl cannot make without a cluster's schema.

usage: check_manifests.py MANIFEST_DIR SERVICE_CPP SERVER_CONFIG_CPP

kubectl (run first by validate_kubernetes.sh) proves every file decodes as Kubernetes objects;
this proves the objects fit together and fit brdfmapd: the probes ask for routes the daemon
serves, the pods cannot write their image or run as root, the selectors find the pods, every
secret reference exists, and every BRDFMAP_ variable is one the daemon reads.
"""
import glob
import os
import re
import sys

import yaml

errors = []


def check(condition, message):
    if not condition:
        errors.append(message)
    return condition


def main():
    manifest_dir, service_cpp, config_cpp = sys.argv[1:4]
    docs = []
    for path in sorted(glob.glob(os.path.join(manifest_dir, "*.yaml"))):
        with open(path) as f:
            for doc in yaml.safe_load_all(f):
                if doc is not None:
                    docs.append((os.path.basename(path), doc))
    by_kind = {}
    for name, doc in docs:
        by_kind.setdefault(doc.get("kind"), []).append(doc)
    for kind in ("Deployment", "Service", "PodDisruptionBudget", "Secret"):
        check(len(by_kind.get(kind, [])) == 1, f"expected exactly one {kind}")
    if errors:
        return
    deployment = by_kind["Deployment"][0]
    service = by_kind["Service"][0]
    pdb = by_kind["PodDisruptionBudget"][0]
    secret = by_kind["Secret"][0]

    with open(service_cpp) as f:
        routes = set(re.findall(r'add_get\("([^"]+)"', f.read()))
    with open(config_cpp) as f:
        known_env = set(re.findall(r'"(BRDFMAP_[A-Z_]+)"', f.read()))
    # Read by brdfmapd --store postgres (docs/scale-out.md).
    known_env.add("BRDFMAP_DATABASE_URL")

    pod = deployment["spec"]["template"]
    pod_labels = pod["metadata"]["labels"]
    check(deployment["spec"]["selector"]["matchLabels"].items() <= pod_labels.items(),
          "Deployment selector does not match its pod labels")
    check(service["spec"]["selector"].items() <= pod_labels.items(),
          "Service selector does not match the pods")
    check(pdb["spec"]["selector"]["matchLabels"].items() <= pod_labels.items(),
          "PodDisruptionBudget selector does not match the pods")
    replicas = deployment["spec"].get("replicas", 1)
    if "minAvailable" in pdb["spec"]:
        check(isinstance(pdb["spec"]["minAvailable"], int) and pdb["spec"]["minAvailable"] < replicas,
              "PodDisruptionBudget minAvailable must be below the replica count, or no node drains")

    spec = pod["spec"]
    check(spec.get("securityContext", {}).get("runAsNonRoot") is True, "pod runAsNonRoot is not true")
    volumes = {v["name"]: v for v in spec.get("volumes", [])}
    secret_keys = set(secret.get("stringData", {})) | set(secret.get("data", {}))
    for v in volumes.values():
        if "secret" in v:
            check(v["secret"]["secretName"] == secret["metadata"]["name"],
                  f"volume {v['name']} names an unknown Secret")
            for item in v["secret"].get("items", []):
                check(item["key"] in secret_keys, f"volume {v['name']} uses unknown key {item['key']}")
    containers = spec["containers"]
    check(len(containers) >= 1, "no containers")
    for c in containers:
        where = f"container {c.get('name')}"
        sc = c.get("securityContext", {})
        check(sc.get("readOnlyRootFilesystem") is True, f"{where}: readOnlyRootFilesystem is not true")
        check(sc.get("allowPrivilegeEscalation") is False, f"{where}: allowPrivilegeEscalation is not false")
        for probe, path in (("livenessProbe", "/livez"), ("readinessProbe", "/readyz")):
            got = c.get(probe, {}).get("httpGet", {}).get("path")
            check(got == path, f"{where}: {probe} path is {got!r}, expected {path}")
        for probe in ("livenessProbe", "readinessProbe", "startupProbe"):
            got = c.get(probe, {}).get("httpGet", {}).get("path")
            if got is not None:
                check(got in routes, f"{where}: {probe} path {got} is not a route brdfmapd serves")
        res = c.get("resources", {})
        for part in ("requests", "limits"):
            for key in ("cpu", "memory"):
                check(key in res.get(part, {}), f"{where}: resources.{part}.{key} missing")
        ports = {p.get("name") for p in c.get("ports", [])}
        mounts = {m["mountPath"]: m["name"] for m in c.get("volumeMounts", [])}
        for m in c.get("volumeMounts", []):
            check(m["name"] in volumes, f"{where}: mount {m['mountPath']} names no volume")
        check("/tmp" in mounts and "emptyDir" in volumes.get(mounts.get("/tmp"), {}),
              f"{where}: /tmp is not an emptyDir (the root filesystem is read-only)")
        env = {e["name"]: e for e in c.get("env", [])}
        for name, e in env.items():
            if name.startswith("BRDFMAP_"):
                check(name in known_env, f"{where}: {name} is not a variable brdfmapd reads")
            ref = e.get("valueFrom", {}).get("secretKeyRef")
            if ref:
                check(ref["name"] == secret["metadata"]["name"] and ref["key"] in secret_keys,
                      f"{where}: {name} refers to a missing Secret key {ref['key']}")
        check("BRDFMAP_DATABASE_URL" in env, f"{where}: BRDFMAP_DATABASE_URL is not set")
        data_dir = env.get("BRDFMAP_DATA_DIR", {}).get("value")
        check(data_dir in mounts, f"{where}: the data directory {data_dir} is not a mounted volume")
        for sp in service["spec"]["ports"]:
            target = sp.get("targetPort")
            check(target in ports or target in {p.get("containerPort") for p in c.get("ports", [])},
                  f"Service port {sp.get('name')} targets {target!r}, which the pod does not expose")


if __name__ == "__main__":
    try:
        main()
    except (KeyError, TypeError, AttributeError, yaml.YAMLError) as e:
        errors.append(f"malformed manifest: {type(e).__name__}: {e}")
    for e in errors:
        print("deploy/kubernetes:", e, file=sys.stderr)
    sys.exit(1 if errors else 0)
