#!/usr/bin/python3
"""How far a rollout's object is turned from its reference at one frame (default 50: the end of the
approach and the closing of the default benchmark, before the motion), per object category: the
plain angle and the angle over the shape's symmetries (the rules of core/common/symmetry.cpp and
symmetry_of in core/scene/object_model.cpp, from the parts in the references file).

  /usr/bin/python3 tools/grasp_turn.py runs/benchmark/benchmark.h5 runs/benchmark/rollouts.h5 [frame]
"""
import collections
import itertools
import sys

import h5py
import numpy as np

SPHERE, BOX, CAPSULE, CYLINDER = 1, 2, 3, 4


def matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def angle(a, b):
    return np.arccos(np.clip((np.trace(a @ b.T) - 1) / 2, -1, 1))


def symmetry(parts):
    """('plain',) | ('full',) | ('axial', axis, ends_alike) | ('discrete', [turns]) in the object frame."""
    if len(parts) == 1:
        kind, size, rot = int(parts[0][0]), parts[0][1:4], matrix(parts[0][7:11])
        if kind == SPHERE:
            return ('full',)
        if kind in (CAPSULE, CYLINDER):
            return ('axial', rot[:, 2], True)
        if kind == BOX:
            turns = []
            for perm in itertools.permutations(range(3)):
                for signs in itertools.product((1, -1), repeat=3):
                    m = np.zeros((3, 3))
                    for i in range(3):
                        m[i, perm[i]] = signs[i]
                    if np.linalg.det(m) > 0 and all(abs(size[i] - size[perm[i]]) <= 1e-3 * max(size) for i in range(3)):
                        turns.append(rot @ m @ rot.T)
            return ('discrete', turns)
        return ('plain',)
    if any(int(p[0]) not in (SPHERE, CAPSULE, CYLINDER) for p in parts):
        return ('plain',)
    axial = [p for p in parts if int(p[0]) != SPHERE]
    if not axial:
        return ('plain',)
    a, c = matrix(axial[0][7:11])[:, 2], axial[0][4:7]
    for p in parts:
        off = p[4:7] - c
        if np.linalg.norm(off - off.dot(a) * a) > 1e-6:
            return ('plain',)
        if int(p[0]) != SPHERE and np.linalg.norm(np.cross(matrix(p[7:11])[:, 2], a)) > 1e-6:
            return ('plain',)
    return ('axial', a, False)


def symmetric_angle(a, b, s):
    if s[0] == 'full':
        return 0.0
    if s[0] == 'axial':
        c = (a @ s[1]).dot(b @ s[1])
        return np.arccos(np.clip(abs(c) if s[2] else c, -1, 1))
    if s[0] == 'discrete':
        return min(angle(a @ t, b) for t in s[1])
    return angle(a, b)


def main():
    refs, rollouts = h5py.File(sys.argv[1], 'r'), h5py.File(sys.argv[2], 'r')
    frame = int(sys.argv[3]) if len(sys.argv) > 3 else 50
    by = collections.defaultdict(list)
    for name, run in rollouts['sequences'].items():
        ref = refs['sequences'][name]
        if run['object_quat'].shape[0] <= frame:
            continue
        oid = ref.attrs['object_id']
        oid = oid.decode() if isinstance(oid, bytes) else oid
        s = symmetry(refs['objects'][oid]['parts'][:])
        a, b = matrix(run['object_quat'][frame]), matrix(ref['object_quat'][frame])
        v = (np.degrees(angle(a, b)), np.degrees(symmetric_angle(a, b, s)))
        by[name.split('_')[2]].append(v)
        by['all'].append(v)
    print('| category | sequences | plain angle: median (deg) | > 20° | over the shape\'s symmetries: median (deg) | > 20° |')
    print('|---|---|---|---|---|---|')
    for c in sorted(by, key=lambda k: (k == 'all', k)):
        v = np.array(by[c])
        print('| %s | %d | %.0f | %.0f %% | %.0f | %.0f %% |' % (c, len(v), np.median(v[:, 0]), 100 * np.mean(v[:, 0] > 20),
                                                            np.median(v[:, 1]), 100 * np.mean(v[:, 1] > 20)))


if __name__ == '__main__':
    main()
