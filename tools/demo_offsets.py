#!/usr/bin/python3
"""What the successful demonstrations change about their references: per hand DoF, the mean of
(PD target - reference's next frame) from a frame on (default 50: after the default benchmark's
approach and closing), over the successful demonstrations; and per demonstration how far the
wrist's target and the wrist itself sit from the reference's.

  /usr/bin/python3 tools/demo_offsets.py DEMONSTRATIONS.h5 REFERENCES.h5 [--from 50]
      [--write OUT.h5 --scale 1.0 --ramp 30 50 --splits S0,S1,S2,S3 [--wrist]]

--write makes a demonstrations file whose targets are each reference of those splits plus the mean
finger offset (times --scale), ramped in linearly from frame --ramp A to B (the wrist's too with
--wrist, else the wrist untouched):
`dextrack eval CONFIG eval.controller=demonstration eval.demonstrations=OUT.h5` replays it open
loop, which asks whether a constant squeeze is what the demonstrations add.
"""
import argparse
import sys

import h5py
import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("demonstrations")
    p.add_argument("references")
    p.add_argument("--from", dest="start", type=int, default=50)
    p.add_argument("--write")
    p.add_argument("--scale", type=float, default=1.0)
    p.add_argument("--ramp", type=int, nargs=2, default=[30, 50])
    p.add_argument("--splits", default="S0,S1,S2,S3")
    p.add_argument("--wrist", action="store_true", help="offset the wrist DoFs by their mean too")
    a = p.parse_args()
    try:
        demo_file = h5py.File(a.demonstrations, "r")
        refs = h5py.File(a.references, "r")["sequences"]
    except (OSError, KeyError) as e:
        sys.exit(f"error: {e}")
    names = [n.decode() for n in demo_file.attrs["dof_names"]]
    demos = demo_file["demonstrations"]
    offsets = []
    print(f"{'demonstration':32s} ok  wrist target off (cm)  wrist off (cm)  |finger target off| (rad), means from frame {a.start}")
    for k in demos:
        d = demos[k]
        if k not in refs:
            sys.exit(f"error: {a.references} has no reference '{k}' (demonstrated in {a.demonstrations})")
        ref = refs[k]["hand_qpos"][:]
        targets, qpos = d["targets"][:], d["hand_qpos"][:]
        n = min(len(targets), len(ref) - 1)
        if n <= a.start:
            continue
        off = targets[a.start:n] - ref[a.start + 1:n + 1]
        reached = qpos[a.start:n] - ref[a.start:n]
        ok = d.attrs["success"] > 0.5
        print(f"{k[:32]:32s} {'yes' if ok else 'no ':3s} {100 * np.linalg.norm(off[:, :3], axis=1).mean():22.1f} "
              f"{100 * np.linalg.norm(reached[:, :3], axis=1).mean():15.1f} {np.abs(off[:, 6:]).mean():26.2f}")
        if ok:
            offsets.append(off.mean(0))
    if not offsets:
        sys.exit("error: no successful demonstration")
    offsets = np.array(offsets)
    print(f"\nmean PD target - reference over the {len(offsets)} successful demonstrations, from frame {a.start}")
    print(f"{'dof':10s} {'mean':>8s} {'std':>8s} {'share > 0':>10s}")
    for j, name in enumerate(names):
        print(f"{name:10s} {offsets[:, j].mean():+8.3f} {offsets[:, j].std():8.3f} {(offsets[:, j] > 0).mean():10.2f}")
    mean = offsets.mean(0)
    print("\nas the residual's baseline offset (configs, or a command-line override):")
    print("env.action.grasp_offset=[" + ", ".join(f"{v:.4f}" for v in mean) + "]")
    if not a.write:
        return
    squeeze = mean * a.scale
    if not a.wrist:
        squeeze[:6] = 0  # the wrist DoFs come first
    splits = set(a.splits.split(","))
    r0, r1 = a.ramp
    written = 0
    with h5py.File(a.write, "w", libver=("v110", "v110")) as f:
        for key, value in demo_file.attrs.items():
            f.attrs[key] = value
        out = f.create_group("demonstrations")
        for k in refs:
            s = refs[k]
            if s.attrs["split"].decode() not in splits:
                continue
            q = s["hand_qpos"][:]
            rows = len(q) - 1
            ramp = np.clip((np.arange(1, rows + 1) - r0) / max(1, r1 - r0), 0, 1)[:, None]
            g = out.create_group(k)
            for attr in ("episode_reward", "success", "T_err_m", "R_err_rad"):
                g.attrs[attr] = 0.0
            g["targets"] = q[1:] + ramp * squeeze[None, :]
            g["actions"] = np.zeros((rows, q.shape[1]))
            g["rewards"] = np.zeros(rows)
            g["dones"] = np.zeros(rows)
            g["hand_qpos"] = q[:rows]
            g["object_pose"] = np.concatenate([s["object_pos"][:rows], s["object_quat"][:rows]], 1)
            written += 1
    print(f"\nwrote {a.write}: {written} references of {a.splits} with the {'hand' if a.wrist else 'finger'} offset x {a.scale}, ramped in over frames {r0}-{r1}")


if __name__ == "__main__":
    main()
