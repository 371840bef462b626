#!/usr/bin/env python3
"""Fails when a source file includes a folder above its own in chute's layer order.

The order, from the bottom up, is LAYERS below (drawn in docs/architecture.md): a file in
src/<folder>/ or kernels/ may include its own folder and the folders of lower ranks only, so no
two folders include each other, directly or through others. Prints one line per offending
include and exits 1; exits 0 when every include runs downwards.
"""
import argparse
import pathlib
import re
import sys

# Folders of one rank are independent of each other.
LAYERS = [
    ["model", "parallel"],
    ["particles"],
    ["neighbours"],
    ["kernels"],
    ["integrate"],
    ["sim"],
    ["setup"],
    ["io"],
    ["analysis"],
    ["protocol"],
    ["config"],
    ["app"],
]
RANK = {folder: rank for rank, folders in enumerate(LAYERS) for folder in folders}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"/]+)/[^"]+"')


def source_files(root):
    for folder in ["kernels", *sorted(p.name for p in (root / "src").iterdir() if p.is_dir())]:
        base = root / folder if folder == "kernels" else root / "src" / folder
        for path in sorted(base.rglob("*")):
            if path.suffix in (".hpp", ".cpp", ".h"):
                yield folder, path


def violations(root):
    for folder, path in source_files(root):
        rel = path.relative_to(root)
        if folder not in RANK:
            yield f"{rel}: folder '{folder}' has no place in the layer order (tools/check-layers.py)"
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            target = match.group(1)
            if target == folder:
                continue
            if target not in RANK:
                yield f"{rel}:{number}: includes '{target}/', which has no place in the layer order"
            elif RANK[target] >= RANK[folder]:
                yield f"{rel}:{number}: {folder}/ includes {target}/, which is not below it"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", nargs="?", default=pathlib.Path(__file__).resolve().parent.parent,
                        type=pathlib.Path, help="the checkout (default: this script's)")
    args = parser.parse_args(argv)
    found = list(violations(args.root))
    for v in found:
        print(v, file=sys.stderr)
    if found:
        print(f"check-layers: {len(found)} include(s) break the layer order", file=sys.stderr)
        return 1
    print("check-layers: every include runs downwards")
    return 0


if __name__ == "__main__":
    sys.exit(main())
