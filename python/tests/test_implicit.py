"""Implicit surfaces: built-ins, expressions, Python functions."""

import numpy as np
import pytest

import surfmesh

BOX = (-1.5, -1.5, -1.5, 1.5, 1.5, 1.5)


def sphere_field(p):
    return (p * p).sum(axis=1) - 1.0


def test_a_python_function_meshes_like_the_same_expression():
    calls = []

    def f(p):
        calls.append(len(p))
        return sphere_field(p)

    V, F, r = surfmesh.mesh_implicit(f, bbox=BOX, size=0.2, distance=0.02)
    _, _, e = surfmesh.mesh_implicit("x^2 + y^2 + z^2 - 1", bbox=BOX, size=0.2, distance=0.02)
    assert r["complete"] and r["closed"] and r["genus"] == 0
    assert r["vertices"] == e["vertices"]
    assert np.abs(np.linalg.norm(V, axis=1) - 1).max() < 1e-6
    # Batched: the grids come in large calls, far fewer calls than points.
    assert max(calls) > 10_000 and len(calls) * 4 < sum(calls)
    assert r["surface"] == "f"


def test_a_torus_function_has_genus_one():
    def torus(p):
        q = np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2) - 1.0
        return np.sqrt(q * q + p[:, 2] ** 2) - 0.4

    _, _, r = surfmesh.mesh_implicit(torus, bbox=(-1.6, -1.6, -0.6, 1.6, 1.6, 0.6), size=0.15, distance=0.015)
    assert r["complete"] and r["genus"] == 1 and r["min_angle_deg"] >= 30 - 1e-9


def test_an_exception_in_the_function_propagates():
    class Boom(Exception):
        pass

    n = [0]

    def f(p):
        n[0] += 1
        if n[0] > 200:
            raise Boom("bad point")
        return sphere_field(p)

    with pytest.raises(Boom, match="bad point"):
        surfmesh.mesh_implicit(f, bbox=BOX, size=0.05, distance=0.005)


def test_an_exception_at_the_first_call_propagates():
    def f(p):
        raise KeyError("first")

    with pytest.raises(KeyError):
        surfmesh.mesh_implicit(f, bbox=BOX)


def test_a_function_with_the_wrong_output_shape_is_refused():
    with pytest.raises(ValueError, match="one value per point"):
        surfmesh.mesh_implicit(lambda p: p, bbox=BOX)


def test_bad_implicit_inputs():
    with pytest.raises(ValueError, match="needs a bounding box"):
        surfmesh.mesh_implicit(sphere_field)
    with pytest.raises(ValueError, match="needs a bounding box"):
        surfmesh.mesh_implicit("x^2 + y^2 + z^2 - 1")
    with pytest.raises(ValueError, match="neither a built-in surface"):
        surfmesh.mesh_implicit("doughnut")
    with pytest.raises(ValueError, match="cannot parse the expression"):
        surfmesh.mesh_implicit("x^2 +* y", bbox=BOX)
    with pytest.raises(ValueError, match="negative .* on the bounding box"):
        surfmesh.mesh_implicit(lambda p: sphere_field(p) - 9.0, bbox=BOX)
    with pytest.raises(ValueError, match="bbox must be 6 numbers"):
        surfmesh.mesh_implicit(sphere_field, bbox=(0, 1))
    # A disc 0.002 thick, under the default minimum size (3.4e-3): refused before refinement,
    # with the minimum size that would mesh it.
    with pytest.raises(ValueError, match="thinner than the minimum size.*lower --min-size to 1.000e-3"):
        surfmesh.mesh_implicit(
            "max(sqrt(x^2+y^2)-1, abs(z)-0.001)", bbox=(-1.2, -1.2, -0.2, 1.2, 1.2, 0.2)
        )
    assert "torus" in surfmesh.BUILTIN_SURFACES


def test_threads_and_seed_are_accepted():
    _, _, a = surfmesh.mesh_implicit("sphere", size=0.2, distance=0.02, threads=1, seed=3)
    _, _, b = surfmesh.mesh_implicit("sphere", size=0.2, distance=0.02, threads=2, seed=3)
    assert a["params"]["seed"] == 3 and a["complete"] and b["complete"]


CTRL_C_CHILD = """
import signal, sys, surfmesh
# A process started in the background by a non-interactive shell inherits SIGINT ignored;
# Ctrl-C must raise KeyboardInterrupt here whatever the parent did.
signal.signal(signal.SIGINT, signal.default_int_handler)
def started(_):
    print("running", flush=True)
try:
    surfmesh.mesh_implicit("tanglecube", size=0.004, distance=0.0004, progress=started)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(0)
print("finished", flush=True)
sys.exit(1)
"""


def test_ctrl_c_interrupts_a_long_run():
    # In a child process, so the signal reaches a run whatever the test process's own signal
    # handling is (pytest plugins, earlier tests); sent once the run reports progress.
    import signal
    import subprocess
    import sys
    import time

    child = subprocess.Popen([sys.executable, "-c", CTRL_C_CHILD], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "running"
        start = time.perf_counter()
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=60)
        assert child.returncode == 0 and "interrupted" in out, out
        assert time.perf_counter() - start < 10
    finally:
        if child.poll() is None:
            child.kill()


def test_csg_built_ins_keep_their_creases(tmp_path):
    out = tmp_path / "cms.polylines.txt"
    V, F, r = surfmesh.mesh_implicit("cube-minus-sphere", features_out=out)
    assert r["complete"] and r["closed"] and r["genus"] == 5 and r["components"] == 1
    p = r["protection"]
    assert p["links_missing"] == 0 and p["corners_missing"] == 0 and p["curves"] > 0
    assert p["min_angle_away_from_balls_deg"] >= 30 - 1e-9
    assert out.exists()
    _, _, off = surfmesh.mesh_implicit("sphere", size=0.2, distance=0.02)
    assert off.get("protection") is None
    with pytest.raises(ValueError, match="features"):
        surfmesh.mesh_implicit("sphere", size=0.2, features=60)


def test_an_expression_keeps_the_creases_of_its_abs_min_max():
    cube = "max(abs(x), abs(y), abs(z)) - 0.5"
    V, F, r = surfmesh.mesh_implicit(cube, bbox=(-1, -1, -1, 1, 1, 1))
    assert r["complete"] and r["closed"] and r["genus"] == 0
    f = r["params"]["features"]
    assert (f["source"], f["curves"], f["corners"]) == ("angle 60", 12, 8)
    # The 8 corners are output vertices.
    for c in np.array(np.meshgrid([-0.5, 0.5], [-0.5, 0.5], [-0.5, 0.5])).T.reshape(-1, 3):
        assert np.linalg.norm(V - c, axis=1).min() < 1e-6
    _, _, off = surfmesh.mesh_implicit(cube, bbox=(-1, -1, -1, 1, 1, 1), features="off")
    assert off.get("protection") is None and off["params"]["features"]["source"] == "off"
