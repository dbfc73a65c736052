from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

CANCELLED: str
BUILTIN_SURFACES: List[str]

def read(path: str) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...
def write(path: str, vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> None: ...
def check(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    reference: Optional[Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], str]] = ...,
    samples: int = ...,
) -> str: ...
def remesh(
    vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64], **kw: Any
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], str]: ...
def mesh_implicit(
    spec: Optional[str] = ..., function: Optional[Callable[[Any], Any]] = ..., **kw: Any
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], str]: ...
