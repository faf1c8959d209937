# Writes, for the importer test, a small random MANO-layout model (numpy only) and a GRAB-layout
# sequence npz (every key a 0-d object array, as GRAB's). Usage: make_grab_fixture.py DIR
import os
import pickle
import sys

import numpy as np

out = sys.argv[1]
rng = np.random.default_rng(0)
# A plausible skeleton: 16 joints spread along +y (fingers), vertices around them.
J = np.zeros((16, 3))
for f in range(5):
    for j in range(3):
        J[1 + 3 * f + j] = [0.02 * (f - 2), 0.04 + 0.025 * j, 0.0]
v = np.repeat(J, 49, axis=0)[:778] + 0.005 * rng.standard_normal((778, 3))
regressor = np.zeros((16, 778))
for j in range(16):
    regressor[j, j * 48:(j + 1) * 48] = 1 / 48
weights = np.zeros((778, 16))
weights[np.arange(778), np.minimum(np.arange(778) // 49, 15)] = 1
parents = np.array([-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14])
model = {"v_template": v, "shapedirs": 0.001 * rng.standard_normal((778, 3, 10)),
         "posedirs": 0.001 * rng.standard_normal((778, 3, 135)), "J_regressor": regressor, "weights": weights,
         "kintree_table": np.stack([parents, np.arange(16)]), "hands_components": rng.standard_normal((45, 45)) * 0.1,
         "hands_mean": np.zeros(45), "f": np.zeros((1538, 3), dtype=np.int64)}
with open(os.path.join(out, "MANO_RIGHT.pkl"), "wb") as f:
    pickle.dump(model, f)
T = 20
rhand = {"params": {"global_orient": 0.1 * rng.standard_normal((T, 3)), "hand_pose": 0.3 * rng.standard_normal((T, 24)),
                    "transl": np.tile([0.0, -0.05, 0.15], (T, 1)) + 0.001 * np.arange(T)[:, None]}}
obj = {"params": {"global_orient": np.zeros((T, 3)), "transl": np.tile([0.0, 0.0, 0.03], (T, 1))},
       "object_mesh": "tools/object_meshes/contact_meshes/cube.ply"}
np.savez(os.path.join(out, "cube_lift_1.npz"), framerate=np.array(120.0), n_frames=np.array(T),
         n_comps=np.array(24), rhand=np.array(rhand, dtype=object), object=np.array(obj, dtype=object),
         obj_name=np.array("cube", dtype=object))
bad = dict(rhand)
bad_r = {"params": {"global_orient": rhand["params"]["global_orient"], "hand_pose": rhand["params"]["hand_pose"][:, :10],
                    "transl": rhand["params"]["transl"]}}
np.savez(os.path.join(out, "bad_shape.npz"), framerate=np.array(120.0), n_comps=np.array(24),
         rhand=np.array(bad_r, dtype=object), object=np.array(obj, dtype=object))
np.savez(os.path.join(out, "no_object.npz"), framerate=np.array(120.0), n_comps=np.array(24),
         rhand=np.array(rhand, dtype=object))
with open(os.path.join(out, "not_mano.pkl"), "wb") as f:
    pickle.dump({"v_template": v}, f)
