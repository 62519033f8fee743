"""COME text-to-motion from Python: a binding of libcome's C ABI (come.h) through ctypes.

    import come
    model = come.Model("assets/models/default")
    clip = model.generate("A person walks forward and waves.", seconds=4, seed=1)[0]
    clip.export("walk.glb")

libcome is found through COME_LIBRARY (the path of libcome.so), a copy inside this package, or an
installed one; come.load_library(path) picks it explicitly before first use.
"""

import ctypes

from . import _library
from ._library import SAMPLERS, TRAJECTORY_EXACT, TRAJECTORY_FREE, TRAJECTORY_GUIDE
from .character import Character
from .clip import Animation, Clip
from .errors import (Cancelled, ComeError, FileError, InvalidArgument, ModelError,
                     Unsupported, check)
from .model import Job, Model
from .targets import Target

__version__ = "1.8.0"

LOG_DEBUG, LOG_INFO, LOG_WARNING, LOG_ERROR = 0, 1, 2, 3


def load_library(path=None):
    """Loads libcome (see the module's help for where it looks); returns the ctypes library."""
    return _library.load(path)


def version():
    """The library's version string, "come MAJOR.MINOR.PATCH"."""
    return _library.load().come_version_string().decode()


def cuda_device_count():
    """CUDA devices libcome can use here (0 where its LibTorch has no CUDA or there is no GPU)."""
    return int(_library.load().come_cuda_device_count())


def set_num_threads(threads):
    """LibTorch's intra-op threads (<= 0: the cores); effective before the first model load."""
    check(_library.load().come_set_num_threads(int(threads)), "set_num_threads")


_log_callback = None  # kept alive while the library may call it


def set_log_callback(callback, min_level=LOG_INFO):
    """callback(level, message) for the library's log at min_level and above (any thread);
    None turns logging off."""
    global _log_callback
    lib = _library.load()
    if callback is None:
        check(lib.come_set_log_callback(_library.LOG_FN(), None, min_level), "set_log_callback")
        _log_callback = None
        return

    def call(level, message, _user_data):
        try:
            callback(level, message.decode("utf-8", "replace"))
        except Exception:  # an exception cannot cross the C boundary
            pass

    c_callback = _library.LOG_FN(call)
    check(lib.come_set_log_callback(c_callback, None, min_level), "set_log_callback")
    _log_callback = c_callback


__all__ = [
    "Animation", "Cancelled", "Character", "Clip", "ComeError", "FileError", "InvalidArgument",
    "Job", "Model", "ModelError", "SAMPLERS", "TRAJECTORY_EXACT", "TRAJECTORY_FREE",
    "TRAJECTORY_GUIDE", "Unsupported", "load_library", "set_log_callback", "set_num_threads",
    "version",
]
