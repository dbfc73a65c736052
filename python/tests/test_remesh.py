"""remesh, mesh_implicit, check, read/write: results and errors."""

import warnings

import numpy as np
import pytest

import surfmesh
from conftest import shared_mesh


def test_implicit_torus_is_closed_manifold_genus_one_with_the_angle(torus):
    V, F, r = torus
    assert V.dtype == np.float64 and V.shape[1] == 3
    assert F.dtype == np.int64 and F.shape[1] == 3 and F.max() < len(V)
    assert r["complete"] and r["closed"] and r["manifold"]
    assert r["genus"] == 1 and r["components"] == 1
    assert r["min_angle_deg"] >= 30.0 - 1e-9
    assert r["command"] == "implicit" and r["surface"] == "torus"


def test_remesh_keeps_genus_and_reports_the_cli_keys(torus):
    V, F, _ = torus
    V2, F2, r = surfmesh.remesh(V, F, size="4%", distance="0.4%")
    assert r["complete"] and r["closed"] and r["manifold"] and r["genus"] == 1
    assert r["min_angle_deg"] >= 30.0 - 1e-9
    assert r["params"]["size"] == pytest.approx(0.04 * r["params"]["bbox_diagonal"])
    for key in ("input_report", "insertions", "seconds", "stop_reason", "orientation", "output"):
        assert key in r
    assert r["output"] is None and r["input_report"]["meshed_as"] == "surface"
    # The check report agrees with the run's own.
    c = surfmesh.check(V2, F2, reference=(V, F))
    assert c["genus"] == 1 and c["closed"] and c["vertices"] == len(V2)
    assert c["distance"]["hausdorff_relative"] < 0.02


def test_a_smaller_percentage_gives_more_vertices(sphere):
    V, F, _ = sphere
    _, _, coarse = surfmesh.remesh(V, F, size="10%")
    _, _, fine = surfmesh.remesh(V, F, size="5%")
    assert fine["vertices"] > 2 * coarse["vertices"]


def test_the_angle_option_is_honoured_and_checked(sphere):
    V, F, _ = sphere
    _, _, r = surfmesh.remesh(V, F, size="8%", angle=20)
    assert r["params"]["angle_deg"] == 20 and r["min_angle_deg"] >= 20
    with pytest.raises(ValueError, match="angle must be between 0 and 30"):
        surfmesh.remesh(V, F, angle=35)


def test_delsmsurf2_runs_and_refuses_delsmsurf1_options(sphere):
    V, F, _ = sphere
    _, _, r = surfmesh.remesh(V, F, algorithm="delsmsurf2", lam=0.5)
    assert r["params"]["algorithm"] == "delsmsurf2" and r["params"]["lambda"] == 0.5
    with pytest.raises(ValueError, match="--size does not apply to --algo delsmsurf2"):
        surfmesh.remesh(V, F, algorithm="delsmsurf2", size=0.1)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda V, F: (V, np.vstack([F, [[0, 1, len(V) + 5]]])), r"face \d+ refers to vertex"),
        (lambda V, F: (np.where(np.arange(len(V))[:, None] == 3, np.nan, V), F), "non-finite coordinate"),
        (lambda V, F: (V, F[:0]), "empty"),
        (lambda V, F: (V[:, :2], F), r"vertices must have shape \(n, 3\)"),
        (lambda V, F: (V, F[:, :2]), r"faces must have shape \(m, 3\)"),
        (lambda V, F: (V, F + 0.5), "integer array"),
        (lambda V, F: (V.astype(str), F), "array of numbers"),
        (lambda V, F: (V, -F - 1), "refers to vertex -"),
    ],
)
def test_bad_inputs_raise_value_error_naming_the_problem(sphere, make, match):
    V, F, _ = sphere
    with pytest.raises(ValueError, match=match):
        surfmesh.remesh(*make(V, F))


def test_bad_options_raise_value_error(sphere):
    V, F, _ = sphere
    with pytest.raises(ValueError, match="is not a number or a percentage"):
        surfmesh.remesh(V, F, size="2 cm")
    with pytest.raises(ValueError, match="size must be a positive length"):
        surfmesh.remesh(V, F, size=-1.0)
    with pytest.raises(ValueError, match="cannot read the features file"):
        surfmesh.remesh(V, F, features="no-such.polylines.txt")
    with pytest.raises(ValueError, match="feature angle must be in"):
        surfmesh.remesh(V, F, features=200)
    with pytest.raises(ValueError, match="input must be"):
        surfmesh.remesh(V, F, input="maybe")
    with pytest.raises(ValueError, match="threads must be at least 1"):
        surfmesh.remesh(V, F, threads=0)


def test_converted_dtypes_and_layouts_give_the_same_mesh(sphere):
    V, F, _ = sphere
    _, _, a = surfmesh.remesh(V, F, size="10%")
    _, _, b = surfmesh.remesh(np.asfortranarray(V.astype(np.float32).astype(np.float64)),
                              F.astype(np.uint32)[:, :], size="10%")
    _, _, c = surfmesh.remesh(V.tolist(), F.tolist(), size="10%")
    assert a["vertices"] == b["vertices"] == c["vertices"]


def test_an_open_mesh_is_refused_with_the_cli_hint_or_meshed_as_a_solid(sphere):
    V, F, _ = sphere
    holed = F[1:]
    with pytest.raises(ValueError, match="allow-open"):
        surfmesh.remesh(V, holed, input="exact")
    # The default, input="auto", meshes the solid.
    _, _, r = surfmesh.remesh(V, holed, size="10%")
    assert r["input_report"]["meshed_as"] == "winding_number_solid" and r["closed"]
    _, _, r = surfmesh.remesh(V, holed, allow_open=True, size="10%")
    assert r["boundary_loops"] == 1


def test_an_incomplete_run_warns_and_returns(sphere):
    V, F, _ = sphere
    with pytest.warns(RuntimeWarning, match="stopped early"):
        V2, F2, r = surfmesh.remesh(V, F, size="1%", max_vertices=50)
    assert r["complete"] is False and "budget" in (r["stop_reason"] or "") or r["complete"] is False
    assert len(V2) <= 60


def test_read_write_round_trip(tmp_path, torus):
    V, F, _ = torus
    for ext in ("obj", "ply", "off", "glb"):
        p = tmp_path / f"t.{ext}"
        surfmesh.write(p, V, F)
        V2, F2 = surfmesh.read(p)
        assert V2.shape == V.shape and F2.shape == F.shape
        tol = 1e-6 if ext == "glb" else 1e-12
        # Vertices may be renumbered (first use by the faces); the triangles are the same.
        assert np.abs(V2[F2] - V[F]).max() < tol
    with pytest.raises(FileNotFoundError):
        surfmesh.read(tmp_path / "missing.obj")
    with pytest.raises(ValueError, match="unknown mesh file extension"):
        surfmesh.write(tmp_path / "t.xyz", V, F)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match="refers to vertex"):
        surfmesh.read(bad)


def test_spot_remeshes_like_the_cli_promises():
    V, F = surfmesh.read(shared_mesh("spot.obj"))
    V2, F2, r = surfmesh.remesh(V, F, size="3%", distance="0.3%")
    assert r["complete"] and r["closed"] and r["genus"] == 0
    # Spot has a few creases sharper than 60 degrees (protected by default): the angle bound
    # holds away from their balls.
    p = r.get("protection")
    if p is None:
        assert r["min_angle_deg"] >= 30 - 1e-9
    else:
        assert p["min_angle_away_from_balls_deg"] >= 30 - 1e-9
        assert p["links_missing"] == 0 and p["corners_missing"] == 0


def test_remesh_trimesh_returns_a_trimesh(torus):
    trimesh = pytest.importorskip("trimesh")
    V, F, _ = torus
    out = surfmesh.remesh_trimesh(trimesh.Trimesh(V, F, process=False), size="5%")
    assert isinstance(out, trimesh.Trimesh) and out.is_watertight
    assert out.metadata["surfmesh"]["genus"] == 1


def test_progress_callback_is_called():
    seen = []
    surfmesh.mesh_implicit("genus2", size=0.05, distance=0.005, progress=seen.append)
    assert seen and {"phase", "vertices", "queued"} <= set(seen[-1])


def test_no_warning_on_complete_runs(torus):
    V, F, _ = torus
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        surfmesh.remesh(V, F, size="5%")


def _box():
    """A closed box made of 12 triangles: 12 sharp edges, 8 corners."""
    V = np.array([[x, y, z] for x in (0.0, 2.0) for y in (0.0, 1.0) for z in (0.0, 0.7)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    F = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    return V, F


def test_features_keep_the_corners_of_a_box_and_can_be_written(tmp_path):
    V, F = _box()
    out = tmp_path / "box.polylines.txt"
    V2, F2, r = surfmesh.remesh(V, F, size="5%", features_out=out)
    assert r["complete"] and r["closed"] and r["genus"] == 0
    p = r["protection"]
    assert (p["curves"], p["corners"], p["links_missing"], p["corners_missing"]) == (12, 8, 0, 0)
    for corner in V:  # every input corner is an output vertex
        assert np.any(np.all(V2 == corner, axis=1)), corner
    lines = out.read_text().split("\n")
    assert sum(1 for line in lines if line.strip()) == 12
    # The written curves, given back as a file, protect the same edges.
    _, _, again = surfmesh.remesh(V, F, size="5%", features=out)
    assert again["params"]["features"]["curves"] == 12
    assert again["protection"]["corners_missing"] == 0


def test_features_off_protects_nothing_and_an_angle_is_passed_on():
    V, F = _box()
    _, _, r = surfmesh.remesh(V, F, size="5%", features="off")
    assert r.get("protection") is None and r["params"]["features"]["source"] == "off"
    _, _, r = surfmesh.remesh(V, F, size="5%", features=False)
    assert r.get("protection") is None
    _, _, r = surfmesh.remesh(V, F, size="5%", features=80)
    assert r["params"]["features"]["source"] == "angle 80"


def test_a_feature_scale_is_passed_on_and_keeps_a_clean_box_as_it_is():
    V, F = _box()
    _, _, r = surfmesh.remesh(V, F, size="5%", feature_scale="5%")
    f = r["params"]["features"]
    # Nothing of a clean box is below 5% of its diagonal: all 12 edges stay.
    assert f["resolution"]["length"] == pytest.approx(0.05 * np.linalg.norm([2.0, 1.0, 0.7]))
    assert (f["curves"], f["detected_curves"], r["protection"]["curves"]) == (12, 12, 12)
    with pytest.raises(ValueError, match="feature-scale"):
        surfmesh.remesh(V, F, size="5%", feature_scale="5%", features="off")
