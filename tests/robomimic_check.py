#!/usr/bin/env python3
"""Checks a file of `dextrack export-demos --format robomimic` against robomimic's dataset layout,
with h5py: data/ with total and env_args (JSON), data/demo_<i>/ with num_samples, obs/ and
next_obs/ (the same keys, one row per sample), actions (N, A), rewards (N,), dones (N,) ending in 1;
mask/<filter> naming existing demos; total the sum of num_samples.
Usage: robomimic_check.py FILE [EXPECTED_DEMOS]"""
import json
import sys

import h5py
import numpy as np


def main(path, expected=None):
    with h5py.File(path, "r") as f:
        data = f["data"]
        env_args = json.loads(data.attrs["env_args"])
        assert env_args["env_name"] and "env_kwargs" in env_args, env_args
        demos = sorted(data.keys(), key=lambda k: int(k.split("_")[1]))
        assert demos and all(k.startswith("demo_") for k in demos), demos
        if expected is not None:
            assert len(demos) == int(expected), f"{len(demos)} demos, expected {expected}"
        total, keys, action_dim = 0, None, None
        for name in demos:
            d = data[name]
            n = int(d.attrs["num_samples"])
            total += n
            assert set(d["obs"].keys()) == set(d["next_obs"].keys()), name
            keys = keys or set(d["obs"].keys())
            assert set(d["obs"].keys()) == keys, f"{name}: other obs keys"
            for k in keys:
                assert d["obs"][k].shape[0] == n and d["next_obs"][k].shape[0] == n, (name, k)
            # next_obs is obs one step on
            for k in keys:
                assert np.array_equal(d["obs"][k][1:], d["next_obs"][k][:-1]), (name, k)
            action_dim = action_dim or d["actions"].shape[1]
            assert d["actions"].shape == (n, action_dim), (name, d["actions"].shape)
            assert d["rewards"].shape == (n,) and d["dones"].shape == (n,), name
            dones = d["dones"][()]
            assert dones[-1] == 1 and set(np.unique(dones)) <= {0.0, 1.0}, name
            assert np.isfinite(d["actions"][()]).all() and np.isfinite(d["rewards"][()]).all(), name
        assert int(data.attrs["total"]) == total, (data.attrs["total"], total)
        for split in f["mask"]:
            for demo in f["mask"][split][()]:
                assert demo.decode() in data, f"mask/{split} names {demo}"
        print(f"{path}: robomimic layout ok: {len(demos)} demos, {total} samples, {len(keys)} obs keys, "
              f"action dim {action_dim}, masks {', '.join(f['mask'].keys())}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
