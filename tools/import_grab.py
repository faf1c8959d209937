#!/usr/bin/python3
"""Imports a GRAB sequence (grab/sN/<object>_<intent>_<n>.npz) as dextrack human references: the
right hand's MANO parameters become the 21 keypoints (MANO_RIGHT.pkl is the user's own), the
object's pose its trajectory, resampled from GRAB's 120 fps to --fps, lowered onto our table (the
object's lowest point) and centred on the object's start.

  /usr/bin/python3 tools/import_grab.py SEQ.npz OUT.h5 --mano MANO_RIGHT.pkl --object box:0.03,0.03,0.03 \
      [--hand-template rhand.npy] [--fps 60] [--table-height auto] [--name NAME] [--split S0] [--append]

GRAB conventions (shared/reference/datasets.md): every key is a 0-d object array (.item());
rhand.params holds global_orient (T, 3), hand_pose (T, n_comps, PCA) and transl (T, 3), evaluated
with flat_hand_mean and the subject's personalised template (--hand-template, 778 x 3; default:
the model's template); the object's world rotation is R(global_orient) transposed.
"""
import argparse
import os

import numpy as np

import human_refs
import mano

TOOL = "import_grab"


def fail(message):
    human_refs.fail(TOOL, message)


def item(data, key, path):
    if key not in data.files:
        fail(f"{path}: missing key '{key}' (it has: {', '.join(data.files)})")
    value = data[key]
    return value.item() if value.dtype == object else value


def array(tree, path, where, shape_tail, T=None):
    node = tree
    for k in path:
        if not isinstance(node, dict) or k not in node:
            fail(f"{where}: missing '{'.'.join(path)}'")
        node = node[k]
    a = np.asarray(node, dtype=np.float64)
    if a.ndim != 1 + len(shape_tail) or tuple(a.shape[1:]) != shape_tail or (T is not None and a.shape[0] != T):
        fail(f"{where}: {'.'.join(path)}: expected shape ({T if T else 'T'}, {', '.join(map(str, shape_tail))}), got {a.shape}")
    return a


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sequence")
    ap.add_argument("output")
    human_refs.add_mano_argument(ap)
    ap.add_argument("--object", required=True, help="a primitive approximation of the object, e.g. box:0.03,0.03,0.03")
    ap.add_argument("--hand-template", help="the subject's 778 x 3 right-hand template (.npy)")
    human_refs.add_arguments(ap, input_fps="the file's framerate")
    args = ap.parse_args()

    if not os.path.exists(args.sequence):
        fail(f"{args.sequence}: no such file")
    data = np.load(args.sequence, allow_pickle=True)
    framerate = float(item(data, "framerate", args.sequence))
    n_comps = int(item(data, "n_comps", args.sequence))
    rhand = item(data, "rhand", args.sequence)
    obj = item(data, "object", args.sequence)
    orient = array(rhand, ["params", "global_orient"], args.sequence, (3,))
    T = orient.shape[0]
    pose = array(rhand, ["params", "hand_pose"], args.sequence, (n_comps,), T)
    transl = array(rhand, ["params", "transl"], args.sequence, (3,), T)
    obj_orient = array(obj, ["params", "global_orient"], args.sequence, (3,), T)
    obj_transl = array(obj, ["params", "transl"], args.sequence, (3,), T)
    if args.input_fps is None:
        args.input_fps = framerate
    model = human_refs.load_mano(TOOL, args.mano)
    if n_comps > model["hands_components"].shape[0]:
        fail(f"{args.mano}: hands_components has {model['hands_components'].shape[0]} rows, the sequence uses {n_comps}")
    template = None
    if args.hand_template:
        template = np.load(args.hand_template)
        if template.shape != (778, 3):
            fail(f"{args.hand_template}: expected shape (778, 3), got {template.shape}")
    keypoints = np.stack([mano.keypoints(model, orient[t], pose[t], transl[t], v_template=template) for t in range(T)])
    R = mano.rodrigues(obj_orient).transpose(0, 2, 1)  # GRAB: world = R^T v + t
    shape = human_refs.parse_object(TOOL, args.object, args.mesh_units)
    name = os.path.splitext(os.path.basename(args.sequence))[0]
    human_refs.finish(TOOL, args, name, keypoints, obj_transl, human_refs.quat_wxyz(R), shape)


if __name__ == "__main__":
    main()
