"""run_corpus.py end to end against a fake surfmesh binary (the real corpus runs in run.sh)."""

import csv
import json
import os
import stat
import subprocess
import sys

import pytest

import run_corpus
from shapes import cube, write_obj

HERE = os.path.dirname(os.path.abspath(__file__))
RUN = os.path.join(os.path.dirname(HERE), "run_corpus.py")


@pytest.fixture
def fake_binary(tmp_path):
    p = tmp_path / "surfmesh"
    p.write_text(f"#!/bin/sh\nexec {sys.executable} {os.path.join(HERE, 'fake_surfmesh.py')} \"$@\"\n")
    p.chmod(p.stat().st_mode | stat.S_IEXEC)
    return str(p)


def write_corpus(tmp_path, torus_genus=1, torus_angle=20.0):
    mesh = tmp_path / "box.obj"
    write_obj(mesh, *cube())
    corpus = tmp_path / "corpus.toml"
    corpus.write_text(
        "cases = [\n"
        '  { name = "sphere", kind = "implicit", input = "sphere", args = ["--size", "0.1"], genus = 0, components = 1, hausdorff_rel = 0.01 },\n'
        f'  {{ name = "torus", kind = "implicit", input = "torus", angle = {torus_angle}, genus = {torus_genus}, hausdorff_rel = 0.01 }},\n'
        f'  {{ name = "box", kind = "remesh", input = "{mesh}", size_rel = 0.1, hausdorff_rel = 0.001 }},\n'
        "]\n[defaults]\nangle = 30.0\n"
        'require = ["closed", "manifold", "oriented", "outward", "no_self_intersections", "cli_agrees"]\n'
    )
    return str(corpus)


def run(binary, corpus, out, env_mode="good"):
    env = dict(os.environ, FAKE_SURFMESH_MODE=env_mode)
    return subprocess.run([sys.executable, RUN, "--binary", binary, "--driver", "cli", "--corpus", corpus,
                           "--out", str(out)],
                          capture_output=True, text=True, env=env, timeout=300)


def test_corpus_passes_with_correct_outputs(tmp_path, fake_binary):
    out = tmp_path / "out"
    res = run(fake_binary, write_corpus(tmp_path), out)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "corpus: 3 passed, 0 failed" in res.stdout
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert [r["case"] for r in rows] == ["sphere", "torus", "box"]
    assert all(r["result"] == "PASS" for r in rows)
    assert rows[1]["genus"] == "1 (1)"
    md = (out / "summary.md").read_text()
    assert "| sphere | implicit |" in md
    for name in ("sphere", "torus", "box"):
        png = out / f"{name}_angles.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        rep = json.loads((out / f"{name}.report.json").read_text())
        assert rep["validation"]["closed"]
    # the remesh case got its --size from the bbox diagonal (sqrt 3) and the angle bound
    rep = json.loads((out / "box.report.json").read_text())
    assert "--size 0.173205" in rep["command"] and "--angle 30" in rep["command"]


def test_corpus_fails_on_broken_outputs(tmp_path, fake_binary):
    out = tmp_path / "out"
    res = run(fake_binary, write_corpus(tmp_path), out, env_mode="hole")
    assert res.returncode == 1
    rows = {r["case"]: r for r in csv.DictReader(open(out / "summary.csv"))}
    assert all(r["result"] == "FAIL" for r in rows.values())
    assert "not closed" in rows["box"]["failures"]
    assert "surfmesh reports closed=True, validator finds False" in rows["box"]["failures"]


def test_corpus_fails_on_wrong_genus_and_angle(tmp_path, fake_binary):
    out = tmp_path / "out"
    res = run(fake_binary, write_corpus(tmp_path, torus_genus=2, torus_angle=35.0), out)
    assert res.returncode == 1
    rows = {r["case"]: r for r in csv.DictReader(open(out / "summary.csv"))}
    assert rows["sphere"]["result"] == "PASS"
    assert "genus 1 != expected 2" in rows["torus"]["failures"]
    assert "min angle" in rows["torus"]["failures"]


def test_corpus_reports_a_crashing_binary(tmp_path, fake_binary):
    res = run(fake_binary, write_corpus(tmp_path), tmp_path / "out", env_mode="crash")
    assert res.returncode == 1
    assert "surfmesh exited 3" in res.stdout


def test_expected_rejections_and_expression_reference(tmp_path, fake_binary):
    V, F = cube()
    open_mesh = tmp_path / "open.obj"
    write_obj(open_mesh, V, F[2:])
    closed = tmp_path / "closed.obj"
    write_obj(closed, V, F)
    corpus = tmp_path / "c.toml"
    corpus.write_text(
        "cases = [\n"
        f'  {{ name = "open", kind = "remesh", input = "{open_mesh}", expect_exit = 2, stderr_contains = "hint" }},\n'
        f'  {{ name = "closed", kind = "remesh", input = "{closed}", expect_exit = 2 }},\n'
        '  { name = "two", kind = "implicit", input = "min(x^2+y^2+z^2-1, (x-3)^2+y^2+z^2-1)", '
        'bbox = [-1.5, -1.5, -1.5, 4.5, 1.5, 1.5], reference = "two_spheres", hausdorff_rel = 0.01 },\n'
        "]\n"
    )
    out = tmp_path / "out"
    res = run(fake_binary, str(corpus), out)
    assert res.returncode == 1
    rows = {r["case"]: r for r in csv.DictReader(open(out / "summary.csv"))}
    assert rows["open"]["result"] == "PASS (exit 2)"
    assert rows["closed"]["result"] == "FAIL"
    assert "surfmesh exited 0, expected 2" in rows["closed"]["failures"]
    assert rows["two"]["result"] == "PASS", rows["two"]["failures"]
    assert rows["two"]["components"] == "2 (2)"  # expected count taken from the reference surface
    rep = json.loads((out / "two.report.json").read_text())
    assert "--bbox -1.5,-1.5,-1.5,4.5,1.5,1.5" in rep["command"]
    assert rep["validation"]["distance"]["hausdorff_rel"] < 0.01


def test_missing_binary_is_a_setup_error(tmp_path):
    res = subprocess.run([sys.executable, RUN, "--binary", str(tmp_path / "nope"), "--corpus",
                          write_corpus(tmp_path), "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert res.returncode == 2


def test_repository_corpus_parses():
    cases, defaults = run_corpus.load_corpus(os.path.join(os.path.dirname(HERE), "corpus.toml"))
    names = {c["name"] for c in cases}
    assert {"sphere", "torus", "genus2", "tanglecube", "spot", "rocker-arm", "fandisk"} <= names
    for c in cases:
        ref = run_corpus.implicit_reference(c)
        if c["kind"] == "implicit":
            assert ref is not None, f"{c['name']}: no reference surface for the distance check"
    for c in cases:
        assert c["kind"] in ("implicit", "remesh")
        if c["kind"] == "remesh":
            assert os.path.exists(run_corpus.resolve_input(c)), c["input"]
        if "expect_exit" not in c:
            assert c["angle"] > 0 and c["hausdorff_rel"] > 0


def test_the_python_driver_runs_the_module_with_the_cli_contract(tmp_path):
    pytest.importorskip("surfmesh")
    drv = os.path.join(os.path.dirname(HERE), "py_driver.py")
    out = tmp_path / "s.obj"
    res = subprocess.run([sys.executable, drv, "implicit", "sphere", "-o", str(out), "--size", "0.2",
                          "--distance", "0.02", "--angle", "30", "--json"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    rep = json.loads(res.stdout)
    assert rep["driver"] == "python" and rep["closed"] and rep["genus"] == 0 and out.exists()
    bad = subprocess.run([sys.executable, drv, "remesh", str(tmp_path / "missing.obj"), "-o", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "missing.obj" in bad.stderr


def test_corpus_through_the_python_driver(tmp_path):
    pytest.importorskip("surfmesh")
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, RUN, "--driver", "python", "--corpus", write_corpus(tmp_path),
                          "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert [r["driver"] for r in rows] == ["python"] * 3 and all(r["result"] == "PASS" for r in rows)
