#!/usr/bin/python3
"""Imports a TACO sequence as dextrack human references: the right hand's MANO parameters become
the 21 keypoints (MANO_RIGHT.pkl is the user's own), the tool's (or target's) pose its trajectory
and its mesh its geometry, resampled from TACO's 30 fps to --fps, lowered onto our table (the
object's lowest point) and centred on the object's start.

  /usr/bin/python3 tools/import_taco.py TACO_ROOT TRIPLET SEQUENCE OUT.h5 --mano MANO_RIGHT.pkl \\
      [--role tool|target] [--object box:0.03,0.03,0.03] [--fps 60] [--table-height auto] [--name NAME] [--split S0]

TACO layout and conventions (shared/reference/datasets.md):
  Hand_Poses/<triplet>/<seq>/right_hand.pkl        {frame: {hand_pose (48,), hand_trans (3,)}} (torch
                                                   tensors; a folder of per-frame pkl files works too)
  Hand_Poses/<triplet>/<seq>/right_hand_shape.pkl  {hand_shape (10,)} (zeros when absent)
  Object_Poses/<triplet>/<seq>/tool_<id>.npy       (N, 4, 4) object -> world, metres
  Object_Models/<id>_cm.obj                        centimetres
MANO as TACO's manopth: axis-angle (no PCA), flat hand mean, centred on the wrist joint, then
hand_trans added (hand_trans is the wrist's world position); fingertips from manopth's vertices.
Unpickling TACO's tensors needs torch (Debian: python3-torch).
"""
import argparse
import glob
import os

import numpy as np

import human_refs
import mano

TOOL = "import_taco"
TACO_FPS = 30.0


def fail(message):
    human_refs.fail(TOOL, message)


def unpickle(path):
    return human_refs.unpickle(TOOL, path)


def load_hand(path):
    """right_hand.pkl (a dict keyed by frame) or a folder of per-frame pkl files -> pose (T, 48), trans (T, 3)."""
    if os.path.isdir(path):
        files = sorted(glob.glob(os.path.join(path, "*.pkl")), key=lambda p: human_refs.frame_order(os.path.splitext(os.path.basename(p))[0]))
        frames = [(os.path.basename(p), unpickle(p)) for p in files]
    else:
        data = unpickle(path)
        if not isinstance(data, dict):
            fail(f"{path}: expected a dict keyed by frame, got {type(data).__name__}")
        frames = [(k, data[k]) for k in sorted(data, key=human_refs.frame_order)]
    if not frames:
        fail(f"{path}: no frames")
    pose, trans = [], []
    for key, frame in frames:
        where = f"{path}: frame {key}"
        for k in ("hand_pose", "hand_trans"):
            if not isinstance(frame, dict) or k not in frame:
                fail(f"{where}: missing key '{k}'")
        pose.append(human_refs.values(TOOL, frame["hand_pose"], f"{where}: hand_pose", 48))
        trans.append(human_refs.values(TOOL, frame["hand_trans"], f"{where}: hand_trans", 3))
    return np.stack(pose), np.stack(trans)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("root", help="the TACO folder (Hand_Poses, Object_Poses, Object_Models)")
    ap.add_argument("triplet", help="e.g. '(stir, spoon, bowl)'")
    ap.add_argument("sequence", help="the sequence folder's name")
    ap.add_argument("output")
    human_refs.add_mano_argument(ap)
    ap.add_argument("--role", choices=["tool", "target"], default="tool", help="which object the hand manipulates")
    ap.add_argument("--object", help="a primitive instead of the object's mesh, e.g. box:0.03,0.03,0.03")
    human_refs.add_arguments(ap, input_fps=TACO_FPS)
    args = ap.parse_args()

    hand_dir = os.path.join(args.root, "Hand_Poses", args.triplet, args.sequence)
    object_dir = os.path.join(args.root, "Object_Poses", args.triplet, args.sequence)
    for d in (hand_dir, object_dir):
        if not os.path.isdir(d):
            fail(f"{d}: no such folder (TACO layout: Hand_Poses/<triplet>/<seq>, Object_Poses/<triplet>/<seq>)")
    hand_path = os.path.join(hand_dir, "right_hand.pkl")
    if not os.path.exists(hand_path) and os.path.isdir(os.path.join(hand_dir, "right_hand")):
        hand_path = os.path.join(hand_dir, "right_hand")
    if not os.path.exists(hand_path):
        fail(f"{hand_path}: no such file")
    pose, trans = load_hand(hand_path)
    T = pose.shape[0]
    betas = np.zeros(10)
    shape_path = os.path.join(hand_dir, "right_hand_shape.pkl")
    if os.path.exists(shape_path):
        shape = unpickle(shape_path)
        if not isinstance(shape, dict) or "hand_shape" not in shape:
            fail(f"{shape_path}: missing key 'hand_shape'")
        betas = human_refs.values(TOOL, shape["hand_shape"], f"{shape_path}: hand_shape", 10)

    objects = sorted(glob.glob(os.path.join(object_dir, f"{args.role}_*.npy")))
    if len(objects) != 1:
        fail(f"{object_dir}: expected one {args.role}_<id>.npy, found {len(objects)}")
    object_id = os.path.splitext(os.path.basename(objects[0]))[0][len(args.role) + 1:]
    M = np.load(objects[0])
    if M.shape != (T, 4, 4):
        fail(f"{objects[0]}: expected shape ({T}, 4, 4) (one pose per hand frame), got {M.shape}")
    if not np.isfinite(M).all():
        fail(f"{objects[0]}: not finite")

    if args.object:
        shape = human_refs.parse_object(TOOL, args.object, args.mesh_units)
    else:
        model_path = os.path.join(args.root, "Object_Models", f"{object_id}_cm.obj")
        if not os.path.exists(model_path):
            fail(f"{model_path}: no such file (or give --object)")
        shape = human_refs.Shape(f"taco_{object_id}", np.zeros((0, 11)), human_refs.load_obj(TOOL, model_path, 0.01))

    model = human_refs.load_mano(TOOL, args.mano)
    keypoints = np.stack([mano.keypoints(model, pose[t, :3], pose[t, 3:], trans[t], betas=betas, pca=False,
                                         flat_hand_mean=True, centre_on_wrist=True, tips=mano.TIPS_MANOPTH)
                          for t in range(T)])
    human_refs.finish(TOOL, args, f"taco_{args.sequence}", keypoints, M[:, :3, 3], human_refs.quat_wxyz(M[:, :3, :3]), shape)

if __name__ == "__main__":
    main()
