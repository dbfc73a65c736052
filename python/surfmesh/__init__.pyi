from os import PathLike
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Length = Union[float, int, str]
Progress = Union[None, bool, Callable[[Dict[str, Any]], Any]]
Mesh = Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], Dict[str, Any]]
PathArg = Union[str, "PathLike[str]"]
Features = Union[None, bool, float, int, str, "PathLike[str]"]

__version__: str
BUILTIN_SURFACES: Tuple[str, ...]

def remesh(
    vertices: npt.ArrayLike,
    faces: npt.ArrayLike,
    *,
    size: Optional[Length] = ...,
    distance: Optional[Length] = ...,
    angle: float = ...,
    eps: Optional[float] = ...,
    algorithm: str = ...,
    lam: float = ...,
    min_size: Optional[Length] = ...,
    max_vertices: Optional[int] = ...,
    features: Features = ...,
    features_out: Optional[PathArg] = ...,
    feature_scale: Optional[Length] = ...,
    input: str = ...,
    threads: Optional[int] = ...,
    seed: int = ...,
    allow_open: bool = ...,
    progress: Progress = ...,
) -> Mesh: ...
def mesh_implicit(
    surface: Union[str, Callable[[npt.NDArray[np.float64]], npt.ArrayLike]],
    *,
    bbox: Optional[Sequence[float]] = ...,
    size: Optional[Length] = ...,
    distance: Optional[Length] = ...,
    angle: float = ...,
    eps: Optional[float] = ...,
    algorithm: str = ...,
    lam: float = ...,
    min_size: Optional[Length] = ...,
    max_vertices: Optional[int] = ...,
    features: Features = ...,
    features_out: Optional[PathArg] = ...,
    threads: Optional[int] = ...,
    seed: int = ...,
    progress: Progress = ...,
) -> Mesh: ...
def check(
    vertices: npt.ArrayLike,
    faces: npt.ArrayLike,
    reference: Union[None, PathArg, Tuple[npt.ArrayLike, npt.ArrayLike]] = ...,
    *,
    samples: int = ...,
) -> Dict[str, Any]: ...
def read(path: PathArg) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...
def write(path: PathArg, vertices: npt.ArrayLike, faces: npt.ArrayLike) -> None: ...
def remesh_trimesh(mesh: Any, **kw: Any) -> Any: ...
def batch(
    paths: Union[PathArg, Iterable[PathArg]],
    out_dir: PathArg,
    *,
    client: Any = ...,
    timeout: Optional[float] = ...,
    jobs: Optional[int] = ...,
    ext: str = ...,
    **options: Any,
) -> List[Dict[str, Any]]: ...
