#!/usr/bin/env python3
"""Fails when a file in core/ includes a header of a folder above its own.

The folders of core/ stack from the bottom up (docs/architecture.md); a file may include headers
of its own folder and of the folders below it, never of one above, so the include graph of
core has no cycle between folders. A folder that is not in the order is an error too: a new one
must be placed. Usage: check_layers.py CORE_DIR
"""
import os
import re
import sys

ORDER = ["math", "table", "formats", "model", "synth", "fit", "render", "sampling", "export", "image"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/[^"]+"')


def main(core):
    rank = {name: i for i, name in enumerate(ORDER)}
    problems = []
    for folder in sorted(os.listdir(core)):
        path = os.path.join(core, folder)
        if not os.path.isdir(path):
            continue
        if folder not in rank:
            problems.append(f"core/{folder}: not in the layer order {ORDER} (place it in tests/architecture/check_layers.py and docs/architecture.md)")
            continue
        for root, _, files in os.walk(path):
            for name in sorted(files):
                if not name.endswith((".h", ".cpp")):
                    continue
                file_path = os.path.join(root, name)
                with open(file_path, encoding="utf-8") as handle:
                    for number, line in enumerate(handle, 1):
                        match = INCLUDE.match(line)
                        if not match or match.group(1) not in rank:
                            continue
                        target = match.group(1)
                        if rank[target] > rank[folder]:
                            relative = os.path.relpath(file_path, os.path.dirname(core))
                            problems.append(f"{relative}:{number}: {folder} includes {target}/ (above it): {line.strip()}")
    for problem in problems:
        print(problem)
    if problems:
        print(f"{len(problems)} include(s) against the layer order", file=sys.stderr)
        return 1
    print(f"core/: every include follows the layer order {' < '.join(ORDER)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "core"))
