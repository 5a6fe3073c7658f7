"""motionedit: the Python client of the motionedit motion-editing service.

    import motionedit
    with motionedit.Client("127.0.0.1:50051") as client:
        result = client.edit("walk.npz", "raise your left arm higher",
                             sampler="dpmpp2m", steps=20,
                             on_progress=lambda step, total: print(step, total))
        result.save_npz("walk_edit.npz")

docs/python.md documents the API.
"""

from ._bvh import BvhError, default_offsets, format_bvh, parse_bvh, read_bvh, write_bvh
from ._retarget import RetargetError, detect_joint_map, retarget_positions
from ._rotation import axis_angle_to_matrix, matrix_to_axis_angle
from ._client import Client, EditError, EditResult, Limits, ModelInfo, SourceDistance
from ._skeleton import JOINT_NAMES, JOINT_PARENTS
from ._source import Source, SourceError, load_source, save_npz

__all__ = [
    "Client", "EditError", "EditResult", "Limits", "ModelInfo", "SourceDistance",
    "Source", "SourceError", "load_source", "save_npz", "BvhError", "parse_bvh", "read_bvh", "format_bvh", "write_bvh",
    "default_offsets", "RetargetError", "detect_joint_map", "retarget_positions",
    "JOINT_NAMES", "JOINT_PARENTS", "axis_angle_to_matrix", "matrix_to_axis_angle",
]
__version__ = "0.1.0"
