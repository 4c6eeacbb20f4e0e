"""graspvs's Python twin: the grasp CNN and the VS CNNs of lib/graspvs/models in PyTorch (nets),
the grasp pre/post-processing of `graspvs predict` (grasp), the VS pre-processing of the VS
predictor (vs), and a reader for `graspvs export --format weights` files (weights). See
python/README.md.

    import cv2, graspvs
    from graspvs import grasp
    model, meta = graspvs.load("grasp_cnn.weights.pt")
    rect = grasp.predict(model, meta, cv2.imread("pcd0100r.png"))   # as `graspvs predict --json`

The networks need only torch; grasp and vs also need numpy and OpenCV (cv2), and are imported
on first use, so `from graspvs.nets import GraspNet` works without them.
"""
import importlib

from .nets import (ConvTrunk, Correlation, GraspNet, RegressionHead, Vs1, Vs2, Vs3, Vs4, VsDecoder,
                   build, build_model, count_trainable, trunk_output_side)

__version__ = "0.1.0"
__all__ = ["ConvTrunk", "Correlation", "GraspNet", "RegressionHead", "Vs1", "Vs2", "Vs3", "Vs4", "VsDecoder", "build",
           "build_model", "count_trainable", "trunk_output_side", "load", "save", "make_meta", "FORMAT",
           "predict_grasp", "velocity", "weights", "grasp", "vs"]

# Lazily imported names: (module, attribute); attribute None is the module itself. The grasp
# predictor is predict_grasp here: graspvs.predict is the command-line module.
_LAZY = {
    "load": ("weights", "load"), "save": ("weights", "save"), "make_meta": ("weights", "make_meta"),
    "FORMAT": ("weights", "FORMAT"), "predict_grasp": ("grasp", "predict"), "velocity": ("vs", "velocity"),
    "weights": ("weights", None), "grasp": ("grasp", None), "vs": ("vs", None),
}


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError("module 'graspvs' has no attribute %r" % (name,))
    module, attr = _LAZY[name]
    m = importlib.import_module("." + module, __name__)
    return m if attr is None else getattr(m, attr)
