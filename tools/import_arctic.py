#!/usr/bin/python3
"""Imports an ARCTIC sequence as dextrack human references: the right hand's MANO parameters become
the 21 keypoints (MANO_RIGHT.pkl is the user's own), the object's rigid part (its bottom) gives the
trajectory and the mesh, resampled from ARCTIC's 30 fps to --fps.

  /usr/bin/python3 tools/import_arctic.py ARCTIC_ROOT SUBJECT SEQUENCE OUT.h5 --mano MANO_RIGHT.pkl \\
      [--part bottom|whole] [--object box:...] [--fps 60] [--up z] [--table-height auto] [--name NAME] [--split S0]

ARCTIC layout and conventions (shared/reference/datasets.md):
  raw_seqs/<subject>/<seq>.mano.npy    a pickled dict {right, left}, each {rot (T, 3), pose (T, 45)
                                       axis-angle, relative to the MANO mean pose, trans (T, 3) m, shape (10,)}
  raw_seqs/<subject>/<seq>.object.npy  (T, 7): articulation (rad), axis-angle (3), translation (3, mm)
  meta/object_vtemplates/<obj>/{bottom,top,mesh}.obj   millimetres; <obj> is the sequence name's first word
MANO as ARCTIC's smplx layer: no PCA, the mean pose added, trans added; fingertips from smplx's
vertices. The object's top part turns by the articulation about its -z; the bottom is rigid with the
object's pose, so it is the object dextrack tracks (--part whole takes mesh.obj, rigid, instead).
ARCTIC is bimanual: the right hand is imported, the left ignored (dextrack tracks one hand).
"""
import argparse
import os

import numpy as np

import human_refs
import mano

TOOL = "import_arctic"


def fail(message):
    human_refs.fail(TOOL, message)


def field(tree, key, where, shape_tail, T=None):
    if not isinstance(tree, dict) or key not in tree:
        fail(f"{where}: missing key '{key}'")
    a = human_refs.as_array(TOOL, tree[key], f"{where}: {key}")
    if a.ndim != 1 + len(shape_tail) or tuple(a.shape[1:]) != shape_tail or (T is not None and a.shape[0] != T):
        fail(f"{where}: {key}: expected shape ({T if T else 'T'}, {', '.join(map(str, shape_tail))}), got {a.shape}")
    if not np.isfinite(a).all():
        fail(f"{where}: {key}: not finite")
    return a


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("root", help="the ARCTIC folder (raw_seqs, meta)")
    ap.add_argument("subject", help="e.g. s01")
    ap.add_argument("sequence", help="e.g. box_grab_01")
    ap.add_argument("output")
    human_refs.add_mano_argument(ap)
    ap.add_argument("--part", choices=["bottom", "whole"], default="bottom", help="the object mesh: its rigid bottom part, or all of it")
    ap.add_argument("--object", help="a primitive instead of the object's mesh, e.g. box:0.03,0.03,0.03")
    human_refs.add_arguments(ap, input_fps=30.0)
    args = ap.parse_args()

    base = os.path.join(args.root, "raw_seqs", args.subject, args.sequence)
    mano_path, object_path = base + ".mano.npy", base + ".object.npy"
    for p in (mano_path, object_path):
        if not os.path.exists(p):
            fail(f"{p}: no such file (ARCTIC layout: raw_seqs/<subject>/<seq>.mano.npy and .object.npy)")
    hands = human_refs.load_npy(TOOL, mano_path)
    if not isinstance(hands, dict) or "right" not in hands:
        fail(f"{mano_path}: expected a dict with 'right' (and 'left') hands, got {type(hands).__name__}")
    if "left" in hands:
        human_refs.note(TOOL, "ARCTIC is bimanual: importing the right hand; the left hand is ignored")
    right, where = hands["right"], f"{mano_path}: right"
    rot = field(right, "rot", where, (3,))
    T = rot.shape[0]
    pose = field(right, "pose", where, (45,), T)
    trans = field(right, "trans", where, (3,), T)
    betas = human_refs.as_array(TOOL, right["shape"], f"{where}: shape").reshape(-1) if "shape" in right else np.zeros(10)
    if betas.size != 10:
        fail(f"{where}: shape: expected 10 betas, got {betas.size}")
    obj = human_refs.as_array(TOOL, human_refs.load_npy(TOOL, object_path), object_path)
    if obj.shape != (T, 7):
        fail(f"{object_path}: expected shape ({T}, 7) (articulation, axis-angle, translation mm; one per hand frame), got {obj.shape}")
    if not np.isfinite(obj).all():
        fail(f"{object_path}: not finite")

    name = args.sequence.split("_")[0]
    if args.object:
        shape = human_refs.parse_object(TOOL, args.object, args.mesh_units)
    else:
        folder = os.path.join(args.root, "meta", "object_vtemplates", name)
        mesh_path = os.path.join(folder, "bottom.obj" if args.part == "bottom" else "mesh.obj")
        if args.part == "bottom" and not os.path.exists(mesh_path):
            mesh_path = os.path.join(folder, "mesh.obj")  # an object without parts
        if not os.path.exists(mesh_path):
            fail(f"{mesh_path}: no such file (or give --object)")
        shape = human_refs.Shape(f"arctic_{name}", np.zeros((0, 11)), human_refs.load_obj(TOOL, mesh_path, 0.001))

    model = human_refs.load_mano(TOOL, args.mano)
    keypoints = np.stack([mano.keypoints(model, rot[t], pose[t], trans[t], betas=betas, pca=False, flat_hand_mean=False)
                          for t in range(T)])
    R = mano.rodrigues(obj[:, 1:4])
    human_refs.finish(TOOL, args, f"arctic_{args.subject}_{args.sequence}", keypoints, obj[:, 4:7] * 0.001,
                      human_refs.quat_wxyz(R), shape)


if __name__ == "__main__":
    main()
