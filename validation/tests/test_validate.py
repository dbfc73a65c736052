"""validate.py on meshes with known answers, built in the tests."""

import json
import os
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest

import validate
from intersect import self_intersections, triangles_intersect
from predicates import orient2d, orient3d
from shapes import concat, cube, tetra, torus, uv_sphere, write_obj

HERE = os.path.dirname(os.path.abspath(__file__))
VALIDATE = os.path.join(os.path.dirname(HERE), "validate.py")


def report(V, F, **kw):
    return validate.validate_arrays(V, F, **kw)


# ----------------------------------------------------------------------------- closed surfaces


def test_cube_is_a_valid_genus0_sphere():
    r = report(*cube())
    assert r["vertices"] == 8 and r["faces"] == 12
    assert r["watertight"] and r["closed"] and r["manifold"]
    assert r["edge_manifold"] and r["vertex_manifold"]
    assert r["boundary_loops"] == 0
    assert r["components"] == 1
    assert r["euler_characteristic"] == 2
    assert r["genus"] == 0
    assert r["consistently_oriented"] and r["outward"]
    assert r["signed_volume"] == pytest.approx(1.0)
    assert r["self_intersecting_pairs"] == 0
    assert r["degenerate_faces"] == 0 and r["duplicate_faces"] == 0
    assert r["min_angle_deg"] == pytest.approx(45.0)
    assert r["share_below_30"] == 0.0
    # right isosceles triangle: circumradius = hypotenuse/2 = sqrt(2)/2, shortest edge 1
    assert r["max_radius_edge"] == pytest.approx(np.sqrt(2) / 2)
    assert r["valid"]


def test_torus_has_genus_one():
    r = report(*torus())
    assert r["closed"] and r["manifold"] and r["watertight"]
    assert r["euler_characteristic"] == 0
    assert r["genus"] == 1
    assert r["per_component"][0]["genus"] == 1
    assert r["components"] == 1
    assert r["outward"] and r["consistently_oriented"]
    assert r["self_intersecting_pairs"] == 0
    assert r["valid"]


def test_two_components_genus_per_component():
    V, F = concat(torus(), cube(offset=(5, 0, 0)))
    r = report(V, F)
    assert r["components"] == 2
    assert sorted(c["genus"] for c in r["per_component"]) == [0, 1]
    assert r["genus"] == 1
    assert r["euler_characteristic"] == 2
    assert r["valid"]


def test_nested_shell_inverted_inner_is_outward():
    outer = uv_sphere(radius=2.0)
    iv, jf = uv_sphere(radius=1.0)
    r = report(*concat(outer, (iv, jf[:, ::-1])))
    assert r["components"] == 2
    depths = sorted(c["nesting_depth"] for c in r["per_component"])
    assert depths == [0, 1]
    assert r["outward"]
    # The same inner shell facing outward bounds no cavity: wrong.
    r2 = report(*concat(outer, (iv, jf)))
    assert not r2["outward"]


# ----------------------------------------------------------------------------- defects


def test_hole_gives_one_boundary_loop():
    V, F = cube()
    F = F[2:]  # drop the two triangles of the z = 0 side
    r = report(V, F)
    assert not r["watertight"] and not r["closed"]
    assert r["boundary_loops"] == 1
    assert r["boundary_edges"] == 4
    assert r["edge_manifold"] and r["vertex_manifold"]
    assert r["euler_characteristic"] == 1
    assert r["genus"] == 0  # a disk
    assert not r["valid"]


def test_two_opposite_holes_make_an_annulus():
    V, F = cube()
    F = F[4:]  # drop the z = 0 and z = 1 sides: a tube
    r = report(V, F)
    assert r["boundary_loops"] == 2
    assert r["boundary_edges"] == 8
    assert r["euler_characteristic"] == 0
    assert r["genus"] == 0
    # adjacent sides removed: their boundaries merge into one loop
    V, F = cube()
    F = F[[2, 3, 6, 7, 8, 9, 10, 11]]  # drop z = 0 and y = 0, which share the edge (0,1)
    r = report(V, F)
    assert r["boundary_loops"] == 1 and r["boundary_edges"] == 6


def test_non_manifold_edge_three_faces():
    V, F = cube()
    # a fin: a third triangle on the edge (0,1)
    V = np.vstack([V, [[0.5, -1.0, -1.0]]])
    F = np.vstack([F, [[0, 1, 8]]])
    r = report(V, F)
    assert not r["edge_manifold"]
    assert r["non_manifold_edges"] == 1
    assert not r["manifold"] and not r["valid"]
    assert not r["closed"]


def test_bow_tie_vertex():
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], dtype=float)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    r = report(V, F)
    assert r["edge_manifold"]
    assert not r["vertex_manifold"]
    assert r["non_manifold_vertices"] == 1
    Vw, _ = validate.weld(V, F)
    (bad,) = r["non_manifold_vertex_ids"]
    assert np.all(Vw[bad] == 0.0)
    assert r["components"] == 1 and r["facet_components"] == 2


def test_two_tetrahedra_touching_at_a_vertex():
    a = tetra()
    b = tetra(offset=(0, 0, 0))
    Vb = -b[0]  # point reflection through the origin: shares vertex 0 only
    Fb = b[1][:, ::-1]  # reflection flips orientation; restore outward
    r = report(*concat(a, (Vb, Fb)))
    assert r["vertices"] == 7  # welded at the origin
    assert r["watertight"] and r["edge_manifold"]
    assert not r["vertex_manifold"] and r["non_manifold_vertices"] == 1
    assert not r["manifold"]
    assert r["self_intersecting_pairs"] == 0  # they touch only at the shared vertex


def test_one_flipped_face_is_inconsistent():
    V, F = cube()
    F[5] = F[5][::-1]
    r = report(V, F)
    assert not r["consistently_oriented"]
    assert r["inconsistent_edges"] == 3
    assert not r["trimesh_winding_consistent"]
    assert not r["valid"]


def test_all_faces_flipped_is_inward():
    V, F = cube()
    r = report(V, F[:, ::-1])
    assert r["consistently_oriented"]
    assert r["signed_volume"] == pytest.approx(-1.0)
    assert not r["outward"]
    assert not r["valid"]


def test_self_intersecting_pair_of_triangles():
    V = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0.5, 0.5, -1], [0.5, 0.5, 1], [1.5, 1.5, 1]], dtype=float)
    F = np.array([[0, 1, 2], [3, 4, 5]])
    r = report(V, F)
    assert r["self_intersecting_pairs"] == 1
    assert r["self_intersections"]["pairs_disjoint"] == 1
    assert r["self_intersections"]["sampled"] is False
    # moved away: no intersection
    V2 = V.copy()
    V2[3:, 0] += 3.0
    assert report(V2, F)["self_intersecting_pairs"] == 0


def test_interpenetrating_cubes():
    r = report(*concat(cube(), cube(offset=(0.5, 0.5, 0.5))))
    assert r["components"] == 2
    assert r["closed"] and r["manifold"]
    assert r["self_intersecting_pairs"] > 0
    assert not r["valid"]


def test_touching_cubes_do_not_count_as_intersecting_when_apart():
    r = report(*concat(cube(), cube(offset=(1.0 + 1e-9, 0, 0))))
    assert r["self_intersecting_pairs"] == 0
    # exactly touching, coplanar overlapping sides (no shared vertex) are a closed intersection
    r = report(*concat(cube(), cube(offset=(1.0, 0.5, 0.25))))
    assert r["self_intersecting_pairs"] > 0
    assert r["self_intersections"]["pairs_disjoint"] == r["self_intersecting_pairs"]


def test_vertex_sharing_pair_piercing():
    # Two triangles sharing vertex 0; the second one's far edge pierces the first.
    V = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0.5, 0.5, -1], [0.5, 0.5, 1]], dtype=float)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    r = report(V, F)
    assert r["self_intersections"]["pairs_sharing_vertex"] == 1
    # Fan around a vertex that only meets at it
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0.1], [0, -1, 0.1]], dtype=float)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    assert report(V, F)["self_intersecting_pairs"] == 0
    # Coplanar, overlapping wedges at the shared vertex
    V = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [2, 1, 0], [1, 2, 0]], dtype=float)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    assert report(V, F)["self_intersections"]["pairs_sharing_vertex"] == 1


def test_edge_sharing_fold_and_proper_neighbours():
    # Coplanar fold: both opposite vertices on the same side of the shared edge.
    V = np.array([[0, 0, 0], [1, 0, 0], [0.3, 1, 0], [0.7, 0.5, 0]], dtype=float)
    F = np.array([[0, 1, 2], [1, 0, 3]])
    r = report(V, F)
    assert r["self_intersections"]["pairs_sharing_edge"] == 1
    # Flat proper neighbours (opposite sides): fine.
    V[3] = [0.7, -0.5, 0]
    assert report(V, F)["self_intersecting_pairs"] == 0
    # Non-coplanar fold that only shares the edge: fine.
    V[3] = [0.7, 0.5, 1e-12]
    assert report(V, F)["self_intersecting_pairs"] == 0


def test_closed_smooth_meshes_have_no_false_positives():
    for V, F in (uv_sphere(), torus(nu=96, nv=48)):
        assert report(V, F)["self_intersecting_pairs"] == 0


def test_degenerate_and_duplicate_faces():
    V, F = cube()
    F = np.vstack([F, F[:1], [[0, 0, 1]], [[0, 1, 2][::-1]]])
    V2 = np.vstack([V, [[0.5, 0, 0]]])
    F2 = np.vstack([F, [[0, 1, 8]]])  # collinear: zero area
    r = report(V2, F2)
    assert r["degenerate_index_faces"] == 1
    assert r["zero_area_faces"] == 1
    assert r["degenerate_faces"] == 2
    assert r["duplicate_faces"] == 2  # [0,2,1] twice more: once as written, once reversed
    assert not r["valid"]


def test_angles_of_equilateral_triangles():
    s = np.sqrt(3) / 2
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, s, 0]], dtype=float)
    q = validate.quality(V, np.array([[0, 1, 2]]))
    assert q["min_angle_deg"] == pytest.approx(60.0)
    assert q["mean_angle_deg"] == pytest.approx(60.0)
    assert q["share_below_30"] == 0.0
    assert q["max_radius_edge"] == pytest.approx(1 / np.sqrt(3))
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 0.2, 0]], dtype=float)
    q = validate.quality(V, np.array([[0, 1, 2]]))
    assert q["min_angle_deg"] == pytest.approx(np.degrees(np.arctan(0.2)))
    assert q["share_below_30"] == pytest.approx(1 / 3)


# ----------------------------------------------------------------------------- distances


def test_distance_to_reference_mesh_offset():
    a = cube()
    b = cube(offset=(0.05, 0, 0))
    d = validate.distance_to_mesh(*validate.weld(*a), *validate.weld(*b), samples=20000)
    assert d["hausdorff"] == pytest.approx(0.05, abs=1e-9)
    assert d["hausdorff_rel"] == pytest.approx(0.05 / np.sqrt(3), abs=1e-9)
    assert 0 < d["rms"] < 0.05
    same = validate.distance_to_mesh(*validate.weld(*a), *validate.weld(*a), samples=5000)
    assert same["hausdorff"] < 1e-12


def test_distance_to_implicit_sphere():
    V, F = uv_sphere(n_lat=32, n_lon=64)
    d = validate.distance_to_implicit(V, F, "sphere", samples=30000)
    # Vertices are on the sphere, so the farthest point of a triangle is its circumcenter
    # (when inside), at 1 - sqrt(1 - R^2) from the sphere; random samples get close to it.
    tri = V[F]
    l = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    sag = float((1 - np.sqrt(1 - (l.prod(axis=1) / (4 * area)) ** 2)).max())
    assert 0.9 * sag < d["hausdorff"] <= sag * (1 + 1e-9)
    assert d["bbox_diagonal"] == pytest.approx(2 * np.sqrt(3), rel=1e-3)
    # a missing cap is caught from the surface side
    keep = V[F].mean(axis=1)[:, 2] < 0.8
    d2 = validate.distance_to_implicit(V, F[keep], "sphere", samples=30000)
    assert d2["ref_to_mesh_max"] > 0.1
    assert d2["mesh_to_ref_max"] <= sag * (1 + 1e-9)
    # a scaled sphere is off by 0.1 everywhere
    d3 = validate.distance_to_implicit(V * 1.1, F, "sphere", samples=30000)
    assert d3["hausdorff"] == pytest.approx(0.1, rel=0.02)


def test_distance_to_implicit_torus_and_wrong_surface():
    V, F = torus(nu=96, nv=48)
    d = validate.distance_to_implicit(V, F, "torus", samples=30000)
    assert d["hausdorff"] < 0.01
    assert validate.distance_to_implicit(V, F, "sphere", samples=5000)["hausdorff"] > 0.3


# ----------------------------------------------------------------------------- predicates


def test_orient_predicates_are_exact_near_degeneracy():
    rng = np.random.default_rng(3)
    n = 2000
    # points nearly on a line / plane: float evaluation is unreliable there
    a = rng.random((n, 3))
    b = rng.random((n, 3))
    c = rng.random((n, 3))
    t = rng.random((n, 1))
    s = rng.random((n, 1))
    d = a + t * (b - a) + s * (c - a)  # rounded onto the plane
    got = orient3d(a, b, c, d)

    def exact3(p, q, r, w):
        m = [[Fraction(float(p[i])) - Fraction(float(w[i])), Fraction(float(q[i])) - Fraction(float(w[i])),
              Fraction(float(r[i])) - Fraction(float(w[i]))] for i in range(3)]
        det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
               + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
        return (det > 0) - (det < 0)

    # det of columns vs rows: same value, transpose-invariant
    want = np.array([exact3(a[k], b[k], c[k], d[k]) for k in range(n)])
    assert np.array_equal(got, want)
    a2, b2 = rng.random((n, 2)), rng.random((n, 2))
    c2 = a2 + t * (b2 - a2)
    got2 = orient2d(a2, b2, c2)
    want2 = []
    for k in range(n):
        ax, ay = map(Fraction, a2[k].tolist())
        bx, by = map(Fraction, b2[k].tolist())
        cx, cy = map(Fraction, c2[k].tolist())
        v = (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)
        want2.append((v > 0) - (v < 0))
    assert np.array_equal(got2, np.array(want2))


def test_triangle_test_agrees_with_libigl_on_random_pairs():
    import igl

    rng = np.random.default_rng(7)
    n = 3000
    A = rng.random((n, 3, 3))
    B = rng.random((n, 3, 3)) * 0.8 + 0.3
    mine = triangles_intersect(A[:, 0], A[:, 1], A[:, 2], B[:, 0], B[:, 1], B[:, 2])
    ref = np.array([igl.tri_tri_overlap_test_3d(*(x[None] for x in (*A[k], *B[k]))) for k in range(n)])
    assert mine.sum() > 100
    assert np.array_equal(mine, ref)


def test_self_intersections_reports_face_indices():
    V = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [5, 5, 5], [6, 5, 5], [5, 6, 5],
                  [0.5, 0.5, -1], [0.5, 0.5, 1], [1.5, 1.5, 1]], dtype=float)
    F = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]])
    r = self_intersections(V, F)
    assert r["pairs"] == 1
    assert sorted(r["examples"][0]) == [0, 2]


# ----------------------------------------------------------------------------- files and CLI


def test_obj_with_uv_seams_is_welded(tmp_path):
    V, F = cube()
    p = tmp_path / "seams.obj"
    write_obj(p, V, F, uv_per_corner=True)  # every corner has its own texture coordinate
    Vw, Fw = validate.load_mesh(str(p))
    assert len(Vw) == 8
    r = validate.validate_file(str(p))
    assert r["watertight"] and r["closed"] and r["genus"] == 0 and r["components"] == 1


def test_cli_json_prints_exactly_one_object(tmp_path):
    V, F = torus()
    p = tmp_path / "t.obj"
    write_obj(p, V, F)
    out = subprocess.run(
        [sys.executable, VALIDATE, str(p), "--implicit", "torus", "--json", "--samples", "5000"],
        capture_output=True, text=True, check=True,
    ).stdout
    obj = json.loads(out)  # fails on any extra output
    assert isinstance(obj, dict)
    assert obj["genus"] == 1 and obj["closed"] and obj["manifold"]
    assert obj["distance"]["hausdorff_rel"] < 0.01
    ref = tmp_path / "r.obj"
    write_obj(ref, *cube())
    out = subprocess.run([sys.executable, VALIDATE, str(ref), "--reference", str(ref), "--json"],
                         capture_output=True, text=True, check=True).stdout
    assert json.loads(out)["distance"]["hausdorff"] < 1e-12


def test_cli_text_report(tmp_path):
    p = tmp_path / "c.obj"
    write_obj(p, *cube())
    out = subprocess.run([sys.executable, VALIDATE, str(p)], capture_output=True, text=True, check=True).stdout
    assert "euler / genus      2 / 0" in out
    assert "valid              True" in out


def test_cli_missing_file_fails(tmp_path):
    res = subprocess.run([sys.executable, VALIDATE, str(tmp_path / "nope.obj"), "--json"],
                         capture_output=True, text=True)
    assert res.returncode != 0
    assert "error" in json.loads(res.stdout)
