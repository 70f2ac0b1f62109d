#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Checks the include rules of DESIGN.md §3 over the product code (common, proto, server,
client; tests may reach into what they test):

- common/ includes nothing from client/, server/ or proto/ (nor generated caustics/v1
  headers, gRPC, protobuf, SQLite, Embree or OpenEXR);
- proto/codec/ (the codec shared by worker and server) includes nothing from client/ or
  server/;
- only server/store/ includes sqlite3.h;
- only client/image/exr_* includes OpenEXR (Imf*, Imath*, OpenEXR/);
- only client/render/embree_* includes Embree (embree3/, embree4/);
- client/ includes from server/ only the public headers under server/api/.

Prints every violation as FILE:LINE: rule: the include, and exits 1 if there is one.
Usage: .ci/check_includes.py [ROOT]   (default: the repository holding this script)
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCES = ("common", "proto", "server", "client")
SUFFIXES = {".h", ".hpp", ".cpp", ".cc"}


def rules(path: str, target: str):
    """Yields the rules that `#include <target>` in `path` breaks."""
    if path.startswith("common/"):
        if re.match(r"(client|server|proto)/", target):
            yield "common/ includes nothing of client/, server/ or proto/"
        if re.match(r"(caustics/v1/|grpc|grpcpp/|google/protobuf/)", target):
            yield "common/ does not depend on gRPC or protobuf"
    if path.startswith("proto/codec/") and re.match(r"(client|server)/", target):
        yield "proto/codec/ includes nothing of client/ or server/"
    if target == "sqlite3.h" and not path.startswith("server/store/"):
        yield "only server/store/ includes SQLite"
    if re.match(r"(Imf|Imath|OpenEXR/)", target) and not path.startswith("client/image/exr_"):
        yield "only client/image/exr_* includes OpenEXR"
    if re.match(r"embree[34]/", target) and not path.startswith("client/render/embree_"):
        yield "only client/render/embree_* includes Embree"
    if (path.startswith("client/") and target.startswith("server/")
            and not target.startswith("server/api/")):
        yield "client/ includes from server/ only the public headers in server/api/"


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    violations = []
    checked = 0
    for top in SOURCES:
        for file in sorted((root / top).rglob("*")):
            if file.suffix not in SUFFIXES or not file.is_file():
                continue
            checked += 1
            rel = file.relative_to(root).as_posix()
            for number, line in enumerate(file.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                for rule in rules(rel, m.group(2)):
                    close = ">" if m.group(1) == "<" else '"'
                    violations.append(f"{rel}:{number}: {rule}: #include {m.group(1)}{m.group(2)}{close}")
    for v in violations:
        print(f"check_includes: {v}", file=sys.stderr)
    if violations:
        print(f"check_includes: {len(violations)} violation(s) in {checked} files", file=sys.stderr)
        return 1
    print(f"check_includes: ok ({checked} files follow DESIGN.md's include rules)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
