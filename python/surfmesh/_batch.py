"""Batch remeshing: one process per model, a timeout each, local or on Dask.

``batch(paths, out_dir)`` remeshes every model into ``out_dir/NAME.obj`` with
its report in ``out_dir/NAME.json``. Each model runs in a fresh Python process
(``python -m surfmesh._batch``), so a crash, a hang past ``timeout`` or a
memory blow-up costs that model only. A model whose output and report both
exist is skipped (the run is resumable). With a ``dask.distributed.Client``
the models are mapped over the cluster's workers (each worker starts the
model's process); without one, a local pool of ``jobs`` concurrent processes
runs them. The result is one dict per model, in input order.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Union

#: Extensions a directory scan picks up.
MESH_EXTENSIONS = (".obj", ".off", ".ply", ".stl", ".glb", ".gltf")


def _model_paths(paths: Union[str, os.PathLike, Iterable[Union[str, os.PathLike]]]) -> List[Path]:
    """A directory (its mesh files, sorted), a list file (one path a line), or paths."""
    if isinstance(paths, (str, os.PathLike)):
        p = Path(paths)
        if p.is_dir():
            return sorted(q for q in p.iterdir() if q.suffix.lower() in MESH_EXTENSIONS)
        if p.suffix.lower() in MESH_EXTENSIONS:
            return [p]
        base = p.parent
        lines = [s.strip() for s in p.read_text().splitlines()]
        return [Path(s) if os.path.isabs(s) else base / s for s in lines if s and not s.startswith("#")]
    return [Path(q) for q in paths]


def _targets(paths: List[Path], out_dir: Path, ext: str) -> List[Path]:
    """Output paths; models with the same file stem get distinct names."""
    seen: Dict[str, int] = {}
    out = []
    for p in paths:
        stem = p.stem
        k = seen.get(stem, 0)
        seen[stem] = k + 1
        out.append(out_dir / (f"{stem}{ext}" if k == 0 else f"{stem}-{k}{ext}"))
    return out


def run_model(path: str, output: str, options: Dict[str, Any], timeout: Optional[float]) -> Dict[str, Any]:
    """Remesh one model in its own process; the result dict of :func:`batch`.

    Runs where it is called: on a Dask worker, the worker starts the process.
    """
    report_path = Path(output).with_suffix(".json")
    result: Dict[str, Any] = {"input": path, "output": output}
    if Path(output).exists() and report_path.exists():
        try:
            result["report"] = json.loads(report_path.read_text())
            result["skipped"] = True
            return result
        except ValueError:
            pass  # a torn report: run again
    start = time.perf_counter()
    cmd = [sys.executable, "-m", "surfmesh._batch", json.dumps({"input": path, "output": output, "options": options})]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        result["error"] = f"timed out after {timeout} s"
        result["seconds"] = time.perf_counter() - start
        return result
    result["seconds"] = time.perf_counter() - start
    lines = [s for s in proc.stdout.splitlines() if s.startswith("{")]
    child = json.loads(lines[-1]) if lines else {}
    if proc.returncode == 0 and "report" in child:
        result["report"] = child["report"]
    else:
        err = child.get("error") or (proc.stderr.strip().splitlines() or [f"exit code {proc.returncode}"])[-1]
        result["error"] = err
        if "type" in child:
            result["error_type"] = child["type"]
    return result


def batch(
    paths: Union[str, os.PathLike, Iterable[Union[str, os.PathLike]]],
    out_dir: Union[str, os.PathLike],
    *,
    client: Any = None,
    timeout: Optional[float] = None,
    jobs: Optional[int] = None,
    ext: str = ".obj",
    **options: Any,
) -> List[Dict[str, Any]]:
    """Remesh many models, each in its own process; one dict per model.

    ``paths``: a directory, a file listing one mesh path per line, or an
    iterable of paths. ``options`` are :func:`surfmesh.remesh`'s keyword
    arguments; ``threads`` defaults to 1 per model (the parallelism is across
    models). Each dict has ``input``, ``output`` and either ``report`` (the
    run's report, also written next to the output as NAME.json) or ``error``
    (the message); ``skipped`` is True for a model already done. ``client``:
    a ``dask.distributed.Client`` to run on; otherwise ``jobs`` local
    processes at a time (default: the number of cores).
    """
    models = _model_paths(paths)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    options = dict(options)
    options.setdefault("threads", 1)
    options["progress"] = False
    targets = _targets(models, out, ext)
    args = [(str(p), str(t)) for p, t in zip(models, targets)]
    if client is not None:
        futures = client.map(
            run_model,
            [a[0] for a in args],
            [a[1] for a in args],
            options=options,
            timeout=timeout,
            pure=False,
        )
        return list(client.gather(futures))
    with ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        return list(pool.map(lambda a: run_model(a[0], a[1], options, timeout), args))


def _child(spec: Dict[str, Any]) -> int:
    """The model's process: read, remesh, write output and report; print one JSON line."""
    import warnings

    import surfmesh

    path, output, options = spec["input"], spec["output"], spec["options"]
    try:
        V, F = surfmesh.read(path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            V2, F2, report = surfmesh.remesh(V, F, **options)
        report["input"] = path
        report["output"] = output
        surfmesh.write(output, V2, F2)
        tmp = Path(output).with_suffix(".json.tmp")
        tmp.write_text(json.dumps(report))
        os.replace(tmp, Path(output).with_suffix(".json"))
    except Exception as e:  # reported to the parent, one line
        print(json.dumps({"error": str(e), "type": type(e).__name__}))
        return 1
    print(json.dumps({"report": report}))
    return 0


if __name__ == "__main__":
    sys.exit(_child(json.loads(sys.argv[1])))
