#!/usr/bin/env bash
# Validates api/openapi.yaml with @apidevtools/swagger-cli 4.0.4 (OpenAPI 3.0 schema and
# $ref resolution), installed once from npm into BRDFMAP_TOOLS_DIR (default
# /var/tmp/brdfmap-tools) and reused afterwards.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
tools=${BRDFMAP_TOOLS_DIR:-/var/tmp/brdfmap-tools}
cli="$tools/node_modules/.bin/swagger-cli"
if [ ! -x "$cli" ]; then
  mkdir -p "$tools"
  npm install --prefix "$tools" --no-audit --no-fund --loglevel=error @apidevtools/swagger-cli@4.0.4
fi
"$cli" validate "$root/api/openapi.yaml"
