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
    assert "torus" in surfmesh.BUILTIN_SURFACES


def test_threads_and_seed_are_accepted():
    _, _, a = surfmesh.mesh_implicit("sphere", size=0.2, distance=0.02, threads=1, seed=3)
    _, _, b = surfmesh.mesh_implicit("sphere", size=0.2, distance=0.02, threads=2, seed=3)
    assert a["params"]["seed"] == 3 and a["complete"] and b["complete"]


def test_ctrl_c_interrupts_a_long_run():
    import os
    import signal
    import threading
    import time

    # The interrupt is sent once the run has started (its first progress report), so a slow
    # start on a loaded machine cannot make it arrive before or after the run.
    timers = []

    def started(_):
        if not timers:
            timers.append(threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT)))
            timers[0].start()

    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        surfmesh.mesh_implicit("tanglecube", size=0.004, distance=0.0004, progress=started)
    assert timers, "the run never reported progress"
    assert time.perf_counter() - start < 30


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
