#!/usr/bin/python3
"""Publishes object poses as dextrack.perception.udp datagrams, the way an external estimator
(FoundationPose, a motion-capture bridge) would: to check a deployment's perception link, or to
drive a bench test without a camera. Standard library only (h5py for --reference).

  /usr/bin/python3 tools/send_poses.py --port 5005 --pose 0.1,0,0.05,1,0,0,0 --rate 30 --count 300
  /usr/bin/python3 tools/send_poses.py --port 5005 --reference refs.h5 --sequence NAME --noise 0.005

Datagram (88 bytes, little-endian): "DTPO", u16 version 1, u16 flags (bit 0: valid), u64 sequence,
f64 age_s (how long before sending the image was taken), f64[7] pose (x y z m, qw qx qy qz),
f64 confidence.
"""
import argparse
import random
import socket
import struct
import sys
import time

FORMAT = "<4sHHQd7dd"
assert struct.calcsize(FORMAT) == 88


def datagram(sequence, pose, age=0.0, valid=True, confidence=1.0):
    return struct.pack(FORMAT, b"DTPO", 1, 1 if valid else 0, sequence, age, *pose, confidence)


def reference_poses(path, name):
    import h5py  # Debian python3-h5py

    with h5py.File(path, "r") as f:
        groups = f["sequences"] if "sequences" in f else f
        if name not in groups:
            sys.exit(f"send_poses: {path}: no sequence '{name}' (it has: {', '.join(list(groups)[:8])} ...)")
        g = groups[name]
        return [list(p) + list(q) for p, q in zip(g["object_pos"][()], g["object_quat"][()])]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--pose", help="a fixed pose x,y,z,qw,qx,qy,qz")
    parser.add_argument("--reference", help="a reference file: send its object trajectory")
    parser.add_argument("--sequence", help="which sequence of --reference")
    parser.add_argument("--rate", type=float, default=30.0, help="datagrams per second (0: as fast as possible)")
    parser.add_argument("--count", type=int, default=0, help="how many (0: the whole trajectory, or 1 fixed pose)")
    parser.add_argument("--age", type=float, default=0.03, help="the estimator's latency to report (s)")
    parser.add_argument("--noise", type=float, default=0.0, help="Gaussian position noise to add (m)")
    parser.add_argument("--first-sequence", type=int, default=1)
    args = parser.parse_args()
    if bool(args.pose) == bool(args.reference):
        sys.exit("send_poses: give --pose or --reference (with --sequence)")
    if args.pose:
        pose = [float(v) for v in args.pose.split(",")]
        if len(pose) != 7:
            sys.exit(f"send_poses: --pose needs 7 numbers, got {len(pose)}")
        poses = [pose] * max(1, args.count)
    else:
        poses = reference_poses(args.reference, args.sequence)
        if args.count:
            poses = poses[: args.count]
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for i, pose in enumerate(poses):
        noisy = [v + (random.gauss(0, args.noise) if k < 3 else 0.0) for k, v in enumerate(pose)]
        out.sendto(datagram(args.first_sequence + i, noisy, args.age), (args.host, args.port))
        if args.rate > 0:
            time.sleep(1.0 / args.rate)
    print(f"sent {len(poses)} poses to {args.host}:{args.port}")


if __name__ == "__main__":
    main()
