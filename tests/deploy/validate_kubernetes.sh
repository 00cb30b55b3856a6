#!/usr/bin/env bash
# Validates deploy/kubernetes/ offline, with no cluster:
#   1. kubectl decodes every file as Kubernetes objects (`kubectl label --local`: the client
#      alone; `kubectl apply --dry-run=client` would still ask a server for its API list);
#   2. check_manifests.py checks what only brdfmapd knows (probe routes, variables, selectors,
#      non-root, read-only root, secret references);
#   3. the same two steps must FAIL on broken copies of the manifests, so a validator that
#      accepts anything cannot pass.
# usage: validate_kubernetes.sh SOURCE_DIR
set -euo pipefail
src="$1"
manifests="$src/deploy/kubernetes"
if ! command -v kubectl > /dev/null 2>&1; then
  echo "kubectl not found: install the Debian package kubernetes-client (.ci/install-deps --test)" >&2
  exit 1
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# An empty configuration: no cluster is contacted, whatever the caller's ~/.kube says.
: > "$work/kubeconfig"
export KUBECONFIG="$work/kubeconfig"

validate() {
  local dir="$1"
  kubectl label --local -f "$dir" brdfmap.validated=true -o name > "$work/names" 2> "$work/kubectl.err" \
    || { cat "$work/kubectl.err" >&2; return 1; }
  # Every object in the files must have been decoded (one name per object).
  local expected actual
  expected=$(cat "$dir"/*.yaml | grep -c '^kind:' || true)
  actual=$(wc -l < "$work/names")
  [ "$actual" -eq "$expected" ] || { echo "kubectl decoded $actual of $expected objects" >&2; return 1; }
  python3 "$src/tests/deploy/check_manifests.py" "$dir" \
    "$src/server/daemon/service.cpp" "$src/server/daemon/server_config.cpp"
}

validate "$manifests"
echo "deploy/kubernetes: valid ($(ls "$manifests"/*.yaml | wc -l) files)"

# Broken copies: each must be refused.
broken=0
expect_refused() {
  local what="$1" file="$2" sed_expr="$3"
  rm -rf "$work/broken" && cp -r "$manifests" "$work/broken"
  sed -i "$sed_expr" "$work/broken/$file"
  if cmp -s "$manifests/$file" "$work/broken/$file"; then
    echo "self-check '$what': the edit changed nothing" >&2; broken=1; return
  fi
  if validate "$work/broken" > "$work/refusal.log" 2>&1; then
    echo "self-check '$what': a broken manifest was accepted" >&2; broken=1
  else
    echo "refused as it should: $what ($(tail -n 1 "$work/refusal.log"))"
  fi
}
expect_refused "invalid YAML" deployment.yaml 's/^spec:$/spec: [/'
expect_refused "object without a kind" service.yaml 's/^kind: Service$//'
expect_refused "unknown apiVersion form" poddisruptionbudget.yaml 's|^apiVersion: policy/v1$|apiVersion: 42|'
expect_refused "liveness probe on a route brdfmapd lacks" deployment.yaml 's|path: /livez|path: /healthz|'
expect_refused "readiness probe on /livez" deployment.yaml 's|path: /readyz|path: /livez|'
expect_refused "root allowed" deployment.yaml 's/runAsNonRoot: true/runAsNonRoot: false/'
expect_refused "writable root filesystem" deployment.yaml 's/readOnlyRootFilesystem: true/readOnlyRootFilesystem: false/'
expect_refused "Service selecting no pod" service.yaml 's|app.kubernetes.io/name: brdfmapd|app.kubernetes.io/name: other|'
expect_refused "missing Secret key" secret.yaml 's/database-url:/database_url:/'
expect_refused "misspelt variable" deployment.yaml 's/BRDFMAP_WORKERS/BRDFMAP_WORKER/'
exit "$broken"
