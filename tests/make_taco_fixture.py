# Writes, for the importer test, a small TACO-layout folder: a random MANO-layout model
# (tests/mano_fixture.py), right_hand.pkl as TACO stores it (a dict keyed by frame of torch
# tensors: hand_pose 48 axis-angle values, hand_trans), right_hand_shape.pkl, tool/target poses
# (N, 4, 4) and the tool's mesh in centimetres; plus broken variants. Usage: make_taco_fixture.py DIR
import os
import pickle
import sys

import numpy as np
import torch

import mano_fixture

out = sys.argv[1]
rng = np.random.default_rng(1)
mano_fixture.write_model(out, rng)
triplet = "(lift, cube, table)"
T = 15


def sequence(name, frames, pose_size=48, drop=None, object_frames=None):
    hand = os.path.join(out, "Hand_Poses", triplet, name)
    poses = os.path.join(out, "Object_Poses", triplet, name)
    os.makedirs(hand)
    os.makedirs(poses)
    data = {}
    for t in range(frames):
        frame = {"hand_pose": torch.tensor(0.2 * rng.standard_normal(pose_size)),
                 "hand_trans": torch.tensor([0.0, -0.06, 0.12 + 0.002 * t])}
        if drop:
            del frame[drop]
        data[f"{t:05d}"] = frame
    with open(os.path.join(hand, "right_hand.pkl"), "wb") as f:
        pickle.dump(data, f)
    with open(os.path.join(hand, "right_hand_shape.pkl"), "wb") as f:
        pickle.dump({"hand_shape": torch.tensor(0.5 * rng.standard_normal(10))}, f)
    n = frames if object_frames is None else object_frames
    M = np.tile(np.eye(4), (n, 1, 1))
    M[:, 2, 3] = 0.03 + 0.002 * np.arange(n)  # lifted with the hand
    np.save(os.path.join(poses, "tool_007.npy"), M)
    np.save(os.path.join(poses, "target_008.npy"), np.tile(np.eye(4), (n, 1, 1)))


sequence("20231104_001", T)
sequence("bad_shape", T, pose_size=45)
sequence("no_trans", T, drop="hand_trans")
sequence("short_object", T, object_frames=T - 3)
models = os.path.join(out, "Object_Models")
os.makedirs(models)
with open(os.path.join(models, "007_cm.obj"), "w") as f:  # a 6 cm cube, in centimetres
    for x in (-3, 3):
        for y in (-3, 3):
            for z in (-3, 3):
                f.write(f"v {x} {y} {z}\n")
    for face in ([1, 2, 4, 3], [5, 7, 8, 6], [1, 5, 6, 2], [3, 4, 8, 7], [1, 3, 7, 5], [2, 6, 8, 4]):
        f.write("f " + " ".join(f"{i}/{i}" for i in face) + "\n")
