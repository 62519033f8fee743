"""Models and generation: load a model directory, start jobs, or generate synchronously."""

import ctypes
import math
import os

from . import _library as L
from ._handle import Handle
from .clip import Clip
from .errors import Cancelled, check, copied_string, error_for
from .targets import to_structs


def _progress_callback(progress):
    """A C progress function calling progress(step, steps); a False return cancels."""
    if progress is None:
        return L.PROGRESS_FN()

    def call(step, steps, _user_data):
        try:
            return 0 if progress(step, steps) is False else 1
        except Exception:  # an exception cannot cross the C boundary: cancel instead
            return 0

    return L.PROGRESS_FN(call)


def _fill_sampling(p, cfg_scale, steps, sampler, seed):
    """The sampling fields both parameter structs share, checked."""
    if sampler not in L.SAMPLERS:
        raise ValueError(f"sampler {sampler!r} is not one of {', '.join(L.SAMPLERS)}")
    p.cfg_scale = float(cfg_scale)
    p.steps = int(steps)
    p.sampler = L.SAMPLERS[sampler]
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed {seed} is not in 0 .. 2^64 - 1")
    p.seed = int(seed)


def _fill_trajectory(holder, p, trajectory, mask):
    """p's trajectory fields over arrays that `holder` keeps alive."""
    frames = len(trajectory)
    if frames == 0:
        return
    xyz = (ctypes.c_float * (3 * frames))()
    for i, point in enumerate(trajectory):
        values = [float(v) for v in point]
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"trajectory[{i}] must be three finite numbers (x, y, z)")
        xyz[3 * i:3 * i + 3] = values
    if mask is None:
        mask = [L.TRAJECTORY_EXACT] * frames
    if len(mask) != frames:
        raise ValueError(f"trajectory_mask has {len(mask)} entries, trajectory {frames}")
    holder._xyz = xyz
    holder._mask = (ctypes.c_uint8 * frames)(*[int(m) & 0xFF for m in mask])
    p.trajectory_xyz = holder._xyz
    p.trajectory_mask = holder._mask
    p.trajectory_frames = frames


def _fill_constraints(holder, p, targets, guidance, pin_feet):
    """p's targets (over an array `holder` keeps alive), guidance and pin_feet fields."""
    if targets:
        holder._targets = to_structs(list(targets))
        p.targets = ctypes.cast(holder._targets, ctypes.c_void_p)
        p.target_count = len(holder._targets)
    p.guidance = float(guidance)
    p.pin_feet = 1 if pin_feet else 0


class _Request:
    """come_generate_params filled from keyword arguments, with the memory it points to."""

    def __init__(self, lib, prompt, seconds=6.0, cfg_scale=2.5, steps=10, sampler="dpmpp-ode",
                 seed=0, trajectory=None, trajectory_mask=None, control_scale=1.0,
                 samples_per_prompt=1, progress=None, targets=None, guidance=1.0,
                 pin_feet=True, heading=None):
        p = L.GenerateParams()
        check(lib.come_generate_params_init(ctypes.byref(p), ctypes.sizeof(p)),
              "come_generate_params_init")
        if isinstance(prompt, str):
            self._prompt = prompt.encode("utf-8")
            p.prompt = self._prompt
        else:
            prompts = [str(text).encode("utf-8") for text in prompt]
            if not prompts:
                raise ValueError("prompt: an empty list of prompts")
            self._prompts = (ctypes.c_char_p * len(prompts))(*prompts)
            p.prompts = self._prompts
            p.prompt_count = len(prompts)
        p.seconds = float(seconds)
        _fill_sampling(p, cfg_scale, steps, sampler, seed)
        p.control_scale = float(control_scale)
        p.samples_per_prompt = int(samples_per_prompt)
        if trajectory is not None:
            _fill_trajectory(self, p, trajectory, trajectory_mask)
        _fill_constraints(self, p, targets, guidance, pin_feet)
        if heading is None:
            p.heading_mode = L.HEADING_AUTO
        else:
            p.heading_mode = L.HEADING_FIXED
            p.heading = float(heading)
        self._progress = _progress_callback(progress)
        p.progress = self._progress
        self.params = p


class _Composition:
    """come_compose_params filled from keyword arguments, with the memory it points to."""

    def __init__(self, lib, prompt="", seconds=3.0, segments=None, cfg_scale=2.5, steps=10,
                 sampler="dpmpp-ode", seed=0, trajectory=None, trajectory_mask=None,
                 progress=None, targets=None, guidance=1.0, pin_feet=True):
        p = L.ComposeParams()
        check(lib.come_compose_params_init(ctypes.byref(p), ctypes.sizeof(p)),
              "come_compose_params_init")
        self._prompt = str(prompt).encode("utf-8")
        p.prompt = self._prompt
        p.seconds = float(seconds)
        _fill_sampling(p, cfg_scale, steps, sampler, seed)
        if segments is not None:
            self._texts, array = [], (L.TimelineSegment * len(segments))()
            for i, segment in enumerate(segments):
                if len(segment) not in (3, 4):
                    raise ValueError(f"segments[{i}] must be (prompt, start, end[, cfg_scale])")
                self._texts.append(str(segment[0]).encode("utf-8"))
                array[i].prompt = self._texts[-1]
                array[i].start_seconds = float(segment[1])
                array[i].end_seconds = float(segment[2])
                array[i].cfg_scale = float(segment[3]) if len(segment) == 4 else -1.0
            self._segments = array
            p.segments = array
            p.segment_count = len(segments)
        if trajectory is not None:
            _fill_trajectory(self, p, trajectory, trajectory_mask)
        _fill_constraints(self, p, targets, guidance, pin_feet)  # timelines only (1.7)
        self._progress = _progress_callback(progress)
        p.progress = self._progress
        self.params = p


class Job(Handle):
    """One generation running on libcome's worker thread. Poll `progress`, `cancel()` from any
    thread, `wait()`, then take the clips."""

    _free_name = "come_job_free"

    def __init__(self, pointer, lib, model, request):
        super().__init__(pointer, lib)
        self._model = model  # the model and the request's memory outlive the job
        self._request = request

    @property
    def progress(self):
        """0 .. 1."""
        return float(self._lib.come_job_progress(self._h))

    def cancel(self):
        self._lib.come_job_cancel(self._h)

    def wait(self, timeout=None):
        """True when the job has finished; False when `timeout` seconds passed first. A failed
        or cancelled job raises (Cancelled, InvalidArgument, ...)."""
        milliseconds = -1 if timeout is None else max(0, int(timeout * 1000))
        status = self._lib.come_job_wait(self._h, milliseconds)
        if status == L.PENDING:
            return False
        check(status, "job")
        return True

    def clips(self):
        """The finished job's clips (prompts x samples, prompt-major); each can be taken once."""
        self.wait()
        count = check(self._lib.come_job_clip_count(self._h), "come_job_clip_count")
        taken = []
        for i in range(count):
            out = ctypes.c_void_p()
            check(self._lib.come_job_take_clip_at(self._h, i, ctypes.byref(out)),
                  f"come_job_take_clip_at({i})")
            taken.append(Clip(out.value, self._lib))
        return taken


class Model(Handle):
    """A model directory (model.json and its weights), loaded once and shared by jobs."""

    _free_name = "come_model_free"

    def __init__(self, model_dir, device="auto", progress=None, precision=None, threads=0):
        """Loads `model_dir` on `device` ("auto": the first GPU when libcome has CUDA, else
        "cpu"; "cuda", "cuda:N") with the diffusion networks in `precision` (None: "float32";
        "float16" on CUDA, "bfloat16"); threads > 0 sets the CPU threads as set_num_threads
        does. progress(done, total) may return False to abort the load (Cancelled). A device
        this build or machine lacks raises Unsupported."""
        lib = L.load()
        params = L.ModelLoadParams()
        check(lib.come_model_load_params_init(ctypes.byref(params), ctypes.sizeof(params)),
              "come_model_load_params_init")
        params.device = device.encode("utf-8") if device else None
        params.precision = precision.encode("utf-8") if precision else None
        params.threads = int(threads)

        def call(done, total, _user_data):
            try:
                return 0 if progress(done, total) is False else 1
            except Exception:
                return 0

        callback = L.LOAD_PROGRESS_FN(call) if progress else L.LOAD_PROGRESS_FN()
        params.progress = callback
        out = ctypes.c_void_p()
        check(lib.come_model_load_with_params(os.fsencode(model_dir), ctypes.byref(params),
                                              ctypes.byref(out)), f"model_load({model_dir})")
        super().__init__(out.value, lib)

    def _text(self, function, *args):
        return copied_string(lambda d, c: function(self._h, *args, d, c), function.__name__)

    @property
    def device(self):
        """Where the model runs: "cpu", "cuda:0", ..."""
        return self._text(self._lib.come_model_device)

    @property
    def precision(self):
        """The diffusion networks' precision: "float32", "float16" or "bfloat16"."""
        return self._text(self._lib.come_model_precision)

    @property
    def name(self):
        return self._text(self._lib.come_model_name)

    @property
    def description(self):
        return self._text(self._lib.come_model_description)

    @property
    def has_controlnet(self):
        return check(self._lib.come_model_has_controlnet(self._h), "has_controlnet") == 1

    @property
    def student(self):
        """The distilled student (sampler "lcm") as a dict of default_steps, max_steps and
        guidance_range, or None when the model has none."""
        steps, most = ctypes.c_int32(), ctypes.c_int32()
        low, high = ctypes.c_float(), ctypes.c_float()
        has = check(self._lib.come_model_student(self._h, ctypes.byref(steps), ctypes.byref(most),
                                                 ctypes.byref(low), ctypes.byref(high)),
                    "student")
        if has != 1:
            return None
        return {"default_steps": steps.value, "max_steps": most.value,
                "guidance_range": (low.value, high.value)}

    @property
    def min_seconds(self):
        return float(self._lib.come_model_min_seconds(self._h))

    @property
    def max_seconds(self):
        return float(self._lib.come_model_max_seconds(self._h))

    @property
    def fps(self):
        return float(self._lib.come_model_fps(self._h))

    @property
    def max_clips_per_job(self):
        return check(self._lib.come_model_max_clips_per_job(self._h), "max_clips_per_job")

    def joint_names(self):
        count = check(self._lib.come_model_joint_count(self._h), "joint_count")
        return [self._text(self._lib.come_model_joint_name, i) for i in range(count)]

    def joint_parents(self):
        count = check(self._lib.come_model_joint_count(self._h), "joint_count")
        parents = (ctypes.c_int32 * count)()
        check(self._lib.come_model_copy_joint_parents(self._h, parents, count), "joint_parents")
        return list(parents)

    def example_prompts(self):
        count = check(self._lib.come_model_example_prompt_count(self._h), "example_prompt_count")
        return [self._text(self._lib.come_model_example_prompt, i) for i in range(count)]

    def nearest_captions(self, prompt, count=3):
        """([(caption, cosine similarity)], familiar): the training captions nearest to prompt,
        and whether the model counts the prompt as like its training data."""
        encoded = prompt.encode("utf-8")
        similarities = (ctypes.c_float * max(count, 1))()
        familiar = ctypes.c_int32()
        needed = check(self._lib.come_model_nearest_captions(
            self._h, encoded, count, None, 0, None, None), "nearest_captions")
        buffer = ctypes.create_string_buffer(max(int(needed), 1))
        check(self._lib.come_model_nearest_captions(self._h, encoded, count, buffer, needed,
                                                    similarities, ctypes.byref(familiar)),
              "nearest_captions")
        captions = [c for c in buffer.value.decode("utf-8").split("\n") if c]
        return list(zip(captions, similarities[:len(captions)])), familiar.value == 1

    def start(self, prompt, seconds=6.0, cfg_scale=2.5, steps=10, sampler="dpmpp-ode", seed=0,
              trajectory=None, trajectory_mask=None, control_scale=1.0, samples_per_prompt=1,
              progress=None, targets=None, guidance=1.0, pin_feet=True, heading=None):
        """Starts a job. prompt: a string, or a list (a batch). trajectory: per frame at 20 fps,
        the pelvis (x, y, z) in metres (Y up, frame 0 at the origin); trajectory_mask: per frame
        TRAJECTORY_FREE / EXACT / GUIDE (default all EXACT). targets: come.Target list (wrists,
        feet, waypoints, Clip.pose_targets). guidance: 0 .. 2 (0: off) towards the trajectory
        and the targets; pin_feet: planted feet held in place. heading: None starts the clip
        along the trajectory (as the prompt moves: a backwards walk with its back to it), or
        radians about +Y (0 faces +Z); Clip.heading says which. progress(step, steps) is called
        on the worker thread; returning False cancels."""
        request = _Request(self._lib, prompt, seconds, cfg_scale, steps, sampler, seed,
                           trajectory, trajectory_mask, control_scale, samples_per_prompt,
                           progress, targets, guidance, pin_feet, heading)
        out = ctypes.c_void_p()
        check(self._lib.come_job_start(self._h, ctypes.byref(request.params), ctypes.byref(out)),
              "job_start")
        return Job(out.value, self._lib, self, request)

    def compose(self, segments, **options):
        """Starts a job of one clip made from prompts over time: segments is a list of
        (prompt, start, end[, cfg_scale]) in seconds, each starting where the previous ends (the
        first at 0), at least 1 s long, up to 60 s in all. Options: cfg_scale, steps, sampler,
        seed, trajectory and trajectory_mask over the whole clip (guided towards, then met by
        the root path fit), targets, guidance and pin_feet as for generate, progress."""
        request = _Composition(self._lib, segments=segments, **options)
        return self._composition("come_timeline_start", request)

    def extend(self, clip, prompt, seconds, **options):
        """Starts a job: `clip` (kept bit for bit) followed by `seconds` of `prompt`."""
        request = _Composition(self._lib, prompt=prompt, seconds=seconds, **options)
        return self._composition("come_extend_start", request, clip._h)

    def inbetween(self, first, second, prompt, seconds, **options):
        """Starts a job: `first`, `seconds` of `prompt`, then `second` (both kept)."""
        request = _Composition(self._lib, prompt=prompt, seconds=seconds, **options)
        return self._composition("come_inbetween_start", request, first._h, second._h)

    def redo_span(self, clip, start, end, prompt, **options):
        """Starts a job: `clip` with seconds [start, end) made anew from `prompt`."""
        request = _Composition(self._lib, prompt=prompt, **options)
        out = ctypes.c_void_p()
        check(self._lib.come_redo_span_start(self._h, clip._h, float(start), float(end),
                                             ctypes.byref(request.params), ctypes.byref(out)),
              "come_redo_span_start")
        return Job(out.value, self._lib, self, request)

    def _composition(self, function, request, *clips):
        out = ctypes.c_void_p()
        check(getattr(self._lib, function)(self._h, *clips, ctypes.byref(request.params),
                                           ctypes.byref(out)), function)
        return Job(out.value, self._lib, self, request)

    def generate(self, prompt, **options):
        """The clips of start(prompt, **options), generated on the calling thread (the same
        clips bit for bit); progress is called on this thread."""
        request = _Request(self._lib, prompt, **options)  # TypeError naming an unknown option
        capacity = self.max_clips_per_job
        clips = (ctypes.c_void_p * capacity)()
        count = ctypes.c_int32()
        status = self._lib.come_generate(self._h, ctypes.byref(request.params), clips, capacity,
                                         ctypes.byref(count))
        if status < 0:
            raise error_for(status, "generate")
        return [Clip(clips[i], self._lib) for i in range(count.value)]


__all__ = ["Model", "Job", "Cancelled"]
