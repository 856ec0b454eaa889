from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
SYNTH_OPTIONS: Tuple[str, ...]

class GraspforgeError(Exception): ...

def load_mesh(
    path: Union[str, Path], units: str = "m", scale: float = 1.0
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...
def synthesize(
    vertices: Any,
    faces: Any = None,
    grasps: int = 10,
    seed: int = 1,
    hand: Optional[str] = None,
    model: Optional[Union[str, Path]] = None,
    **synth_options: Any,
) -> Dict[str, Any]: ...

def evaluate(records: Any, vertices: Any, faces: Any = None, backend: str = "auto", **metric_options: Any) -> Dict[str, Any]: ...
def quality(
    records: Any, vertices: Any, faces: Any = None, friction: float = 0.5, reference: Optional[Union[str, Path]] = None
) -> Dict[str, Any]: ...

def train(
    inputs: Any = (),
    format: str = "exp-map",
    output: Optional[Union[str, Path]] = None,
    hand: str = "default-right",
    **train_options: Any,
) -> Dict[str, Any]: ...
def export(
    records: Any, out: Union[str, Path], format: str = "gltf", vertices: Any = None, faces: Any = None, up_z: bool = False
) -> str: ...

class Hand:
    spec: str
    id: str
    side: str
    length: float
    joint_names: List[str]
    joint_rest: npt.NDArray[np.float64]
    sensor_names: List[str]
    sensor_groups: List[str]
    sensor_radii: npt.NDArray[np.float64]
    def __init__(self, spec: str = "default-right") -> None: ...
