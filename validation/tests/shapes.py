"""Meshes with known answers, built from scratch (no files, no trimesh.creation)."""

import numpy as np

CUBE_V = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float
)
# Outward (counter-clockwise seen from outside) triangles, two per side.
CUBE_F = np.array(
    [
        [0, 2, 1], [0, 3, 2],  # z = 0 (normal -z)
        [4, 5, 6], [4, 6, 7],  # z = 1
        [0, 1, 5], [0, 5, 4],  # y = 0
        [2, 3, 7], [2, 7, 6],  # y = 1
        [1, 2, 6], [1, 6, 5],  # x = 1
        [0, 4, 7], [0, 7, 3],  # x = 0
    ],
    dtype=np.int64,
)


def cube(offset=(0.0, 0.0, 0.0), scale=1.0):
    return CUBE_V * scale + np.asarray(offset, dtype=float), CUBE_F.copy()


def torus(R=1.0, r=0.35, nu=48, nv=24):
    """Parametric torus about z, outward oriented; genus 1."""
    u = np.arange(nu) * 2 * np.pi / nu
    v = np.arange(nv) * 2 * np.pi / nv
    U, W = np.meshgrid(u, v, indexing="ij")
    x = (R + r * np.cos(W)) * np.cos(U)
    y = (R + r * np.cos(W)) * np.sin(U)
    z = r * np.sin(W)
    V = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    idx = lambda i, j: (i % nu) * nv + (j % nv)  # noqa: E731
    F = []
    for i in range(nu):
        for j in range(nv):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            F += [[a, b, c], [a, c, d]]
    return V, np.array(F, dtype=np.int64)


def uv_sphere(n_lat=24, n_lon=48, radius=1.0, center=(0.0, 0.0, 0.0)):
    """Closed outward UV sphere with poles (exact vertex on the sphere)."""
    V = [[0, 0, radius]]
    for i in range(1, n_lat):
        th = np.pi * i / n_lat
        for j in range(n_lon):
            ph = 2 * np.pi * j / n_lon
            V.append([radius * np.sin(th) * np.cos(ph), radius * np.sin(th) * np.sin(ph), radius * np.cos(th)])
    V.append([0, 0, -radius])
    V = np.array(V) + np.asarray(center)
    south = len(V) - 1
    ring = lambda i, j: 1 + (i - 1) * n_lon + (j % n_lon)  # noqa: E731
    F = []
    for j in range(n_lon):
        F.append([0, ring(1, j), ring(1, j + 1)])
        F.append([south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)])
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            a, b, c, d = ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)
            F += [[a, b, c], [a, c, d]]
    return V, np.array(F, dtype=np.int64)


def tetra(offset=(0.0, 0.0, 0.0)):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float) + np.asarray(offset)
    F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]], dtype=np.int64)
    return V, F


def concat(*meshes):
    Vs, Fs, off = [], [], 0
    for V, F in meshes:
        Vs.append(V)
        Fs.append(F + off)
        off += len(V)
    return np.concatenate(Vs), np.concatenate(Fs)


def write_obj(path, V, F, uv_per_corner=False):
    with open(path, "w") as f:
        for p in V:
            f.write(f"v {float(p[0])!r} {float(p[1])!r} {float(p[2])!r}\n")
        if uv_per_corner:
            for k in range(3 * len(F)):
                f.write(f"vt {(k % 7) / 7.0} {(k % 5) / 5.0}\n")
            for i, t in enumerate(F):
                f.write("f " + " ".join(f"{t[c] + 1}/{3 * i + c + 1}" for c in range(3)) + "\n")
        else:
            for t in F:
                f.write(f"f {t[0] + 1} {t[1] + 1} {t[2] + 1}\n")
