"""A small random MANO-layout model (numpy only) for the importer tests: a plausible skeleton of
16 joints spread along +y (fingers), 778 vertices around them, LBS weights to the nearest joint."""
import os
import pickle

import numpy as np


def write_model(out, rng):
    """Writes out/MANO_RIGHT.pkl; returns its vertex template (for a not-MANO file)."""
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
    return v
