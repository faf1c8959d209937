#!/usr/bin/python3
"""Writes one sequence of a human reference file as a capture the way datasets ship them, to try
the importers on built-in data: keypoints in a chosen joint order and unit, the world turned to
another up axis, the table raised, the frame rate lowered; the object's pose as T x 4 x 4.

  /usr/bin/python3 tools/export_capture.py HUMAN.h5 SEQUENCE OUT_DIR [--joint-order mano] [--units mm]
      [--up y] [--table-height 0.9] [--fps 30]

OUT_DIR gets keypoints.npy (T x 21 x 3), object_pose.npy (T x 4 x 4, object -> world, same unit)
and capture.txt (what was done, and the import command that undoes it).
"""
import argparse
import os

import h5py
import numpy as np

import human_refs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("human")
    ap.add_argument("sequence")
    ap.add_argument("out_dir")
    ap.add_argument("--joint-order", default="mano", choices=list(human_refs.JOINT_ORDERS))
    ap.add_argument("--units", default="mm", choices=list(human_refs.UNITS))
    ap.add_argument("--up", default="y", choices=list(human_refs.UP_AXES))
    ap.add_argument("--table-height", type=float, default=0.9)
    ap.add_argument("--fps", type=float, default=30.0)
    args = ap.parse_args()

    with h5py.File(args.human, "r") as f:
        if f"sequences/{args.sequence}" not in f:
            human_refs.fail("export_capture", f"{args.human}: no sequence '{args.sequence}'")
        s = f[f"sequences/{args.sequence}"]
        k, pos, quat, fps = s["mano_keypoints"][()], s["object_pos"][()], s["object_quat"][()], float(s.attrs["fps"])
        obj = f[f"objects/{s.attrs['object_id'].decode()}"]
        parts = obj["parts"][()]
    step = fps / args.fps
    if abs(step - round(step)) > 1e-9:
        human_refs.fail("export_capture", f"--fps {args.fps} does not divide the sequence's {fps} fps")
    frames = np.arange(0, len(k), int(round(step)))
    A = human_refs.UP_AXES[args.up].T  # ours (z up) -> the capture's frame
    lift = np.array([0.0, 0.0, args.table_height])
    scale = 1.0 / human_refs.UNITS[args.units]
    keypoints = ((k[frames] + lift) @ A.T) * scale
    M = np.tile(np.eye(4), (len(frames), 1, 1))
    M[:, :3, :3] = A[None] @ human_refs.quat_matrix(quat[frames])
    M[:, :3, 3] = ((pos[frames] + lift) @ A.T) * scale
    to_order = np.argsort(human_refs.JOINT_ORDERS[args.joint_order][1])
    os.makedirs(args.out_dir, exist_ok=True)
    np.save(os.path.join(args.out_dir, "keypoints.npy"), keypoints[:, to_order])
    np.save(os.path.join(args.out_dir, "object_pose.npy"), M)
    shape = {1: "sphere", 2: "box", 3: "capsule", 4: "cylinder"}
    spec = "mesh:<the object's .obj>" if len(parts) != 1 else (
        shape[int(parts[0, 0])] + ":" + ",".join(f"{v:g}" for v in parts[0, 1:1 + human_refs.PRIMITIVES[shape[int(parts[0, 0])]][1]]))
    with open(os.path.join(args.out_dir, "capture.txt"), "w") as f:
        f.write(f"{args.sequence} of {args.human}: {len(frames)} frames at {args.fps:g} fps, joint order {args.joint_order}, "
                f"{args.units}, {args.up} up, table at {args.table_height} m\n"
                f"import: tools/import_keypoints.py keypoints.npy OUT.h5 --object {spec} --object-pose object_pose.npy "
                f"--joint-order {args.joint_order} --units {args.units} --up {args.up} --input-fps {args.fps:g} --fps {fps:g}\n")
    print(f"wrote {args.out_dir}: keypoints.npy ({len(frames)} x 21 x 3, {args.joint_order} order, {args.units}), "
          f"object_pose.npy, capture.txt")


if __name__ == "__main__":
    main()
