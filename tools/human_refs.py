"""Writing dextrack human references (docs/reference-format.md: hand "mano") from Python, shared by
the importers. Atomic: a temporary file, then a rename; --append copies the old file first."""
import os
import sys

import h5py
import numpy as np

PRIMITIVES = {"sphere": (1, 1), "box": (2, 3), "capsule": (3, 2), "cylinder": (4, 2)}


def fail(tool, message):
    print(f"{tool}: {message}", file=sys.stderr)
    sys.exit(2)


def parse_object(tool, spec):
    """'box:0.03,0.03,0.03' -> (category, parts (1 x 11), half height)."""
    name, _, sizes = spec.partition(":")
    if name not in PRIMITIVES:
        fail(tool, f"--object: expected one of {', '.join(PRIMITIVES)}, got '{name}'")
    try:
        values = [float(v) for v in sizes.split(",") if v]
    except ValueError:
        fail(tool, f"--object {name}: sizes must be numbers, got '{sizes}'")
    code, count = PRIMITIVES[name]
    if len(values) != count:
        fail(tool, f"--object {name}: expected {count} size value(s), got {len(values)}")
    parts = np.array([[code, *(values + [0.0] * (3 - count)), 0, 0, 0, 1, 0, 0, 0]], dtype=np.float64)
    half_height = values[2] if name == "box" else values[0] if name == "sphere" else values[1] + (values[0] if name == "capsule" else 0)
    return name, parts, half_height


def write(tool, output, name, keypoints, object_pos, object_quat, category, parts, fps, split, density=500.0,
          append=False, mesh=None):
    """mesh: None, or (vertices V x 3 in metres, faces F x 3) of the object (engines use its hull)."""
    string = lambda s: np.bytes_(s.encode())
    T = keypoints.shape[0]
    if keypoints.shape != (T, 21, 3) or object_pos.shape != (T, 3) or object_quat.shape != (T, 4):
        fail(tool, f"internal: inconsistent shapes {keypoints.shape}, {object_pos.shape}, {object_quat.shape}")
    if not (np.isfinite(keypoints).all() and np.isfinite(object_pos).all() and np.isfinite(object_quat).all()):
        fail(tool, "a keypoint or object pose is not finite")
    norms = np.linalg.norm(object_quat, axis=1)
    if np.any(np.abs(norms - 1) > 1e-3):
        fail(tool, f"object pose frame {int(np.argmax(np.abs(norms - 1) > 1e-3))}: not a unit quaternion")
    temp = f"{output}.tmp.{os.getpid()}"
    try:
        if append and os.path.exists(output):
            with open(output, "rb") as src, open(temp, "wb") as dst:
                dst.write(src.read())
        with h5py.File(temp, "a" if append else "w") as f:
            if "schema" not in f.attrs:
                f.attrs["schema"] = string("dextrack.references")
                f.attrs["version"] = 1.0
                f.attrs["hand"] = string("mano")
            elif f.attrs["hand"].decode() != "mano":
                fail(tool, f"{output}: holds robot references, not human ones")
            object_id = f"{name}_object"
            o = f.require_group("objects").create_group(object_id)
            o.attrs["category"] = string(category)
            o.attrs["density"] = float(density)
            o.attrs["friction"] = 1.0
            o.create_dataset("parts", data=np.asarray(parts, dtype=np.float64).reshape(-1, 11))
            if mesh is not None:
                o.create_dataset("mesh_vertices", data=np.asarray(mesh[0], dtype=np.float64))
                o.create_dataset("mesh_faces", data=np.asarray(mesh[1], dtype=np.int64))
            s = f.require_group("sequences").create_group(name)
            s.attrs["object_id"] = string(object_id)
            s.attrs["motion"] = string("")
            s.attrs["split"] = string(split)
            s.attrs["fps"] = float(fps)
            s.create_dataset("mano_keypoints", data=keypoints)
            s.create_dataset("object_pos", data=object_pos)
            s.create_dataset("object_quat", data=object_quat / norms[:, None])
        os.replace(temp, output)
    except BaseException:
        if os.path.exists(temp):
            os.remove(temp)
        raise
    print(f"wrote {output}: sequence '{name}' ({T} frames, object {category})")


def quat_wxyz(R):
    """(T, 3, 3) rotation matrices -> (T, 4) unit quaternions, w first, w >= 0."""
    q = np.empty((R.shape[0], 4))
    for i, m in enumerate(R):
        w = np.sqrt(max(0.0, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
        x = np.copysign(np.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
        y = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
        z = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
        q[i] = [w, x, y, z]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def resample(times, values, new_times):
    """Linear interpolation along axis 0 of (T, ...) values sampled at `times`."""
    flat = values.reshape(values.shape[0], -1)
    out = np.stack([np.interp(new_times, times, flat[:, i]) for i in range(flat.shape[1])], axis=1)
    return out.reshape((len(new_times),) + values.shape[1:])


def resample_quat(times, quats, new_times):
    """Normalised linear interpolation of (T, 4) quaternions, signs made continuous first."""
    q = quats.copy()
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    out = resample(times, q, new_times)
    return out / np.linalg.norm(out, axis=1, keepdims=True)
