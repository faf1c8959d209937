#!/usr/bin/python3
"""Imports hand keypoint arrays (a video hand tracker's output, or any mocap) as dextrack human
references: HDF5, schema dextrack.references v1 with hand "mano" (docs/reference-format.md).

  /usr/bin/python3 tools/import_keypoints.py KEYPOINTS OUT.h5 --object box:0.03,0.03,0.03 \
      [--object-pose POSES.npy] [--key keypoints] [--units m|mm] [--fps 60] [--name NAME] [--split S0]

KEYPOINTS: .npy (T x 21 x 3), .npz (array under --key), or .csv (T rows of 63 numbers), in the
manopth/MediaPipe keypoint order, world frame. POSES: T x 7 (x, y, z, qw, qx, qy, qz); default: the
object resting at the origin. The output is written atomically (a temporary file, then a rename);
--append adds the sequence to an existing file.
Uses numpy and h5py from Debian (python3-numpy, python3-h5py).
"""
import argparse
import os
import sys

import h5py
import numpy as np

PRIMITIVES = {"sphere": (1, 1), "box": (2, 3), "capsule": (3, 2), "cylinder": (4, 2)}


def fail(message):
    print(f"import_keypoints: {message}", file=sys.stderr)
    sys.exit(2)


def load_keypoints(path, key, units):
    if not os.path.exists(path):
        fail(f"{path}: no such file")
    if path.endswith(".npy"):
        k = np.load(path)
    elif path.endswith(".npz"):
        data = np.load(path)
        if key not in data:
            fail(f"{path}: no array '{key}' (it has: {', '.join(data.files)})")
        k = data[key]
    elif path.endswith(".csv"):
        k = np.loadtxt(path, delimiter=",", ndmin=2)
        if k.shape[1] != 63:
            fail(f"{path}: expected 63 columns (21 keypoints x 3), got {k.shape[1]}")
        k = k.reshape(-1, 21, 3)
    else:
        fail(f"{path}: expected .npy, .npz or .csv")
    k = np.asarray(k, dtype=np.float64)
    if k.ndim != 3 or k.shape[1:] != (21, 3):
        fail(f"{path}: keypoints: expected shape (T, 21, 3), got {k.shape}")
    if k.shape[0] < 2:
        fail(f"{path}: keypoints: need at least 2 frames")
    if not np.isfinite(k).all():
        frame = int(np.argwhere(~np.isfinite(k))[0][0])
        fail(f"{path}: keypoints: frame {frame} is not finite")
    return k * (0.001 if units == "mm" else 1.0)


def parse_object(spec):
    name, _, sizes = spec.partition(":")
    if name not in PRIMITIVES:
        fail(f"--object: expected one of {', '.join(PRIMITIVES)}, got '{name}'")
    values = [float(v) for v in sizes.split(",") if v]
    code, count = PRIMITIVES[name]
    if len(values) != count:
        fail(f"--object {name}: expected {count} size value(s), got {len(values)}")
    return name, np.array([[code, *(values + [0.0] * (3 - count)), 0, 0, 0, 1, 0, 0, 0]], dtype=np.float64)


def string(value):
    return np.bytes_(value.encode())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("keypoints")
    ap.add_argument("output")
    ap.add_argument("--object", required=True, help="primitive:sizes, e.g. box:0.03,0.03,0.03 (half extents, m)")
    ap.add_argument("--object-pose")
    ap.add_argument("--key", default="keypoints")
    ap.add_argument("--units", choices=["m", "mm"], default="m")
    ap.add_argument("--fps", type=float, default=60.0)
    ap.add_argument("--name")
    ap.add_argument("--split", default="all")
    ap.add_argument("--density", type=float, default=500.0)
    ap.add_argument("--append", action="store_true")
    args = ap.parse_args()

    k = load_keypoints(args.keypoints, args.key, args.units)
    T = k.shape[0]
    category, parts = parse_object(args.object)
    if args.object_pose:
        poses = np.asarray(np.load(args.object_pose), dtype=np.float64)
        if poses.shape != (T, 7):
            fail(f"{args.object_pose}: expected shape ({T}, 7), got {poses.shape}")
    else:
        bottom = parts[0, 3] if category == "box" else parts[0, 1]
        poses = np.tile([0, 0, bottom, 1, 0, 0, 0], (T, 1)).astype(np.float64)
    quat = poses[:, 3:]
    norms = np.linalg.norm(quat, axis=1)
    if np.any(np.abs(norms - 1) > 1e-3):
        fail(f"object pose frame {int(np.argmax(np.abs(norms - 1) > 1e-3))}: not a unit quaternion")
    name = args.name or os.path.splitext(os.path.basename(args.keypoints))[0]
    object_id = f"{name}_object"

    temp = f"{args.output}.tmp.{os.getpid()}"
    try:
        if args.append and os.path.exists(args.output):
            with open(args.output, "rb") as src, open(temp, "wb") as dst:
                dst.write(src.read())
        with h5py.File(temp, "a" if args.append else "w", track_order=False) as f:
            if "schema" not in f.attrs:
                f.attrs["schema"] = string("dextrack.references")
                f.attrs["version"] = 1.0
                f.attrs["hand"] = string("mano")
            elif f.attrs["hand"].decode() != "mano":
                fail(f"{args.output}: holds robot references, not human ones")
            objects = f.require_group("objects")
            o = objects.create_group(object_id)
            o.attrs["category"] = string(category)
            o.attrs["density"] = float(args.density)
            o.attrs["friction"] = 1.0
            o.create_dataset("parts", data=parts)
            s = f.require_group("sequences").create_group(name)
            s.attrs["object_id"] = string(object_id)
            s.attrs["motion"] = string("")
            s.attrs["split"] = string(args.split)
            s.attrs["fps"] = float(args.fps)
            s.create_dataset("mano_keypoints", data=k)
            s.create_dataset("object_pos", data=poses[:, :3])
            s.create_dataset("object_quat", data=quat / norms[:, None])
        os.replace(temp, args.output)
    except BaseException:
        if os.path.exists(temp):
            os.remove(temp)
        raise
    print(f"wrote {args.output}: sequence '{name}' ({T} frames, object {category})")


if __name__ == "__main__":
    main()
