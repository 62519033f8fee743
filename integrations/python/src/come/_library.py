"""The C ABI of libcome (plugin/include/come/come.h) declared for ctypes, and where the library is.

Only come.h is bound: every struct here mirrors its published layout (64-bit), and each function
carries its argument and return types so ctypes converts and checks them.
"""

import ctypes
import ctypes.util
import os
import threading
from pathlib import Path

ABI_VERSION = 1  # COME_ABI_VERSION this binding was written against
MIN_MINOR = 8  # needs the start heading (since 1.8)

OK = 0
PENDING = 1
ERR_ARG = -1
ERR_IO = -2
ERR_MODEL = -3
ERR_CANCELLED = -4
ERR_INTERNAL = -5
ERR_UNSUPPORTED = -6

TRAJECTORY_FREE = 0
TRAJECTORY_EXACT = 1
TRAJECTORY_GUIDE = 2
SPACES = {"world": 0, "body": 1}
HEADING_AUTO = 0
HEADING_FIXED = 1

SAMPLERS = {"dpmpp-sde": 0, "dpmpp-ode": 1, "ddim": 2, "ddpm": 3, "lcm": 4}

PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int32, ctypes.c_int32, ctypes.c_int32, ctypes.c_void_p)
LOAD_PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int32, ctypes.c_int32, ctypes.c_int32,
                                    ctypes.c_void_p)
LOG_FN = ctypes.CFUNCTYPE(None, ctypes.c_int32, ctypes.c_char_p, ctypes.c_void_p)


class GenerateParams(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("reserved0", ctypes.c_uint32),
        ("prompt", ctypes.c_char_p),
        ("seconds", ctypes.c_float),
        ("cfg_scale", ctypes.c_float),
        ("steps", ctypes.c_int32),
        ("sampler", ctypes.c_int32),
        ("seed", ctypes.c_uint64),
        ("trajectory_xyz", ctypes.POINTER(ctypes.c_float)),
        ("trajectory_mask", ctypes.POINTER(ctypes.c_uint8)),
        ("trajectory_frames", ctypes.c_int32),
        ("control_scale", ctypes.c_float),
        ("progress", PROGRESS_FN),
        ("user_data", ctypes.c_void_p),
        ("prompts", ctypes.POINTER(ctypes.c_char_p)),
        ("prompt_count", ctypes.c_int32),
        ("samples_per_prompt", ctypes.c_int32),
        ("targets", ctypes.c_void_p),
        ("target_count", ctypes.c_int32),
        ("guidance", ctypes.c_float),
        ("pin_feet", ctypes.c_int32),
        ("reserved1", ctypes.c_uint32),
        ("heading_mode", ctypes.c_int32),
        ("heading", ctypes.c_float),
    ]


class JointTargetStruct(ctypes.Structure):
    _fields_ = [
        ("frame", ctypes.c_int32),
        ("joint", ctypes.c_int32),
        ("x", ctypes.c_float),
        ("y", ctypes.c_float),
        ("z", ctypes.c_float),
        ("weight", ctypes.c_float),
        ("space", ctypes.c_int32),
        ("horizontal", ctypes.c_int32),
    ]


class TimelineSegment(ctypes.Structure):
    _fields_ = [
        ("prompt", ctypes.c_char_p),
        ("start_seconds", ctypes.c_float),
        ("end_seconds", ctypes.c_float),
        ("cfg_scale", ctypes.c_float),
        ("reserved0", ctypes.c_uint32),
    ]


class ComposeParams(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("reserved0", ctypes.c_uint32),
        ("prompt", ctypes.c_char_p),
        ("seconds", ctypes.c_float),
        ("cfg_scale", ctypes.c_float),
        ("steps", ctypes.c_int32),
        ("sampler", ctypes.c_int32),
        ("seed", ctypes.c_uint64),
        ("segments", ctypes.POINTER(TimelineSegment)),
        ("segment_count", ctypes.c_int32),
        ("reserved1", ctypes.c_uint32),
        ("progress", PROGRESS_FN),
        ("user_data", ctypes.c_void_p),
        ("trajectory_xyz", ctypes.POINTER(ctypes.c_float)),
        ("trajectory_mask", ctypes.POINTER(ctypes.c_uint8)),
        ("trajectory_frames", ctypes.c_int32),
        ("reserved2", ctypes.c_uint32),
        ("targets", ctypes.c_void_p),  # since 1.7
        ("target_count", ctypes.c_int32),
        ("guidance", ctypes.c_float),
        ("pin_feet", ctypes.c_int32),
        ("reserved3", ctypes.c_uint32),
    ]


class RetargetParams(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("fps", ctypes.c_int32),
        ("in_place", ctypes.c_int32),
        ("foot_lock", ctypes.c_int32),
    ]


class ModelLoadParams(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("reserved0", ctypes.c_uint32),
        ("device", ctypes.c_char_p),
        ("progress", LOAD_PROGRESS_FN),
        ("user_data", ctypes.c_void_p),
        ("precision", ctypes.c_char_p),  # since 1.3
        ("threads", ctypes.c_int32),
        ("reserved1", ctypes.c_uint32),
    ]


assert ctypes.sizeof(GenerateParams) == 128, "come_generate_params is 128 bytes (64-bit)"
assert ctypes.sizeof(TimelineSegment) == 24, "come_timeline_segment is 24 bytes (64-bit)"
assert ctypes.sizeof(ComposeParams) == 120, "come_compose_params is 120 bytes (64-bit)"
assert ctypes.sizeof(RetargetParams) == 16
assert ctypes.sizeof(ModelLoadParams) == 48

_p = ctypes.c_void_p  # opaque handles
_i32, _i64, _u32, _f32 = ctypes.c_int32, ctypes.c_int64, ctypes.c_uint32, ctypes.c_float
_char_p, _fp = ctypes.c_char_p, ctypes.POINTER(ctypes.c_float)
_out = ctypes.POINTER(ctypes.c_void_p)

# name: (return type, argument types)
_PROTOTYPES = {
    "come_abi_version": (_u32, []),
    "come_version_string": (_char_p, []),
    "come_set_num_threads": (_i32, [_i32]),
    "come_last_error": (_char_p, []),
    "come_set_log_callback": (_i32, [LOG_FN, _p, _i32]),
    "come_model_load_params_init": (_i32, [ctypes.POINTER(ModelLoadParams), _u32]),
    "come_model_load_with_params": (_i32, [_char_p, ctypes.POINTER(ModelLoadParams), _out]),
    "come_model_free": (None, [_p]),
    "come_cuda_device_count": (_i32, []),
    "come_model_device": (_i64, [_p, _char_p, _i64]),
    "come_model_precision": (_i64, [_p, _char_p, _i64]),
    "come_model_has_controlnet": (_i32, [_p]),
    "come_model_name": (_i64, [_p, _char_p, _i64]),
    "come_model_description": (_i64, [_p, _char_p, _i64]),
    "come_model_min_seconds": (_f32, [_p]),
    "come_model_max_seconds": (_f32, [_p]),
    "come_model_fps": (_f32, [_p]),
    "come_model_max_clips_per_job": (_i32, [_p]),
    "come_model_joint_count": (_i32, [_p]),
    "come_model_joint_name": (_i64, [_p, _i32, _char_p, _i64]),
    "come_model_copy_joint_parents": (_i64, [_p, ctypes.POINTER(_i32), _i64]),
    "come_model_example_prompt_count": (_i32, [_p]),
    "come_model_example_prompt": (_i64, [_p, _i32, _char_p, _i64]),
    "come_model_nearest_captions": (
        _i64, [_p, _char_p, _i32, _char_p, _i64, _fp, ctypes.POINTER(_i32)]),
    "come_generate_params_init": (_i32, [ctypes.POINTER(GenerateParams), _u32]),
    "come_job_start": (_i32, [_p, ctypes.POINTER(GenerateParams), _out]),
    "come_job_progress": (_f32, [_p]),
    "come_job_cancel": (None, [_p]),
    "come_job_wait": (_i32, [_p, _i32]),
    "come_job_clip_count": (_i32, [_p]),
    "come_job_take_clip_at": (_i32, [_p, _i32, _out]),
    "come_job_free": (None, [_p]),
    "come_generate": (_i32, [_p, ctypes.POINTER(GenerateParams), _out, _i32,
                             ctypes.POINTER(_i32)]),
    "come_compose_params_init": (_i32, [ctypes.POINTER(ComposeParams), _u32]),
    "come_timeline_start": (_i32, [_p, ctypes.POINTER(ComposeParams), _out]),
    "come_extend_start": (_i32, [_p, _p, ctypes.POINTER(ComposeParams), _out]),
    "come_inbetween_start": (_i32, [_p, _p, _p, ctypes.POINTER(ComposeParams), _out]),
    "come_redo_span_start": (_i32, [_p, _p, _f32, _f32, ctypes.POINTER(ComposeParams), _out]),
    "come_clip_transition_count": (_i32, [_p]),
    "come_clip_transition_frame": (_i32, [_p, _i32]),
    "come_pose_targets": (_i64, [_p, _i32, _i32, _f32, _i32, _p, _i64]),
    "come_model_student": (_i32, [_p, ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_int32),
                                  ctypes.POINTER(ctypes.c_float), ctypes.POINTER(ctypes.c_float)]),
    "come_clip_load_features": (_i32, [_char_p, _out]),
    "come_clip_load": (_i32, [_char_p, _char_p, _out]),
    "come_clip_frames": (_i32, [_p]),
    "come_clip_fps": (_f32, [_p]),
    "come_clip_copy_joints": (_i64, [_p, _fp, _i64]),
    "come_clip_copy_features": (_i64, [_p, _fp, _i64]),
    "come_clip_free": (None, [_p]),
    "come_clip_heading": (_i32, [_p, ctypes.POINTER(ctypes.c_float)]),
    "come_character_load": (_i32, [_char_p, _char_p, _out]),
    "come_character_create": (_i32, [_i32, ctypes.POINTER(_char_p), ctypes.POINTER(_i32), _fp,
                                     _char_p, _out]),
    "come_character_bone_count": (_i32, [_p]),
    "come_character_bone_name": (_i64, [_p, _i32, _char_p, _i64]),
    "come_character_joint_map": (_i64, [_p, _char_p, _i64]),
    "come_character_free": (None, [_p]),
    "come_retarget_params_init": (_i32, [ctypes.POINTER(RetargetParams), _u32]),
    "come_clip_retarget": (_i32, [_p, _p, ctypes.POINTER(RetargetParams), _out]),
    "come_animation_frames": (_i32, [_p]),
    "come_animation_fps": (_f32, [_p]),
    "come_animation_bone_count": (_i32, [_p]),
    "come_animation_copy_rotations": (_i64, [_p, _fp, _i64]),
    "come_animation_copy_root_translation": (_i64, [_p, _fp, _i64]),
    "come_animation_copy_translations": (_i64, [_p, _fp, _i64]),
    "come_animation_free": (None, [_p]),
    "come_clip_export": (_i32, [_p, _p, ctypes.POINTER(RetargetParams), _char_p]),
}

_lock = threading.Lock()
_lib = None


def _candidates(explicit):
    if explicit:
        yield Path(explicit)
        return
    env = os.environ.get("COME_LIBRARY")
    if env:
        yield Path(env)
        return
    here = Path(__file__).resolve().parent
    yield from sorted(here.glob("lib/libcome.so*"))  # a copy shipped inside the package
    found = ctypes.util.find_library("come")  # an installed libcome (cmake --install)
    if found:
        yield Path(found)


def load(path=None):
    """Loads libcome once: `path`, else $COME_LIBRARY, else a copy inside this package, else an
    installed one. Later calls return the library already loaded."""
    global _lib
    with _lock:
        if _lib is not None:
            return _lib
        tried = []
        for candidate in _candidates(path):
            tried.append(str(candidate))
            try:
                lib = ctypes.CDLL(str(candidate))
            except OSError as error:
                tried[-1] += f" ({error})"
                continue
            _declare(lib, candidate)
            _lib = lib
            return lib
        where = ", ".join(tried) if tried else "nowhere (set COME_LIBRARY to libcome.so)"
        raise OSError(f"come: could not load libcome; tried {where}")


def _declare(lib, path):
    version = lib.come_abi_version
    version.restype = ctypes.c_uint32
    if version() != ABI_VERSION:
        raise OSError(f"come: {path} has ABI version {version()}, this binding needs "
                      f"{ABI_VERSION}")
    lib.come_version_string.restype = ctypes.c_char_p
    minor = int(lib.come_version_string().decode().split()[1].split(".")[1])
    if minor < MIN_MINOR:
        raise OSError(f"come: {path} is libcome 1.{minor}; this binding needs 1.{MIN_MINOR} "
                      f"or later")
    for name, (restype, argtypes) in _PROTOTYPES.items():
        function = getattr(lib, name)
        function.restype = restype
        function.argtypes = argtypes
