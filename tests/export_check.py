#!/usr/bin/env python3
"""Checks an exported policy outside dextrack, as its user's program would: policy.pt opens with
torch.jit.load and reproduces dextrack's actions on the recorded observations; policy.json's
slices tile the observation, and what they say holds on the recorded rows. With a checkpoint, its
learner payload (inside the host's envelope) opens with torch.jit.load too.
Usage: export_check.py EXPORT_DIR [CHECKPOINT]"""
import io
import json
import struct
import sys

import h5py
import numpy as np
import torch


def checkpoint_payload(path):
    """The learner's bytes of a checkpoint: magic, u64 length + JSON, u64 length + bytes, u64 FNV-1a."""
    data = open(path, "rb").read()
    magic = b"DEXTRACK-CHECKPOINT 1\n"
    assert data.startswith(magic), f"{path}: not a dextrack checkpoint"
    at = len(magic)
    (json_size,) = struct.unpack_from("<Q", data, at)
    meta = json.loads(data[at + 8:at + 8 + json_size])
    at += 8 + json_size
    (size,) = struct.unpack_from("<Q", data, at)
    return meta, data[at + 8:at + 8 + size]


def main(directory, checkpoint=None):
    spec = json.load(open(f"{directory}/policy.json"))
    module = torch.jit.load(f"{directory}/{spec['policy']}")
    with h5py.File(f"{directory}/{spec['check']['file']}", "r") as f:
        observations = f["observations"][()]
        actions = f["actions"][()]
        for name in ("observations", "actions"):
            assert f[name].attrs["description"] and f[name].attrs["units"], f"{name} lacks description/units"
    observation, action = spec["observation"], spec["action"]
    assert observations.shape == (spec["check"]["samples"], observation["size"]), observations.shape
    assert actions.shape == (spec["check"]["samples"], action["size"]), actions.shape
    assert module.observation_dim == observation["size"] and module.action_dim == action["size"]

    ours = module(torch.from_numpy(observations)).numpy()
    error = float(np.abs(ours - actions).max())
    assert error < 1e-5, f"policy.pt differs from dextrack's actions by {error}"
    assert np.abs(actions).max() > 1e-3, "the recorded actions are all zero: the check checks nothing"

    at, s = 0, {}
    for piece in observation["slices"]:
        assert piece["offset"] == at, f"slice {piece['name']} starts at {piece['offset']}, expected {at}"
        assert piece["meaning"] and piece["units"], piece
        at += piece["size"]
        s[piece["name"]] = observations[:, piece["offset"]:piece["offset"] + piece["size"]]
    assert at == observation["size"], f"slices cover {at} of {observation['size']}"
    assert np.allclose(s["delta_qpos"], s["next_reference_qpos"] - s["hand_qpos"], atol=1e-9)
    assert np.allclose(s["palm_euler"], s["hand_qpos"][:, 3:6])
    assert np.allclose(np.linalg.norm(s["object_quaternion"], axis=1), 1.0, atol=1e-6)
    D = action["size"]
    assert len(action["dof_names"]) == D and len(action["step"]) == D
    assert len(action["lower"]) == D and len(action["upper"]) == D
    if checkpoint:
        meta, payload = checkpoint_payload(checkpoint)
        archive = torch.jit.load(io.BytesIO(payload))
        names = {name for name, _ in archive.named_parameters(recurse=False)}
        names |= {name for name, _ in archive.named_buffers(recurse=False)}
        names |= {name for name, _ in archive.named_children()}
        assert "shape" in names and "optimizer" in names, f"{checkpoint}: payload holds {sorted(names)}"
        shape = archive.shape.tolist()
        assert shape[:2] == [observation["size"], action["size"]], shape
        print(f"{checkpoint}: the {meta['learner']} payload opens with torch.jit.load ({len(names)} entries)")
    print(f"policy.pt reproduces {len(actions)} actions (max error {error:.2e}); "
          f"{len(observation['slices'])} observation slices tile {at} values")


if __name__ == "__main__":
    main(*sys.argv[1:3])
