# Run by scripts/blender_check_glb inside Blender: import GLB, compare its shape keys with two OBJ files.
import sys
import time

import bpy
import numpy

# Debian's blender 3.4 importer still says np.bool, which Debian's numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

glb, source_obj, target_obj = sys.argv[sys.argv.index("--") + 1:]


def obj_vertices(path):
    with open(path) as f:
        return [tuple(map(float, line.split()[1:4])) for line in f if line.startswith("v ")]


def worst(key_block, expected):
    # glTF (x, y, z) is Blender (x, -z, y).
    d = 0.0
    for p, (x, y, z) in zip(key_block.data, expected):
        d = max(d, abs(p.co.x - x), abs(p.co.y + z), abs(p.co.z - y))
    return d


bpy.ops.wm.read_factory_settings(use_empty=True)
t = time.time()
bpy.ops.import_scene.gltf(filepath=glb)
meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
assert len(meshes) == 1, f"{len(meshes)} mesh objects"
mesh = meshes[0].data
keys = mesh.shape_keys.key_blocks
src, tgt = obj_vertices(source_obj), obj_vertices(target_obj)
scale = max(max(abs(c) for c in v) for v in src + tgt)
print(f"blender: imported {glb} in {time.time() - t:.2f} s: {len(mesh.vertices)} vertices, "
      f"{len(mesh.polygons)} faces, shape keys {[k.name for k in keys]}")
ok = len(mesh.vertices) == len(src) == len(tgt)
e0, e1 = worst(keys[0], src), worst(keys[-1], tgt)
print(f"blender: Basis vs meta_source.obj {e0:.3g}, last key vs meta_target.obj {e1:.3g} (coordinates up to {scale:.3g})")
ok = ok and e0 <= 4 * scale * 2**-23 and e1 <= 4 * scale * 2**-23
action = mesh.shape_keys.animation_data.action if mesh.shape_keys.animation_data else None
curves = len(action.fcurves) if action else 0
print(f"blender: action {action.name if action else None} with {curves} curves (want {len(keys) - 1})")
ok = ok and curves == len(keys) - 1
print("blender: " + ("ok" if ok else "FAILED"))
sys.exit(0 if ok else 1)
