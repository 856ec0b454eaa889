from pathlib import Path
from typing import Any, Dict, Union

def library(
    input: Union[str, Path],
    out: Union[str, Path],
    grasps_per_object: int = 10,
    resume: bool = False,
    scenes: bool = True,
    thumbnails: bool = False,
    num_cpus_per_task: float = 1.0,
    max_retries: int = 3,
    **synth_options: Any,
) -> Dict[str, Any]: ...
def is_done(out: Union[str, Path], object_id: str) -> bool: ...
