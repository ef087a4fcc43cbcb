"""laxray: mechanical search on shelves (the LAX-RAY paper's simulator, perception, policies
and Table I) as a Python library over the C++ engine.

The compiled core (`laxray._core`) holds the engine: `Env`, `BatchEnv`, `Policy`,
`OraclePerception`, `FcnPerception`, `decide_batch`, `bench`, ... (all re-exported here).
`laxray.ShelfEnv` and `laxray.VectorShelfEnv` wrap them in gymnasium's and EnvPool's shapes.
"""
import os as _os

try:
    import numpy as _numpy  # noqa: F401  (the observations are NumPy arrays)
except ImportError as _e:  # pragma: no cover - exercised only on a machine without NumPy
    raise ImportError("laxray needs NumPy (Debian: python3-numpy); "
                      "install it before importing laxray") from _e

from . import _core
from ._core import *  # noqa: F401,F403  (the engine's public names)
from ._core import Error, __version__

# the learned perception's model as installed beside the package (pip, cmake --install) or as
# found in the build tree (build/python/laxray/models)
MODEL_DIR = _os.path.join(_os.path.dirname(__file__), "models")


def default_fcn_model():
    """Path of the bundled FCN model (`models/fcn.onnx` inside the package)."""
    return _os.path.join(MODEL_DIR, "fcn.onnx")


def FcnPerception(model=None):
    """The learned perception (ONNX FCN, its card `fcn.json` beside it); `model`: a path, or
    None for the model bundled with the package."""
    return _core.FcnPerception(default_fcn_model() if model is None else model)


def bench(policies=None, **kwargs):
    """Run the Table I protocol like `laxray bench` and return its result JSON (a dict).

    `policies`: a list of names and Python policy objects (with `name` and
    `decide(observation, memory) -> PushAction | None`). Keywords as the command's flags
    (config, the protocol's keys: occluders, scenes, seed, ...; noise, shard, threads, out,
    markdown) and the option sections as dicts; `laxray._core.bench`'s help lists them all from
    their tables (docs/options.md). With perception "fcn" and no `fcn_model` (here or in the
    config), the bundled model is used."""
    if _os.path.exists(default_fcn_model()):
        kwargs["_default_fcn_model"] = default_fcn_model()
    return _core.bench(policies, **kwargs)


from . import spaces  # noqa: E402
from .envs import ShelfEnv, VectorShelfEnv  # noqa: E402

__all__ = [n for n in dir(_core) if not n.startswith("_")] + [
    "__version__", "FcnPerception", "bench", "default_fcn_model", "MODEL_DIR", "spaces",
    "ShelfEnv", "VectorShelfEnv"]
