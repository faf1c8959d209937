"""A small MANO layer in numpy (no torch, no chumpy): loads a MANO model file and turns MANO
parameters into the 21 manopth/MediaPipe keypoints, in metres. Used by the dataset importers.

The model file is the user's own (MANO_RIGHT.pkl; we never ship it). Files pickled with chumpy
objects need chumpy to unpickle; smplx's tools/clean_ch.py writes a numpy-only copy, which this
loader reads. LBS as in smplx (lbs.py): PCA or axis-angle articulation, shape blend shapes, joint
regression, pose blend shapes, forward kinematics about the joints, skinning; fingertips from the
vertices (smplx ids: thumb 744, index 320, middle 443, ring 554, pinky 671).
"""
import pickle

import numpy as np

REQUIRED = ("v_template", "shapedirs", "posedirs", "J_regressor", "weights", "kintree_table", "hands_components")
TIPS_SMPLX = {"thumb": 744, "index": 320, "middle": 443, "ring": 554, "pinky": 671}
TIPS_MANOPTH = {"thumb": 745, "index": 317, "middle": 444, "ring": 556, "pinky": 673}  # right hand
# native MANO joints: 0 wrist, 1-3 index, 4-6 middle, 7-9 pinky, 10-12 ring, 13-15 thumb
TO_MANOPTH21 = [0, 13, 14, 15, "thumb", 1, 2, 3, "index", 4, 5, 6, "middle", 10, 11, 12, "ring", 7, 8, 9, "pinky"]


class ManoError(Exception):
    pass


def load(path):
    try:
        with open(path, "rb") as f:
            data = pickle.load(f, encoding="latin1")
    except FileNotFoundError:
        raise ManoError(f"{path}: no such MANO model file")
    except ModuleNotFoundError as e:
        raise ManoError(f"{path}: the file needs {e.name} to unpickle; write a numpy-only copy with smplx's "
                        f"tools/clean_ch.py")
    if not isinstance(data, dict):
        raise ManoError(f"{path}: not a MANO model (expected a dict)")
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise ManoError(f"{path}: not a MANO model: missing key(s) {', '.join(missing)}")
    model = {}
    for key in REQUIRED + ("hands_mean",):
        if key not in data:
            continue
        value = data[key]
        if hasattr(value, "toarray"):  # scipy.sparse (J_regressor)
            value = value.toarray()
        model[key] = np.asarray(value, dtype=np.float64)
    expect = {"v_template": (778, 3), "J_regressor": (16, 778), "weights": (778, 16), "kintree_table": (2, 16)}
    for key, shape in expect.items():
        if model[key].shape != shape:
            raise ManoError(f"{path}: {key}: expected shape {shape}, got {model[key].shape}")
    if model["posedirs"].shape != (778, 3, 135):
        raise ManoError(f"{path}: posedirs: expected shape (778, 3, 135), got {model['posedirs'].shape}")
    if model["shapedirs"].shape[:2] != (778, 3):
        raise ManoError(f"{path}: shapedirs: expected shape (778, 3, 10), got {model['shapedirs'].shape}")
    return model


def rodrigues(r):
    """(N, 3) axis-angle -> (N, 3, 3)."""
    theta = np.linalg.norm(r, axis=1, keepdims=True)
    axis = r / np.maximum(theta, 1e-12)
    x, y, z = axis[:, 0], axis[:, 1], axis[:, 2]
    zero = np.zeros_like(x)
    K = np.stack([zero, -z, y, z, zero, -x, -y, x, zero], axis=1).reshape(-1, 3, 3)
    s, c = np.sin(theta)[:, :, None], np.cos(theta)[:, :, None]
    return np.eye(3)[None] + s * K + (1 - c) * (K @ K)


def keypoints(model, global_orient, hand_pose, transl, betas=None, v_template=None, pca=True, flat_hand_mean=True,
              centre_on_wrist=False, tips=TIPS_SMPLX):
    """One frame of MANO parameters -> (21, 3) keypoints in manopth order (metres). The fingertips
    are the vertices `tips` (the smplx ids by default; TACO's manopth uses TIPS_MANOPTH)."""
    comps = model["hands_components"]
    theta = hand_pose @ comps[: len(hand_pose)] if pca else np.asarray(hand_pose, dtype=np.float64)
    if not flat_hand_mean and "hands_mean" in model:
        theta = theta + model["hands_mean"]
    pose = np.concatenate([np.asarray(global_orient, dtype=np.float64), theta]).reshape(16, 3)
    v = np.array(model["v_template"] if v_template is None else v_template, dtype=np.float64)
    if betas is not None:
        v = v + model["shapedirs"][:, :, : len(betas)] @ np.asarray(betas, dtype=np.float64)
    J = model["J_regressor"] @ v
    R = rodrigues(pose)
    v = v + model["posedirs"] @ (R[1:] - np.eye(3)).reshape(-1)
    parents = model["kintree_table"][0].astype(int)
    G = np.zeros((16, 4, 4))
    for j in range(16):
        local = np.eye(4)
        local[:3, :3] = R[j]
        local[:3, 3] = J[j] - (J[parents[j]] if j > 0 else 0)
        G[j] = local if j == 0 else G[parents[j]] @ local
    joints = G[:, :3, 3].copy()
    A = G.copy()
    A[:, :3, 3] -= np.einsum("jab,jb->ja", G[:, :3, :3], J)
    T = np.einsum("vj,jab->vab", model["weights"], A)
    verts = np.einsum("vab,vb->va", T[:, :3, :3], v) + T[:, :3, 3]
    out = np.stack([verts[tips[k]] if isinstance(k, str) else joints[k] for k in TO_MANOPTH21])
    if centre_on_wrist:
        out = out - joints[0]
    return out + np.asarray(transl, dtype=np.float64)
