#!/usr/bin/python3
"""Imports hand keypoint arrays (a video hand tracker's output, or any mocap) as dextrack human
references: HDF5, schema dextrack.references v1 with hand "mano" (docs/reference-format.md).

  /usr/bin/python3 tools/import_keypoints.py KEYPOINTS OUT.h5 --object box:0.03,0.03,0.03 \\
      [--joint-order mediapipe|mano] [--units m|cm|mm] [--up z|y|-y|...] [--input-fps 30] [--fps 60] \\
      [--object-pose POSES] [--object-offset x,y,z[,qw,qx,qy,qz]] [--table-height auto|keep|H] \\
      [--key keypoints] [--name NAME] [--split S0] [--append]

KEYPOINTS: T x 21 x 3 as .npy (also a pickled dict or list), .npz (array under --key), .pkl (an
array, a list of frames, a dict holding --key, or a dict keyed by frame) or .csv (T rows of 63
numbers), in a named joint order (--joint-order; checked against a hand's bones: a mismatch is
refused, naming the order that fits). POSES: the object's pose per frame, T x 7 (x, y, z, qw, qx,
qy, qz) or T x 4 x 4 (object -> world), in the same file kinds; default: the object resting at the
origin. --object: a primitive (half extents, m), mesh:PATH.obj (--mesh-units) or none (a hand-only
capture, e.g. a video hand track: it retargets and renders; eval and training need an object). The capture is
then turned to z up, resampled to --fps (slerp for rotations), lowered onto our table (its
height found from the object's lowest point unless given) and centred on the object's start.
The output is written atomically (a temporary file, then a rename); --append adds the sequence
to an existing file. Uses numpy and h5py from Debian (python3-numpy, python3-h5py).
"""
import argparse
import os

import numpy as np

import human_refs

TOOL = "import_keypoints"


def fail(message):
    human_refs.fail(TOOL, message)


def load_keypoints(path, key, units):
    k = human_refs.load_array(TOOL, path, key)
    if k.ndim == 2 and k.shape[1] == 63:
        k = k.reshape(-1, 21, 3)
    if k.ndim != 3 or k.shape[1:] != (21, 3):
        fail(f"{path}: keypoints: expected shape (T, 21, 3), got {k.shape}")
    if k.shape[0] < 2:
        fail(f"{path}: keypoints: need at least 2 frames")
    if not np.isfinite(k).all():
        frame = int(np.argwhere(~np.isfinite(k))[0][0])
        fail(f"{path}: keypoints: frame {frame} is not finite")
    return k * human_refs.UNITS[units]


def load_poses(path, key, T, units):
    """T x 7 or T x 4 x 4 -> positions (T, 3) in metres and w-first quaternions (T, 4)."""
    p = human_refs.load_array(TOOL, path, key)
    if p.shape == (T, 4, 4):
        return p[:, :3, 3] * human_refs.UNITS[units], human_refs.quat_wxyz(p[:, :3, :3])
    if p.shape != (T, 7):
        fail(f"{path}: expected shape ({T}, 7) or ({T}, 4, 4), one pose per keypoint frame, got {p.shape}")
    if not np.isfinite(p).all():
        fail(f"{path}: an object pose is not finite")
    norms = np.linalg.norm(p[:, 3:], axis=1)
    if np.any(np.abs(norms - 1) > 1e-3):
        fail(f"{path}: frame {int(np.argmax(np.abs(norms - 1) > 1e-3))}: the quaternion (qw, qx, qy, qz) is not of unit length")
    return p[:, :3] * human_refs.UNITS[units], p[:, 3:] / norms[:, None]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("keypoints")
    ap.add_argument("output")
    ap.add_argument("--object", required=True,
                    help="primitive:sizes (half extents, m), e.g. box:0.03,0.03,0.03, mesh:PATH.obj, or none "
                         "(a hand-only capture: retargeted and rendered, not evaluated)")
    ap.add_argument("--object-pose")
    ap.add_argument("--joint-order", default="mediapipe", choices=list(human_refs.JOINT_ORDERS),
                    help="the keypoints' order (mediapipe = manopth = openpose; mano: wrist, index, middle, pinky, "
                         "ring, thumb, then the tips)")
    ap.add_argument("--key", default="keypoints", help="the array's name in an .npz or a pickled dict")
    ap.add_argument("--pose-key", default="poses", help="the poses' name in an .npz or a pickled dict")
    human_refs.add_arguments(ap, units=True)
    args = ap.parse_args()

    k = load_keypoints(args.keypoints, args.key, args.units)
    human_refs.check_size(TOOL, k, args.keypoints)
    k = human_refs.reorder(TOOL, k, args.joint_order, args.keypoints)
    T = k.shape[0]
    shape = human_refs.parse_object(TOOL, args.object, args.mesh_units)
    if args.object_pose and shape.none():
        fail("--object none: a hand-only capture has no object pose to read (--object-pose)")
    if args.object_pose:
        position, quat = load_poses(args.object_pose, args.pose_key, T, args.units)
    elif shape.none():  # a hand-only capture: the object's pose is unused
        position, quat = np.zeros((T, 3)), np.tile([1.0, 0, 0, 0], (T, 1))
    else:
        rest = -shape.lowest(np.eye(3), np.zeros(3))  # resting on the table at the origin
        position, quat = np.tile([0.0, 0.0, rest], (T, 1)), np.tile([1.0, 0, 0, 0], (T, 1))
    name = os.path.splitext(os.path.basename(args.keypoints))[0]
    human_refs.finish(TOOL, args, name, k, position, quat, shape)


if __name__ == "__main__":
    main()
