#!/usr/bin/env python3
"""Hash of what a map folder shows a reader: the generation HEAD names (its manifest's tile table and the
bytes of each tile file), or the plain tiles of a map without generations. Usage: map_hash.py MAP"""
import hashlib
import pathlib
import re
import sys

import yaml

root = pathlib.Path(sys.argv[1])
head = root / "HEAD"
h = hashlib.sha256()
if head.exists():
    n = int(head.read_text().strip())
    manifest = yaml.safe_load((root / "generations" / f"{n}.yaml").read_text())
    table = sorted((int(ix), int(iy), f) for ix, iy, f in manifest["tiles"])
else:
    table = []
    for f in (root / "tiles").glob("tile_*.png"):
        m = re.fullmatch(r"tile_(-?\d+)_(-?\d+)\.png", f.name)
        if m:
            table.append((int(m.group(1)), int(m.group(2)), f.name))
    table.sort()
for ix, iy, f in table:
    h.update(f"{ix},{iy}:".encode())
    h.update(hashlib.sha256((root / "tiles" / f).read_bytes()).digest())
print(h.hexdigest()[:16])
