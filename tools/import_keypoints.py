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

import numpy as np

import human_refs

TOOL = "import_keypoints"


def fail(message):
    human_refs.fail(TOOL, message)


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
    category, parts, half_height = human_refs.parse_object(TOOL, args.object)
    if args.object_pose:
        poses = np.asarray(np.load(args.object_pose), dtype=np.float64)
        if poses.shape != (T, 7):
            fail(f"{args.object_pose}: expected shape ({T}, 7), got {poses.shape}")
    else:
        poses = np.tile([0, 0, half_height, 1, 0, 0, 0], (T, 1)).astype(np.float64)
    name = args.name or os.path.splitext(os.path.basename(args.keypoints))[0]
    human_refs.write(TOOL, args.output, name, k, poses[:, :3], poses[:, 3:], category, parts, args.fps, args.split,
                     args.density, args.append)


if __name__ == "__main__":
    main()
