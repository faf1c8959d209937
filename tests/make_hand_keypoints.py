# Writes a small keypoint array (T x 21 x 3): an open right hand, palm down, rising. For the CLI test.
import sys
import numpy as np
# An open right hand, palm down above the origin, moving up: 21 keypoints (manopth order).
T = 90
base = np.zeros((21, 3))
base[0] = [0, -0.09, 0.12]
for f, (dx, length) in enumerate([(-0.035, 0.08), (-0.02, 0.17), (0.0, 0.18), (0.02, 0.17), (0.04, 0.14)]):
    for j in range(4):
        base[1 + 4 * f + j] = [dx * (1 + 0.1 * j), -0.09 + (j + 1) * length / 4, 0.12]
k = np.stack([base + [0, 0, 0.001 * t] for t in range(T)])
np.save(sys.argv[1], k)
