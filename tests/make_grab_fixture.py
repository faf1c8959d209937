# Writes, for the importer test, a small random MANO-layout model (tests/mano_fixture.py) and a GRAB-layout
# sequence npz (every key a 0-d object array, as GRAB's). Usage: make_grab_fixture.py DIR
import os
import pickle
import sys

import numpy as np

import mano_fixture

out = sys.argv[1]
rng = np.random.default_rng(0)
v = mano_fixture.write_model(out, rng)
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
