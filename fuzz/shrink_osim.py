"""Writes a smaller copy of an .osim model for a fuzz seed: the same structure (bodies,
joints, constraints, wrap objects, frames) with at most N components of each type in the
ForceSet, no markers and no display geometry.  python3 fuzz/shrink_osim.py IN OUT [N]"""
import sys
import xml.etree.ElementTree as ET

src, dst = sys.argv[1], sys.argv[2]
keep = int(sys.argv[3]) if len(sys.argv) > 3 else 3
tree = ET.parse(src)
drop = {"MarkerSet", "attached_geometry", "VisibleObject", "geometry_files", "Appearance",
        "display_preference", "GeometrySet", "ContactGeometrySet"}
for parent in tree.iter():
    for c in list(parent):
        if c.tag in drop:
            parent.remove(c)
for fs in tree.iter("ForceSet"):
    for objects in fs.iter("objects"):
        seen = {}
        for c in list(objects):
            seen[c.tag] = seen.get(c.tag, 0) + 1
            if seen[c.tag] > keep:
                objects.remove(c)
        break
tree.write(dst, encoding="unicode")
