"""The Python binding against the real libcome and the shipped model: the ABI's behaviour as a
Python user meets it (information, reproducible generation, jobs, cancel, trajectories, HumanML3D
features, characters, retargeting, export, errors)."""

import json
import math
import os
import re
import statistics
import threading
from pathlib import Path

import pytest

import rig
from conftest import REPOSITORY, read_npy_float32, shared_file

PROMPT = "A person walks forward and waves the right hand."


def quick(model, prompt=PROMPT, **options):
    options = {"seconds": 2.0, "steps": 3, "seed": 1, **options}
    return model.generate(prompt, **options)


def test_versions_agree_with_the_header(come):
    header = (REPOSITORY / "plugin" / "include" / "come" / "come.h").read_text()
    numbers = {name: re.search(rf"#define COME_{name} (\d+)", header).group(1)
               for name in ("ABI_VERSION", "VERSION_MINOR", "VERSION_PATCH")}
    expected = f"come {numbers['ABI_VERSION']}.{numbers['VERSION_MINOR']}.{numbers['VERSION_PATCH']}"
    assert come.version() == expected
    assert come.__version__ == expected.split()[1]
    pyproject = (REPOSITORY / "integrations" / "python" / "pyproject.toml").read_text()
    assert f'version = "{come.__version__}"' in pyproject


def test_the_installed_package_is_tested(come):
    if os.environ.get("COME_EXPECT_INSTALLED") != "1":
        pytest.skip("not run through the installed package (COME_EXPECT_INSTALLED unset)")
    source = REPOSITORY / "integrations" / "python" / "src"
    assert source not in Path(come.__file__).resolve().parents, come.__file__
    installed = Path(come.__file__).resolve().parent
    for module in (source / "come").glob("*.py"):
        assert (installed / module.name).read_bytes() == module.read_bytes(), module.name


def test_model_information_is_the_model_json(model, model_dir):
    info = json.loads((model_dir / "model.json").read_text())
    assert model.name == info["name"]
    assert model.example_prompts() == info["example_prompts"]
    assert model.fps == 20.0
    assert model.min_seconds == pytest.approx(2.0)
    assert model.max_seconds == pytest.approx(9.8)
    assert model.has_controlnet
    names = model.joint_names()
    assert len(names) == 22 and names[0] == "pelvis" and names[-1] == "r_wrist"
    parents = model.joint_parents()
    assert parents[0] == -1 and all(0 <= p < j for j, p in enumerate(parents) if j)


def test_the_device_and_precision_are_chosen_at_load(come, model_dir):
    gpus = come.cuda_device_count()
    assert gpus >= 0
    cpu = come.Model(model_dir, device="cpu", precision="bfloat16")
    assert (cpu.device, cpu.precision) == ("cpu", "bfloat16")
    clip = cpu.generate("A person walks forward.", seconds=2, steps=4, seed=3)[0]
    assert clip.frames >= 40
    with pytest.raises(come.Unsupported, match=f"cuda:{gpus}"):
        come.Model(model_dir, device=f"cuda:{gpus}")
    with pytest.raises(come.InvalidArgument, match="params.device"):
        come.Model(model_dir, device="gpu")
    with pytest.raises(come.Unsupported, match="float16"):
        come.Model(model_dir, device="cpu", precision="float16")


def test_nearest_captions_name_what_the_prompt_asks(model):
    captions, familiar = model.nearest_captions("A person kicks with the right leg.", count=3)
    assert len(captions) == 3 and familiar
    assert all("kick" in text.lower() for text, _ in captions)
    similarities = [s for _, s in captions]
    assert similarities == sorted(similarities, reverse=True) and similarities[0] <= 1.0 + 1e-6


def test_the_distilled_student_is_the_model_json_and_samples_in_two_steps(model, model_dir):
    info = json.loads((model_dir / "model.json").read_text())
    if "student" not in info:
        assert model.student is None
        with pytest.raises(Exception, match="student"):
            quick(model, sampler="lcm", steps=2)
        return
    spec = info["student"]
    assert model.student == {"default_steps": spec["default_steps"],
                             "max_steps": 1000 // spec["consistency_interval"],
                             "guidance_range": tuple(spec["guidance_range"])}
    (fast,) = quick(model, sampler="lcm", steps=2)
    assert fast.frames == 40
    assert quick(model, sampler="lcm", steps=2)[0].features() == fast.features()
    assert fast.features() != quick(model, sampler="ddim", steps=2)[0].features()
    with pytest.raises(ValueError, match="steps"):
        quick(model, sampler="lcm", steps=model.student["max_steps"] + 1)


def test_generation_is_reproducible_and_jobs_give_the_same_clips(model):
    first = quick(model)[0]
    assert first.frames == 40 and first.fps == 20.0
    assert quick(model)[0].features() == first.features()
    assert quick(model, seed=2)[0].features() != first.features()
    job = model.start(PROMPT, seconds=2.0, steps=3, seed=1)
    assert job.wait(timeout=120) is True and job.progress == 1.0
    (clip,) = job.clips()
    assert clip.features() == first.features()
    job.close()


def test_a_batch_gives_prompts_times_samples_clips(model):
    clips = quick(model, prompt=["A person runs forward.", "A person bows."],
                  samples_per_prompt=2)
    assert len(clips) == 4 and all(c.frames == 40 for c in clips)
    features = [c.features() for c in clips]
    assert features[0] != features[1] and features[0] != features[2]


def test_progress_reports_every_step_and_can_cancel(come, model):
    steps = []
    quick(model, steps=4, progress=lambda step, total: steps.append((step, total)))
    assert steps == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]
    with pytest.raises(come.Cancelled):
        quick(model, steps=4, progress=lambda step, total: step < 2)


def test_a_running_job_cancels_from_another_thread(come, model):
    job = model.start(PROMPT, seconds=9.8, steps=400, seed=5)
    started = threading.Event()
    while job.progress <= 0.0 and not job.wait(timeout=0.01):
        pass
    started.set()
    threading.Thread(target=job.cancel).start()
    with pytest.raises(come.Cancelled):
        job.wait(timeout=120)
    job.close()
    with pytest.raises(ValueError, match="closed"):
        job.progress


def test_an_exact_trajectory_is_met(model):
    frames = 60
    path = [(0.4 * math.sin(math.pi * f / frames), 0.0, 1.5 * f / frames) for f in range(frames)]
    (clip,) = quick(model, seconds=3.0, steps=5, trajectory=path)
    pelvis = [frame[0] for frame in clip.joints()]
    worst = max(math.hypot(p[0] - q[0], p[2] - q[2]) for p, q in zip(pelvis, path))
    assert worst < 1e-3, f"the pelvis leaves the exact path by {worst:.4f} m"


def test_a_walk_starts_along_its_path_and_a_fixed_heading_turns_the_joints(come, model):
    walk = "A person walks forward in a normal way."
    diagonal = [(0.03 * f, 0.93, 0.03 * f) for f in range(60)]
    (along,) = model.generate(walk, seconds=3.0, steps=5, seed=2, trajectory=diagonal)
    assert abs(along.heading - math.pi / 4) < 0.35  # a walk faces where the path leaves
    pelvis = [frame[0] for frame in along.joints()]
    assert max(math.hypot(p[0] - q[0], p[2] - q[2]) for p, q in zip(pelvis, diagonal)) < 1e-3
    (facing,) = model.generate(walk, seconds=3.0, steps=5, seed=2, heading=0.0)
    (turned,) = model.generate(walk, seconds=3.0, steps=5, seed=2, heading=math.pi / 2)
    assert facing.heading == 0.0 and abs(turned.heading - math.pi / 2) < 1e-6
    assert turned.features() == facing.features()  # no path: only the joints turn
    for a, b in zip(facing.joints()[20], turned.joints()[20]):
        assert abs(b[0] - a[2]) < 1e-5 and abs(b[2] + a[0]) < 1e-5  # +Z goes to +X
    with pytest.raises(come.InvalidArgument, match="heading"):
        model.generate(walk, seconds=3.0, heading=10.0)


def test_features_give_humanml3d_joints(come, shared_dir):
    features = shared_file(shared_dir, "data/humanml3d-reference/new_joint_vecs/012314.npy")
    joints = shared_file(shared_dir, "data/humanml3d-reference/new_joints/012314.npy")
    shape, reference = read_npy_float32(joints)
    with come.Clip.load_features(str(features)) as clip:
        assert (clip.frames, 22, 3) == shape
        ours = [v for frame in clip.joints() for joint in frame for v in joint]
    assert max(abs(a - b) for a, b in zip(ours, reference)) < 1e-4


def test_an_exported_file_loads_back_as_its_clip(come, model, tmp_path):
    (clip,) = quick(model, seconds=4.0, steps=5, seed=3)
    names, parents, rest = rig.engine_skeleton(model.joint_parents())
    original = clip.joints()
    with come.Character.create(names, parents, rest) as character:
        for name in ("take.bvh", "take.glb"):
            path = tmp_path / name
            clip.export(str(path), character=None if name.endswith(".glb") else character,
                        fps=30)
            with come.Clip.load(str(path)) as back:
                # HumanML3D processing keeps all but the last frame (velocities).
                assert abs(back.frames - (clip.frames - 1)) <= 1, name
                joints = back.joints()
                cosines = [rig.cosine(rig.sub(joints[f][j], joints[f][p]),
                                      rig.sub(original[f][j], original[f][p]))
                           for f in range(0, back.frames, 5)
                           for j, p in enumerate(model.joint_parents())
                           if p >= 0 and j not in (1, 2, 13, 14, 12, 10, 11)]
                assert statistics.mean(cosines) > 0.97, (name, statistics.mean(cosines))
    with pytest.raises(come.FileError, match="missing.bvh"):
        come.Clip.load(str(tmp_path / "missing.bvh"))
    (tmp_path / "broken.bvh").write_text("HIERARCHY\nROOT a\n")
    with pytest.raises(come.InvalidArgument, match="broken.bvh"):
        come.Clip.load(str(tmp_path / "broken.bvh"))


def test_the_automatic_map_is_shown_edited_and_given_back(come, model, tmp_path):
    names, parents, rest = rig.engine_skeleton(model.joint_parents())
    with come.Character.create(names, parents, rest) as character:
        assert character.bone_names() == names
        proposed = character.joint_map()
    # Bones named so no rule knows them are mapped by the skeleton's shape, joint for bone.
    assert proposed == dict(zip(model.joint_names(), names))
    edited = dict(proposed, spine2=None, neck=None)  # optional joints left out
    map_file = tmp_path / "map.json"
    map_file.write_text(json.dumps(edited))
    with come.Character.create(names, parents, rest, joint_map=str(map_file)) as character:
        assert character.joint_map() == edited
    map_file.write_text(json.dumps(dict(proposed, head="NoSuchBone")))
    with pytest.raises(come.FileError, match="NoSuchBone"):
        come.Character.create(names, parents, rest, joint_map=str(map_file))


def test_a_character_file_maps_by_its_names(come):
    with come.Character.load(str(REPOSITORY / "assets" / "characters" / "mannequin.glb")) as c:
        assert c.bone_count == 22
        assert c.joint_map()["l_wrist"] == "L_Wrist"


def test_retargeted_bones_point_where_the_clip_joints_do(come, model):
    names, parents, rest = rig.engine_skeleton(model.joint_parents())
    (clip,) = quick(model, seconds=4.0, steps=5, seed=3)
    with come.Character.create(names, parents, rest) as character:
        animation = clip.retarget(character, fps=20)
    assert (animation.frames, animation.bone_count, animation.fps) == (clip.frames, 22, 20.0)
    joints, rotations = clip.joints(), animation.rotations()
    roots = animation.root_translation()
    cosines = []
    for f in range(animation.frames):
        bones = rig.global_positions(parents, rest, rotations[f], roots[f])
        for j, p in enumerate(parents):
            if p >= 0:
                cosines.append(rig.cosine(rig.sub(bones[j], bones[p]),
                                          rig.sub(joints[f][j], joints[f][p])))
    assert statistics.mean(cosines) > 0.98
    assert sorted(cosines)[len(cosines) // 20] > 0.9  # 95% of bones within about 25 degrees
    travelled = math.dist(joints[-1][0], joints[0][0])
    moved = math.dist(roots[-1], roots[0])
    assert travelled > 0.5 and abs(moved - travelled) < 0.15 * travelled


def test_in_place_moves_the_ground_motion_to_the_root_track(come, model):
    (clip,) = quick(model, seconds=4.0, steps=5, seed=3)
    names, parents, rest = rig.engine_skeleton(model.joint_parents())
    with come.Character.create(names, parents, rest) as character:
        moving = clip.retarget(character, fps=20)
        still = clip.retarget(character, fps=20, in_place=True)
    moving_root = [frame[0] for frame in moving.translations()]
    assert moving_root == moving.root_translation()  # the root bone's own translation
    # Other bones keep their rest offsets.
    assert all(math.dist(frame[5], rest[5][0]) < 1e-5 for frame in moving.translations())
    still_root = [frame[0] for frame in still.translations()]
    track = still.root_translation()
    for bone, moved, ground in zip(still_root, moving_root, track):
        assert math.dist((bone[0] + ground[0], bone[1], bone[2] + ground[2]), moved) < 1e-4
        assert ground[1] == 0.0
    assert math.hypot(track[-1][0] - track[0][0], track[-1][2] - track[0][2]) > 0.5


def test_export_writes_complete_files_or_none(come, model, tmp_path):
    (clip,) = quick(model)
    glb, bvh = tmp_path / "clip.glb", tmp_path / "clip.bvh"
    clip.export(str(glb))
    clip.export(str(bvh), fps=20)
    data = glb.read_bytes()
    assert data[:4] == b"glTF" and int.from_bytes(data[8:12], "little") == len(data)
    text = bvh.read_text()
    assert text.startswith("HIERARCHY") and "Frames: 40" in text
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder")
    with pytest.raises(come.FileError, match="a-file"):
        clip.export(str(blocked / "clip.glb"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file", "clip.bvh", "clip.glb"]


def test_bad_inputs_are_refused_naming_the_field(come, model, tmp_path):
    with pytest.raises(come.InvalidArgument, match="seconds"):
        quick(model, seconds=100.0)
    with pytest.raises(come.InvalidArgument, match="cfg"):
        quick(model, cfg_scale=float("nan"))
    with pytest.raises(ValueError, match="sampler"):
        quick(model, sampler="euler")
    with pytest.raises(ValueError, match=r"trajectory\[1\]"):
        quick(model, trajectory=[(0, 0, 0), (0, float("inf"), 0)])
    with pytest.raises(ValueError, match="trajectory_mask"):
        quick(model, trajectory=[(0, 0, 0)] * 3, trajectory_mask=[1])
    with pytest.raises(TypeError, match="cfg"):
        model.generate(PROMPT, cfg=2.0)
    with pytest.raises(come.ComeError, match="no-such-model"):
        come.Model(str(tmp_path / "no-such-model"))
    with pytest.raises(ValueError, match="fps"):
        quick(model)[0].export(str(tmp_path / "a.bvh"), fps=24)


def test_the_log_reaches_python(come, model_dir):
    messages = []
    come.set_log_callback(lambda level, text: messages.append((level, text)), come.LOG_INFO)
    try:
        with come.Model(str(model_dir)):
            pass
    finally:
        come.set_log_callback(None)
    assert any(level == come.LOG_INFO and "load" in text.lower() for level, text in messages), \
        messages


def test_compositions_keep_their_frames_and_follow_the_timeline(come, model):
    walk, raise_hand = "A person walks forward.", "A person raises the right hand above the head."
    timeline = model.compose([(walk, 0, 5), (raise_hand, 5, 8, 3.0), (walk, 8, 11)], seed=2)
    clip = timeline.clips()[0]
    assert clip.frames == 220 and clip.transitions == [100, 160]
    extended = model.extend(clip, raise_hand, 2.0, seed=3).clips()[0]
    assert extended.frames == 260
    assert extended.features()[:220] == clip.features()  # kept bit for bit
    redone = model.redo_span(extended, 1.0, 2.0, raise_hand).clips()[0]
    assert redone.features()[:20] == extended.features()[:20]
    assert redone.features()[40:] == extended.features()[40:]
    assert redone.features()[20:40] != extended.features()[20:40]
    between = model.inbetween(clip, redone, walk, 1.5).clips()[0]
    assert between.frames == 220 + 30 + 260
    # The path's last keyframe is met over the whole timeline.
    path = [(0.0, 0.0, 0.0)] * 220
    mask = [come.TRAJECTORY_FREE] * 220
    path[219], mask[219] = (2.0, 0.9, 6.0), come.TRAJECTORY_EXACT
    on_path = model.compose([(walk, 0, 11)], trajectory=path, trajectory_mask=mask).clips()[0]
    pelvis = on_path.joints()[219][0]
    assert abs(pelvis[0] - 2.0) < 1e-3 and abs(pelvis[2] - 6.0) < 1e-3
    with pytest.raises(come.InvalidArgument, match="segment 1: starts at frame 120"):
        model.compose([(walk, 0, 5), (walk, 6, 8)])
    with pytest.raises(come.InvalidArgument, match="come_timeline_start only"):
        model.extend(clip, walk, 1.0, trajectory=path)


def test_targets_and_keyframe_poses_are_reached(come, model):
    walk = "A person walks forward in a normal way."
    (free,) = model.generate(walk, seconds=3.0, seed=4, pin_feet=False)
    wrist = free.joints()[30][21]
    goal = (wrist[0] - 0.2, wrist[1] + 0.4, wrist[2])
    (reached,) = model.generate(walk, seconds=3.0, seed=4, pin_feet=False,
                                targets=[come.Target(30, "r_wrist", goal)])
    assert math.dist(reached.joints()[30][21], goal) < 0.08
    (off,) = model.generate(walk, seconds=3.0, seed=4, pin_feet=False, guidance=0.0,
                            targets=[come.Target(30, "r_wrist", goal)])
    assert off.features() == free.features()  # guidance off: the targets are not followed
    pose = free.pose_targets(10, 40)
    assert len(pose) == 22 and pose[0].space == "body" and pose[21].frame == 40
    assert pose[0].position[0] == 0.0 and 0.5 < pose[0].position[1] < 1.2  # the pelvis height
    with pytest.raises(come.InvalidArgument, match="target 0: frame 60 is outside"):
        model.generate(walk, seconds=3.0, targets=[come.Target(60, "l_foot", (0, 0, 0))])
    with pytest.raises(come.InvalidArgument, match="clip_frame"):
        free.pose_targets(500, 10)
    with pytest.raises(ValueError, match="joint 'r_hand'"):
        come.Target(1, "r_hand", (0, 0, 0))
