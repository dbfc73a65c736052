#!/usr/bin/env python3
"""Writes the benchmark inputs that are not in ../shared/meshes into OUT_DIR.

  CAD parts   CSG solids exported by manifold3d (a different kernel from surfmesh's), with a
              CAD exporter's tessellation: fans and long slivers on flat faces, n-gon rims.
              plate (4 holes through a plate with a boss, genus 4), lbracket (an L with a slot,
              genus 1), flange (hub and 6 bolt holes, genus 7), wedge (a 30-degree knife edge
              with a hole, genus 1), twoboxes (two rotated boxes' union, genus 0); and ten
              more, held out from those five (see more_parts).
  scans       lens135: the intersection of two unit spheres whose crease turns the normal by
              135 degrees, meshed finely with the crease *not* protected (as a scanner sees it:
              triangles cut across the crease, a jagged band of sharp edges), its vertices
              moved by Gaussian noise of 0.05% of the diagonal (lens135-scan) or not
              (lens135-fine).

Usage: bench_inputs.py SURFMESH_BINARY OUT_DIR   (needs numpy and manifold3d)
"""
import subprocess
import sys
from pathlib import Path

import numpy as np
from manifold3d import Manifold


def box(x0, y0, z0, x1, y1, z1):
    return Manifold.cube([x1 - x0, y1 - y0, z1 - z0]).translate([x0, y0, z0])


def cyl(r, h, x, y, z0, segments=48):
    return Manifold.cylinder(h, r, r, segments).translate([x, y, z0])


def cad_parts():
    plate = box(0, 0, 0, 4, 2, 0.4) - cyl(0.4, 1, 1, 1, -0.3) - cyl(0.12, 1, 3.4, 0.5, -0.3)
    plate = plate - cyl(0.12, 1, 3.4, 1.5, -0.3)
    plate = plate + cyl(0.35, 0.6, 2.5, 1, 0.3) - cyl(0.18, 2, 2.5, 1, -0.5)
    lbracket = box(0, 0, 0, 3, 2, 0.3) + box(0, 0, 0, 0.3, 2, 2) - box(1.2, 0.8, -1, 2.4, 1.2, 1)
    flange = cyl(2, 0.3, 0, 0, 0, 96) + cyl(0.9, 1.2, 0, 0, 0, 96) - cyl(0.6, 3, 0, 0, -1, 96)
    for k in range(6):
        a = 2 * np.pi * k / 6
        flange = flange - cyl(0.15, 1, 1.5 * np.cos(a), 1.5 * np.sin(a), -0.3, 32)
    wedge = box(0, 0, 0, 3, 1, 1) - box(0, 0, 0, 3, 3, 3).rotate([-60, 0, 0])
    wedge = wedge - cyl(0.2, 3, 1.5, 0.5, -1)
    twoboxes = box(0, 0, 0, 2, 2, 2) + box(0, 0, 0, 2, 2, 2).rotate([30, 20, 10]).translate([1, 1, 0.5])
    return {"plate": plate, "lbracket": lbracket, "flange": flange, "wedge": wedge,
            "twoboxes": twoboxes, **more_parts()}


def cone(r, h, x, y, z0, segments=64):
    return Manifold.cylinder(h, r, 0.0, segments).translate([x, y, z0])


def more_parts():
    """Ten more parts, written after the first five had been measured (held out from every
    choice made on those): a gear, a nut with a countersink cut too deep (a 16-degree groove
    inside the bore), a thin-walled box, a sphere through a bar, a finely tessellated bushing,
    a cone, a narrow slot, a chamfered and notched cube, a cross of bars and a cup."""
    gear = cyl(1.0, 0.4, 0, 0, 0, 128)
    for k in range(24):
        gear = gear + box(0.95, -0.06, 0, 1.2, 0.06, 0.4).rotate([0, 0, 360 * k / 24])
    notch = box(-0.5, -0.5, -0.5, 0.5, 0.5, 0.5).rotate([45, 0, 0]).translate([1, 0, 2])
    bars = [box(-1, -0.1, -0.1, 1, 0.1, 0.1), box(-0.1, -1, -0.1, 0.1, 1, 0.1),
            box(-0.1, -0.1, -1, 0.1, 0.1, 1)]
    return {
        "gear": gear - cyl(0.3, 2, 0, 0, -1, 64),
        "nut": cyl(1, 0.8, 0, 0, 0, 6) - cyl(0.5, 2, 0, 0, -1, 64) - cone(0.7, 0.2, 0, 0, 0.6),
        "thinbox": box(0, 0, 0, 2, 1.5, 1) - box(0.03, 0.03, 0.03, 1.97, 1.47, 1.2),
        "spherebox": Manifold.sphere(0.8, 96) + box(-0.5, -0.5, -1.2, 0.5, 0.5, 1.2),
        "bushing": cyl(1, 1, 0, 0, 0, 512) - cyl(0.3, 3, 0, 0, -1, 256),
        "cone": cone(1, 2, 0, 0, 0, 128),
        "slot": box(0, 0, 0, 3, 1, 1) - box(0.5, 0.49, -1, 2.5, 0.51, 2),
        "notched": box(0, 0, 0, 2, 2, 2) - box(1.95, -1, 1.95, 3, 3, 3) - notch,
        "cross": bars[0] + bars[1] + bars[2],
        "cup": cyl(0.5, 3, 0, 0, 0, 64) - cyl(0.47, 4, 0, 0, -0.5, 64)
        + box(-0.6, -0.6, -0.1, 0.6, 0.6, 0.1),
    }


def write_obj(path, V, F):
    with open(path, "w") as out:
        for v in V:
            out.write("v %.9g %.9g %.9g\n" % tuple(v))
        for t in F:
            out.write("f %d %d %d\n" % tuple(t + 1))


def read_obj(path):
    V, F = [], []
    for line in open(path):
        p = line.split()
        if p and p[0] == "v":
            V.append([float(x) for x in p[1:4]])
        elif p and p[0] == "f":
            F.append([int(x.split("/")[0]) - 1 for x in p[1:4]])
    return np.array(V), np.array(F)


def main():
    surfmesh, out = sys.argv[1], Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    for name, solid in cad_parts().items():
        m = solid.to_mesh()
        write_obj(out / f"{name}.obj", np.array(m.vert_properties)[:, :3], np.array(m.tri_verts))
        print(f"{name}: genus {solid.genus()} (manifold3d)")
    d = 0.92388  # sphere centres at +-d: normals at the crease differ by 135 degrees
    expr = f"max(sqrt(x*x+y*y+(z-{d})^2)-1, sqrt(x*x+y*y+(z+{d})^2)-1)"
    fine = out / "lens135-fine.obj"
    subprocess.run([surfmesh, "implicit", expr, "--bbox", "-0.45,-0.45,-0.12,0.45,0.45,0.12",
                    "--size", "0.006", "--features", "off", "-o", str(fine), "-q"], check=True)
    V, F = read_obj(fine)
    diag = np.linalg.norm(V.max(0) - V.min(0))
    V = V + np.random.default_rng(1).normal(scale=5e-4 * diag, size=V.shape)
    write_obj(out / "lens135-scan.obj", V, F)


if __name__ == "__main__":
    main()
