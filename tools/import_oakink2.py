#!/usr/bin/python3
"""Imports an OakInk-V2 sequence as dextrack human references: the right hand's MANO parameters
become the 21 keypoints (MANO_RIGHT.pkl is the user's own), one object's pose the trajectory and
its mesh the geometry, resampled from the 120 Hz mocap to --fps.

  /usr/bin/python3 tools/import_oakink2.py OAKINK2_ROOT SEQUENCE OUT.h5 --mano MANO_RIGHT.pkl \\
      [--object-id ID] [--object box:...] [--mesh-units m] [--fps 60] [--up z] [--table-height auto] [--name NAME]

OakInk-V2 layout and conventions (shared/reference/datasets.md):
  anno_preview/<seq>.pkl   {mocap_frame_id_list, obj_list, obj_transf: {obj: {fid: 4 x 4 object -> world}},
                            raw_mano: {fid: {rh__pose_coeffs 1 x 16 x 4 (w-first quaternions),
                            rh__tsl 1 x 3, rh__betas 1 x 10, lh__...}}}
  object_raw/align_ds/<obj_id>/*.obj   the object's mesh (metres unless --mesh-units)
MANO as OakInk-V2's manotorch layer: quaternion rotations (no PCA), flat hand mean, centred on the
wrist joint, then tsl added (tsl is the wrist's position); fingertips from manopth's vertices.
OakInk-V2 is bimanual: the right hand is imported, the left ignored (dextrack tracks one hand).
With several objects, --object-id picks the one the right hand manipulates.
"""
import argparse
import glob
import os

import numpy as np

import human_refs
import mano

TOOL = "import_oakink2"
MOCAP_FPS = 120.0


def fail(message):
    human_refs.fail(TOOL, message)


def axis_angle(q):
    """(N, 4) w-first quaternions -> (N, 3) axis-angle."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    q = np.where(q[:, :1] < 0, -q, q)
    s = np.linalg.norm(q[:, 1:], axis=1, keepdims=True)
    angle = 2 * np.arctan2(s, q[:, :1])
    return np.where(s > 1e-12, q[:, 1:] / np.maximum(s, 1e-12) * angle, 2 * q[:, 1:])


def entry(tree, key, where, size):
    if not isinstance(tree, dict) or key not in tree:
        fail(f"{where}: missing key '{key}'")
    return human_refs.values(TOOL, tree[key], f"{where}: {key}", size)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("root", help="the OakInk-V2 folder (anno_preview, object_raw)")
    ap.add_argument("sequence", help="the annotation's name (anno_preview/<seq>.pkl)")
    ap.add_argument("output")
    human_refs.add_mano_argument(ap)
    ap.add_argument("--object-id", help="which of the sequence's objects (default: the only one)")
    ap.add_argument("--object", help="a primitive instead of the object's mesh, e.g. box:0.03,0.03,0.03")
    human_refs.add_arguments(ap, input_fps=MOCAP_FPS)
    args = ap.parse_args()

    path = os.path.join(args.root, "anno_preview", f"{args.sequence}.pkl")
    data = human_refs.unpickle(TOOL, path)
    for key in ("mocap_frame_id_list", "obj_list", "obj_transf", "raw_mano"):
        if not isinstance(data, dict) or key not in data:
            fail(f"{path}: missing key '{key}'")
    frames = list(data["mocap_frame_id_list"])
    if len(frames) < 2:
        fail(f"{path}: mocap_frame_id_list: need at least 2 frames, got {len(frames)}")
    objects = [str(o) for o in data["obj_list"]]
    object_id = args.object_id
    if object_id is None:
        if len(objects) != 1:
            fail(f"{path}: the sequence has {len(objects)} objects ({', '.join(objects)}); pick one with --object-id")
        object_id = objects[0]
    if object_id not in objects or object_id not in data["obj_transf"]:
        fail(f"{path}: no object '{object_id}' (it has: {', '.join(objects)})")
    human_refs.note(TOOL, "OakInk-V2 is bimanual: importing the right hand; the left hand is ignored")

    poses, tsl, betas, M = [], [], None, []
    transf = data["obj_transf"][object_id]
    for fid in frames:
        where = f"{path}: frame {fid}"
        if fid not in data["raw_mano"]:
            fail(f"{where}: raw_mano has no entry for this frame")
        if fid not in transf:
            fail(f"{where}: obj_transf['{object_id}'] has no entry for this frame")
        hand = data["raw_mano"][fid]
        poses.append(entry(hand, "rh__pose_coeffs", where, 64).reshape(16, 4))
        tsl.append(entry(hand, "rh__tsl", where, 3))
        if betas is None:
            betas = entry(hand, "rh__betas", where, 10)
        m = human_refs.as_array(TOOL, transf[fid], f"{where}: obj_transf")
        if m.shape != (4, 4) or not np.isfinite(m).all():
            fail(f"{where}: obj_transf['{object_id}']: expected a finite 4 x 4 matrix, got shape {m.shape}")
        M.append(m)
    M = np.stack(M)

    if args.object:
        shape = human_refs.parse_object(TOOL, args.object, args.mesh_units)
    else:
        meshes = sorted(glob.glob(os.path.join(args.root, "object_raw", "align_ds", object_id, "*.obj")))
        if not meshes:
            fail(f"{os.path.join(args.root, 'object_raw', 'align_ds', object_id)}: no .obj mesh (a .ply one: convert it, "
                 f"or give --object)")
        shape = human_refs.Shape(f"oakink2_{object_id}", np.zeros((0, 11)),
                                 human_refs.load_obj(TOOL, meshes[0], human_refs.UNITS[args.mesh_units]))

    model = human_refs.load_mano(TOOL, args.mano)
    keypoints = []
    for q, t in zip(poses, tsl):
        r = axis_angle(q)
        keypoints.append(mano.keypoints(model, r[0], r[1:].reshape(-1), t, betas=betas, pca=False, flat_hand_mean=True,
                                        centre_on_wrist=True, tips=mano.TIPS_MANOPTH))
    human_refs.finish(TOOL, args, f"oakink2_{args.sequence}", np.stack(keypoints), M[:, :3, 3],
                      human_refs.quat_wxyz(M[:, :3, :3]), shape)


if __name__ == "__main__":
    main()
