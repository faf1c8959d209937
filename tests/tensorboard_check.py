#!/usr/bin/env python3
"""An independent reader of TensorBoard's event files (TFRecord framing, masked CRC-32C, the
tensorflow.Event protobuf decoded field by field), checked against train.csv: every curve
TensorBoard would show holds the csv's numbers at the csv's steps.
Usage: tensorboard_check.py RUN_DIR"""
import csv
import math
import struct
import sys


def crc32c(data):  # bit by bit: nothing shared with the writer's table
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


def masked(crc):
    return ((((crc >> 15) | (crc << 17)) & 0xFFFFFFFF) + 0xA282EAD8) & 0xFFFFFFFF


def records(data):
    at = 0
    while at < len(data):
        header = data[at:at + 8]
        (length,) = struct.unpack("<Q", header)
        (crc,) = struct.unpack_from("<I", data, at + 8)
        assert crc == masked(crc32c(header)), f"record at byte {at}: length checksum"
        body = data[at + 12:at + 12 + length]
        (crc,) = struct.unpack_from("<I", data, at + 12 + length)
        assert crc == masked(crc32c(body)), f"record at byte {at}: data checksum"
        yield body
        at += 16 + length


def fields(message):
    """(field number, wire type, value) of a protobuf message."""
    at = 0

    def varint():
        nonlocal at
        shift = value = 0
        while True:
            b = message[at]
            at += 1
            value |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                return value

    while at < len(message):
        key = varint()
        number, wire = key >> 3, key & 7
        if wire == 0:
            yield number, wire, varint()
        elif wire == 1:
            yield number, wire, message[at:at + 8]
            at += 8
        elif wire == 2:
            n = varint()
            yield number, wire, message[at:at + n]
            at += n
        elif wire == 5:
            yield number, wire, message[at:at + 4]
            at += 4
        else:
            raise AssertionError(f"wire type {wire}")


def scalars(path):
    out, version = {}, None
    for body in records(open(path, "rb").read()):
        step, summary = 0, None
        for number, wire, value in fields(body):
            if number == 2 and wire == 0:
                step = value
            elif number == 3 and wire == 2:
                version = value.decode()
            elif number == 5 and wire == 2:
                summary = value
        if summary is None:
            continue
        for number, _, value in fields(summary):
            assert number == 1
            tag, simple = None, None
            for n, w, v in fields(value):
                if n == 1:
                    tag = v.decode()
                elif n == 2 and w == 5:
                    (simple,) = struct.unpack("<f", v)
            out.setdefault(tag, []).append((step, simple))
    return version, out


def main(run):
    version, curves = scalars(f"{run}/events.out.tfevents.dextrack")
    assert version == "brain.Event:2", version
    rows = list(csv.DictReader(open(f"{run}/train.csv")))
    for column, tag in (("mean_reward", "rollout/reward_per_step"), ("policy_loss", "loss/policy"),
                        ("learning_rate", "train/learning_rate"), ("sigma", "train/sigma"),
                        ("transitions_per_s", "throughput/transitions_per_s"), ("val_success", "validation/success")):
        expected = [(int(r["transitions"]), float(r[column])) for r in rows if math.isfinite(float(r[column]))]
        got = curves.get(tag, [])
        assert [s for s, _ in got] == [s for s, _ in expected], f"{tag}: steps {got} vs {expected}"
        for (_, a), (_, b) in zip(got, expected):
            assert math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-6), f"{tag}: {a} vs {b}"
    for r in rows:
        assert r["dextrack"] and r["seed"] and "dextrack.learner.ppo_il@" in r["plugins"], r
    print(f"{len(curves)} TensorBoard curves match train.csv's {len(rows)} rows ({', '.join(sorted(curves)[:4])}, ...)")


if __name__ == "__main__":
    main(sys.argv[1])
