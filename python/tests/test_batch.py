"""batch: one process per model, a broken file, resuming, Dask."""

import json

import pytest

import surfmesh
from conftest import shared_mesh


@pytest.fixture()
def folder(tmp_path, torus, sphere):
    d = tmp_path / "in"
    d.mkdir()
    surfmesh.write(d / "torus.obj", *torus[:2])
    surfmesh.write(d / "sphere.ply", *sphere[:2])
    (d / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    return d


def check_results(results, out):
    by_name = {r["input"].rsplit("/", 1)[-1]: r for r in results}
    assert set(by_name) == {"torus.obj", "sphere.ply", "broken.obj"}
    assert "refers to vertex" in by_name["broken.obj"]["error"]
    for name, genus in (("torus.obj", 1), ("sphere.ply", 0)):
        r = by_name[name]
        assert "error" not in r, r
        assert r["report"]["genus"] == genus and r["report"]["complete"]
        stem = name.split(".")[0]
        assert (out / f"{stem}.obj").exists()
        assert json.loads((out / f"{stem}.json").read_text())["genus"] == genus


def test_local_batch_isolates_a_broken_file_and_resumes(folder, tmp_path):
    out = tmp_path / "out"
    results = surfmesh.batch(folder, out, size="8%", jobs=2)
    check_results(results, out)
    again = surfmesh.batch(folder, out, size="8%")
    assert sum(bool(r.get("skipped")) for r in again) == 2


def test_a_timeout_is_an_error_for_that_model_only(tmp_path):
    out = tmp_path / "out"
    spot = shared_mesh("rocker-arm.obj")
    results = surfmesh.batch([spot], out, timeout=0.5, size="0.5%")
    assert "timed out" in results[0]["error"]


def test_dask_local_cluster_with_two_workers(folder, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        results = surfmesh.batch(folder, out, client=client, size="8%")
        workers = {w for w in client.scheduler_info()["workers"]}
    assert len(workers) == 2
    check_results(results, out)
