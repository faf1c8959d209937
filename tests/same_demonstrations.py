#!/usr/bin/python3
"""Exit 0 when two demonstration files hold the same demonstrations (every dataset bit for bit;
wall-clock attributes aside). Usage: same_demonstrations.py A.h5 B.h5"""
import sys

import h5py
import numpy as np

a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
names = sorted(a["demonstrations"]), sorted(b["demonstrations"])
if names[0] != names[1]:
    sys.exit(f"different sequences: {names[0]} vs {names[1]}")
for name in names[0]:
    ga, gb = a["demonstrations"][name], b["demonstrations"][name]
    for key in ("hand_qpos", "object_pose", "targets", "actions", "rewards"):
        if not np.array_equal(ga[key][()], gb[key][()]):
            sys.exit(f"{name}/{key} differs")
print(f"same demonstrations: {len(names[0])} sequences")
