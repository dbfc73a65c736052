"""Shared fixtures: small meshes made by surfmesh itself and the shared test meshes."""

from pathlib import Path

import pytest

import surfmesh

ROOT = Path(__file__).resolve().parents[2]
MESHES = ROOT.parent / "shared" / "meshes"


@pytest.fixture(scope="session")
def torus():
    """A coarse torus (V, F, report)."""
    return surfmesh.mesh_implicit("torus", size=0.1, distance=0.01)


@pytest.fixture(scope="session")
def sphere():
    return surfmesh.mesh_implicit("sphere", size=0.2, distance=0.02)


def shared_mesh(name):
    p = MESHES / name
    if not p.exists():
        pytest.skip(f"{p} not present")
    return p
