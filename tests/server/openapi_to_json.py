#!/usr/bin/env python3
"""Converts api/openapi.yaml to JSON for the service tests' schema checks: openapi_to_json.py IN OUT."""
import json
import sys

import yaml

with open(sys.argv[1], encoding="utf-8") as source:
    document = yaml.safe_load(source)
with open(sys.argv[2], "w", encoding="utf-8") as target:
    json.dump(document, target, indent=1, default=str)
