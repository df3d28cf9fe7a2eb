# The exports imported by Blender's own importers, headless (`make test-blender`):
#   blender -b --factory-startup --python tests/blender/import_exports.py -- GLB FPS ID=BVH...
# GLB: a multi-dancer file written at FPS. Each ID=BVH is that dancer's BVH at the same FPS.
# Checks, as a Blender user would see them after following engine/exports/README.md (scene frame
# rate = FPS before importing; the BVH's keys moved one frame earlier after importing, since
# Blender's BVH importer starts at frame 1 at the earliest):
#   - one armature per dancer, 51 bones each, each with an active action (the first animation);
#   - every key of every action on a whole frame;
#   - each BVH's joints where the GLB's same dancer has them, frame by frame (both importers
#     convert +Y up to +Z up the same way).
# Exit status 0 when all hold, 1 otherwise (the reasons on stdout).
import sys

# Debian 12's Blender 3.4 with NumPy 1.24: the glTF add-on still uses numpy.bool.
import numpy

if not hasattr(numpy, "bool"):
    numpy.bool = bool

import builtins

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
glb, fps = args[0], int(args[1])
bvhs = dict(a.split("=", 1) for a in args[2:])
failures = []


def fail(why):
    failures.append(why)
    print("FAIL:", why)


bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = fps
scene.render.fps_base = 1.0

bpy.ops.import_scene.gltf(filepath=glb)
armatures = [o for o in scene.objects if o.type == "ARMATURE"]
print("armatures:", [(a.name, len(a.data.bones)) for a in armatures])
if len(armatures) != len(bvhs):
    fail(f"{len(armatures)} armatures for {len(bvhs)} dancers")
by_dancer = {}
for arm in armatures:
    if len(arm.data.bones) != 51:
        fail(f"{arm.name}: {len(arm.data.bones)} bones")
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        fail(f"{arm.name}: no active action")
        continue
    off = sum(1 for c in action.fcurves for k in c.keyframe_points
              if abs(k.co.x - round(k.co.x)) > 1e-3)
    if off:
        fail(f"{arm.name}: {off} keys between frames")
    hips = next(b.name for b in arm.data.bones if b.parent is None)
    dancer = hips[: -len("_hips")] if hips.endswith("_hips") else hips
    by_dancer[dancer] = arm
    print(f"{arm.name}: action {action.name}, frames {action.frame_range[:]}, dancer {dancer}")


def heads(arm):
    out = {}
    for pb in arm.pose.bones:
        name = pb.name.rsplit("_", 1)[-1]
        out[name] = arm.matrix_world @ pb.head
    return out


# Debian's BVH importer opens the file with mode 'rU', which Python 3.11 no longer has.
import io_anim_bvh.import_bvh as import_bvh

import_bvh.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)

worst = 0.0
for dancer, path in bvhs.items():
    before = set(scene.objects)
    bpy.ops.import_anim.bvh(filepath=path, frame_start=0, use_fps_scale=False, global_scale=1.0)
    bvh_arm = next(o for o in scene.objects if o not in before and o.type == "ARMATURE")
    bvh_action = bvh_arm.animation_data.action
    first = min(k.co.x for c in bvh_action.fcurves for k in c.keyframe_points)
    if first != 1.0:
        fail(f"the BVH of {dancer} starts at frame {first}, not 1")
    for c in bvh_action.fcurves:  # the README's step: one frame earlier, BVH frame 0 on frame 0
        for k in c.keyframe_points:
            k.co.x -= 1.0
            k.handle_left.x -= 1.0
            k.handle_right.x -= 1.0
    glb_arm = by_dancer.get(dancer)
    if glb_arm is None:
        fail(f"no GLB armature for dancer {dancer}")
        continue
    last = int(bvh_arm.animation_data.action.frame_range[1])
    for frame in range(0, last + 1, 7):
        scene.frame_set(frame)
        a, b = heads(glb_arm), heads(bvh_arm)
        for name, p in a.items():
            if name not in b:
                fail(f"BVH of {dancer} has no {name}")
                continue
            d = (p - b[name]).length
            worst = max(worst, d)
            if d > 1e-3:
                fail(f"dancer {dancer} {name} frame {frame}: GLB {tuple(p)} BVH {tuple(b[name])}")
                break
print(f"worst joint distance GLB vs BVH in Blender: {worst * 1000:.3f} mm")
print("blender exports check:", "FAILED" if failures else "ok")
sys.stdout.flush()
sys.exit(1 if failures else 0)
