#!/usr/bin/python3
"""The human-capture importers (tools/import_*.py) on files this test writes: joint orders refused
by their bones, resampling (slerp), units, up axis, table height, mesh objects with an offset,
pickled inputs, --append, and the ARCTIC and OakInk-V2 layouts. Run: importers_test.py SRC_DIR."""
import os
import pickle
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

SRC = os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(SRC, "tools"))
sys.path.insert(0, os.path.join(SRC, "tests"))
import human_refs  # noqa: E402
import mano  # noqa: E402
import mano_fixture  # noqa: E402


def run(tool, *args, ok=True):
    p = subprocess.run([sys.executable, os.path.join(SRC, "tools", tool), *map(str, args)], capture_output=True, text=True)
    if ok and p.returncode != 0:
        raise AssertionError(f"{tool} failed ({p.returncode}): {p.stderr}")
    return p


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def human_hand(T=60, seed=0):
    """A right hand in our keypoint order, palm down, fingers curling and opening, the wrist turning
    and moving: human bone lengths (human_refs.HUMAN_BONES), knuckles spread across the palm."""
    rng = np.random.default_rng(seed)
    bones = human_refs.HUMAN_BONES.reshape(5, 4)
    bases = [(-0.35, 0.2), (-0.02, 0.0), (0.0, 0.0), (0.02, 0.0), (0.04, 0.0)]  # thumb spread angle; x of the rest
    out = np.zeros((T, 21, 3))
    for t in range(T):
        curl = 0.6 * (0.5 - 0.5 * np.cos(2 * np.pi * t / T)) + 0.05 * rng.standard_normal()
        k = np.zeros((21, 3))
        for f in range(5):
            if f == 0:
                direction = np.array([-np.sin(0.9), np.cos(0.9), 0.0])
                k[1] = bones[0, 0] * direction
            else:
                x = [0.025, 0.003, -0.017, -0.035][f - 1]
                k[1 + 4 * f] = [x, np.sqrt(bones[f, 0] ** 2 - x ** 2), 0.0]
                direction = np.array([x * 0.3, 1.0, 0.0]) / np.linalg.norm([x * 0.3, 1.0, 0.0])
            angle = 0.0
            for j in range(1, 4):
                angle += curl * (0.6 if f == 0 else 1.0)
                d = direction * np.cos(angle) + np.array([0, 0, -np.sin(angle)])
                k[1 + 4 * f + j] = k[4 * f + j] + bones[f, j] * d
        out[t] = k @ rot_z(0.01 * t).T + [0.1, 0.002 * t, 0.15]
    return out


class JointOrder(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.hand = human_hand()
        np.save(os.path.join(self.dir, "mp.npy"), self.hand)
        to_mano = np.argsort(human_refs.JOINT_ORDERS["mano"][1])
        np.save(os.path.join(self.dir, "mano.npy"), self.hand[:, to_mano])

    def read(self, path, name):
        with h5py.File(path, "r") as f:
            return f[f"sequences/{name}/mano_keypoints"][()], f[f"sequences/{name}/object_pos"][()]

    def test_mano_order_as_mediapipe_is_refused_naming_mano(self):
        out = os.path.join(self.dir, "bad.h5")
        p = run("import_keypoints.py", os.path.join(self.dir, "mano.npy"), out, "--object", "box:0.03,0.03,0.03", ok=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("do not look like the 'mediapipe' joint order", p.stderr)
        self.assertIn("Pass --joint-order mano", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_mediapipe_order_as_mano_is_refused_naming_mediapipe(self):
        p = run("import_keypoints.py", os.path.join(self.dir, "mp.npy"), os.path.join(self.dir, "bad.h5"), "--object",
                "box:0.03,0.03,0.03", "--joint-order", "mano", ok=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("Pass --joint-order mediapipe", p.stderr)

    def test_both_orders_import_to_the_same_keypoints(self):
        a, b = os.path.join(self.dir, "a.h5"), os.path.join(self.dir, "b.h5")
        run("import_keypoints.py", os.path.join(self.dir, "mp.npy"), a, "--object", "box:0.03,0.03,0.03", "--name", "s")
        run("import_keypoints.py", os.path.join(self.dir, "mano.npy"), b, "--object", "box:0.03,0.03,0.03", "--name", "s",
            "--joint-order", "mano")
        np.testing.assert_allclose(self.read(a, "s")[0], self.read(b, "s")[0], atol=1e-12)
        np.testing.assert_allclose(self.read(a, "s")[0], self.hand, atol=1e-12)  # object at rest at the origin: no move

    def test_millimetres_without_units_are_refused(self):
        np.save(os.path.join(self.dir, "mm.npy"), self.hand * 1000)
        p = run("import_keypoints.py", os.path.join(self.dir, "mm.npy"), os.path.join(self.dir, "bad.h5"), "--object",
                "box:0.03,0.03,0.03", ok=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("pass --units mm", p.stderr)
        out = os.path.join(self.dir, "mm.h5")
        run("import_keypoints.py", os.path.join(self.dir, "mm.npy"), out, "--object", "box:0.03,0.03,0.03", "--units", "mm",
            "--name", "s")
        np.testing.assert_allclose(self.read(out, "s")[0], self.hand, atol=1e-9)

    def test_pickled_inputs(self):
        d = self.dir
        with open(os.path.join(d, "list.pkl"), "wb") as f:
            pickle.dump([frame for frame in self.hand], f)
        with open(os.path.join(d, "frames.pkl"), "wb") as f:
            pickle.dump({str(t): self.hand[t].reshape(-1) for t in range(len(self.hand))}, f)
        np.save(os.path.join(d, "dict.npy"), np.array({"joints": self.hand}, dtype=object), allow_pickle=True)
        for source, extra in (("list.pkl", []), ("frames.pkl", []), ("dict.npy", ["--key", "joints"])):
            out = os.path.join(d, source + ".h5")
            run("import_keypoints.py", os.path.join(d, source), out, "--object", "box:0.03,0.03,0.03", "--name", "s", *extra)
            np.testing.assert_allclose(self.read(out, "s")[0], self.hand, atol=1e-12)
        p = run("import_keypoints.py", os.path.join(d, "dict.npy"), os.path.join(d, "x.h5"), "--object", "box:0.03,0.03,0.03",
                ok=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no entry 'keypoints' (it has: joints); pick one with --key", p.stderr)

    def test_append_with_an_existing_name_is_refused_and_keeps_the_file(self):
        out = os.path.join(self.dir, "two.h5")
        run("import_keypoints.py", os.path.join(self.dir, "mp.npy"), out, "--object", "box:0.03,0.03,0.03", "--name", "s")
        before = read_bytes(out)
        p = run("import_keypoints.py", os.path.join(self.dir, "mp.npy"), out, "--object", "box:0.03,0.03,0.03", "--name", "s",
                "--append", ok=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("already holds a sequence 's'; give another --name", p.stderr)
        self.assertEqual(read_bytes(out), before)
        run("import_keypoints.py", os.path.join(self.dir, "mp.npy"), out, "--object", "box:0.03,0.03,0.03", "--name", "t",
            "--append")
        with h5py.File(out, "r") as f:
            self.assertEqual(sorted(f["sequences"]), ["s", "t"])


class SceneConventions(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()

    def test_resampling_30_to_60_fps_with_slerp(self):
        T, fps, rate = 31, 30.0, np.radians(120)  # the object turns 120 deg/s about z and rises 0.3 m/s
        hand = human_hand(T)
        times = np.arange(T) / fps
        poses = np.zeros((T, 7))
        poses[:, 2] = 0.03 + 0.3 * times
        poses[:, 3] = np.cos(rate * times / 2)
        poses[:, 6] = np.sin(rate * times / 2)
        np.save(os.path.join(self.dir, "k.npy"), hand)
        np.save(os.path.join(self.dir, "p.npy"), poses)
        out = os.path.join(self.dir, "r.h5")
        p = run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", "box:0.03,0.03,0.03", "--object-pose",
                os.path.join(self.dir, "p.npy"), "--input-fps", 30, "--fps", 60, "--name", "s", "--table-height", "keep",
                "--centre", "none")
        self.assertIn("resampled 31 frames at 30 fps to 61 at 60 fps", p.stdout)
        with h5py.File(out, "r") as f:
            self.assertEqual(f["sequences/s"].attrs["fps"], 60.0)
            q, pos, k = f["sequences/s/object_quat"][()], f["sequences/s/object_pos"][()], f["sequences/s/mano_keypoints"][()]
        new_times = np.arange(61) / 60.0
        self.assertEqual(q.shape, (61, 4))
        np.testing.assert_allclose(pos[:, 2], 0.03 + 0.3 * new_times, atol=1e-12)
        expected = np.stack([np.cos(rate * new_times / 2), 0 * new_times, 0 * new_times, np.sin(rate * new_times / 2)], axis=1)
        np.testing.assert_allclose(q, expected, atol=1e-12)  # slerp is exact at a constant rate (nlerp is not)
        np.testing.assert_allclose(k[::2], hand, atol=1e-12)
        np.testing.assert_allclose(k[1::2], 0.5 * (hand[:-1] + hand[1:]), atol=1e-12)

    def test_y_up_capture_on_a_raised_table_lands_on_ours(self):
        T = 20
        hand = human_hand(T)  # z up, object at the origin on a table at 0
        table, centre = 0.95, np.array([1.2, -0.4, 0.0])
        y_up = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # ours -> a y-up capture's frame
        capture = (hand + centre + [0, 0, table]) @ y_up.T
        poses = np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (T, 1))
        poses[:, :3] = (np.array([0, 0, 0.03 + table]) + centre) @ y_up.T
        poses[:, 3:] = human_refs.quat_wxyz(np.tile(y_up, (T, 1, 1)))  # the object's frame turns with the world
        np.save(os.path.join(self.dir, "k.npy"), capture)
        np.save(os.path.join(self.dir, "p.npy"), poses)
        out = os.path.join(self.dir, "y.h5")
        p = run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", "box:0.03,0.03,0.03", "--object-pose",
                os.path.join(self.dir, "p.npy"), "--up", "y", "--name", "s")
        self.assertIn("table at z = 0.950 m in the capture", p.stdout)
        with h5py.File(out, "r") as f:
            k, pos, q = (f[f"sequences/s/{n}"][()] for n in ("mano_keypoints", "object_pos", "object_quat"))
        np.testing.assert_allclose(k, hand, atol=1e-9)
        np.testing.assert_allclose(pos, np.tile([0, 0, 0.03], (T, 1)), atol=1e-9)
        np.testing.assert_allclose(np.abs(q[:, 0]), 1.0, atol=1e-9)

    def test_up_axis_found_from_the_resting_object(self):
        T, table, centre = 40, 0.95, np.array([1.2, -0.4, 0.0])
        lift = 0.2 * np.clip(np.linspace(-0.5, 1.5, T), 0, 1)
        y_up = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # ours -> a y-up capture's frame
        np.save(os.path.join(self.dir, "p.npy"), np.hstack([  # a box resting on the table, then lifted 20 cm
            (np.array([0, 0, 0.03 + table]) + centre + lift[:, None] * [0, 0, 1]) @ y_up.T,
            human_refs.quat_wxyz(np.tile(y_up, (T, 1, 1)))]))
        out = os.path.join(self.dir, "auto.h5")

        def capture(offset):  # z up: the hand palm down at `offset` from the box, lifted with it
            hand = human_hand(T) + offset
            hand[:, :, 2] += lift[:, None]
            np.save(os.path.join(self.dir, "k.npy"), (hand + centre + [0, 0, table]) @ y_up.T)
            return hand

        def run_auto(obj="box:0.02,0.03,0.03"):
            return run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", obj, "--object-pose",
                       os.path.join(self.dir, "p.npy"), "--up", "auto", "--name", "s", ok=False)

        # Over the box, the hand spread across it both ways: only the true up axis fits.
        hand = capture([-0.05, -0.12, 0.0])
        p = run_auto()
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("up axis: y", p.stdout)
        with h5py.File(out, "r") as f:
            k = f["sequences/s/mano_keypoints"][()]
        np.testing.assert_allclose(k, hand, atol=1e-9)
        # Off to one side of it, the hand is as consistent with a wall as with a table: refused, naming
        # both axes, not guessed; a hand-only capture has no table to find at all.
        capture([0.0, -0.08, 0.05])
        p = run_auto()
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("y and", p.stderr + p.stdout)
        self.assertIn("give --up", p.stderr)
        p = run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", "none", "--up", "auto", ok=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("give --up", p.stderr)

    def test_mesh_object_with_an_offset(self):
        obj = os.path.join(self.dir, "cube.obj")
        with open(obj, "w") as f:  # a 4 cm cube in millimetres, its origin at a corner
            for x in (0, 40):
                for y in (0, 40):
                    for z in (0, 40):
                        f.write(f"v {x} {y} {z}\n")
            for face in ([1, 2, 4, 3], [5, 7, 8, 6], [1, 5, 6, 2], [3, 4, 8, 7], [1, 3, 7, 5], [2, 6, 8, 4]):
                f.write("f " + " ".join(map(str, face)) + "\n")
        hand = human_hand(10)
        np.save(os.path.join(self.dir, "k.npy"), hand)
        poses = np.tile([0.3, 0.1, 0.5, 1.0, 0, 0, 0], (10, 1))
        np.save(os.path.join(self.dir, "p.npy"), poses)
        out = os.path.join(self.dir, "m.h5")
        run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", f"mesh:{obj}", "--mesh-units", "mm",
            "--object-offset=-0.02,-0.02,-0.02", "--object-pose", os.path.join(self.dir, "p.npy"), "--name", "s")
        with h5py.File(out, "r") as f:
            v = f["objects/s_object/mesh_vertices"][()]
            self.assertEqual(f["objects/s_object"].attrs["category"].decode(), "cube")
            self.assertEqual(f["objects/s_object/parts"].shape, (0, 11))
            pos, k = f["sequences/s/object_pos"][()], f["sequences/s/mano_keypoints"][()]
        np.testing.assert_allclose(v.min(axis=0), [-0.02] * 3, atol=1e-12)  # centred by the offset
        np.testing.assert_allclose(pos[0], [0, 0, 0.02], atol=1e-12)  # its lowest point on our table
        np.testing.assert_allclose(k - k[0, 0], hand - hand[0, 0], atol=1e-12)

    def test_no_object(self):
        hand = human_hand(10) + np.array([0.4, -0.2, 0.9])
        np.save(os.path.join(self.dir, "k.npy"), hand)
        out = os.path.join(self.dir, "n.h5")
        p = run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", "none", "--name", "s")
        self.assertIn("no object", p.stdout)
        with h5py.File(out, "r") as f:
            o = f["objects/s_object"]
            self.assertEqual(o.attrs["category"].decode(), "none")
            self.assertEqual(o["parts"].shape, (0, 11))
            self.assertNotIn("mesh_vertices", o)
            k = f["sequences/s/mano_keypoints"][()]
        self.assertAlmostEqual(float(k[:, :, 2].min()), 0.02, places=12)  # the hand's lowest point 2 cm up
        np.testing.assert_allclose(k[0, 0, :2], [0, 0], atol=1e-12)  # the wrist starts above the table's centre
        np.testing.assert_allclose(k - k[0, 0], hand - hand[0, 0], atol=1e-12)
        np.save(os.path.join(self.dir, "p.npy"), np.tile([0, 0, 0, 1.0, 0, 0, 0], (10, 1)))
        p = run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", "none", "--object-pose",
                os.path.join(self.dir, "p.npy"), ok=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("--object none", p.stderr)
        p = run("import_keypoints.py", os.path.join(self.dir, "k.npy"), out, "--object", "none:1", ok=False)
        self.assertIn("takes no sizes", p.stderr)


def write_obj(path, half, scale):
    with open(path, "w") as f:
        for x in (-half, half):
            for y in (-half, half):
                for z in (-half, half):
                    f.write(f"v {x * scale} {y * scale} {z * scale}\n")
        for face in ([1, 2, 4, 3], [5, 7, 8, 6], [1, 5, 6, 2], [3, 4, 8, 7], [1, 3, 7, 5], [2, 6, 8, 4]):
            f.write("f " + " ".join(map(str, face)) + "\n")


class Datasets(unittest.TestCase):
    """ARCTIC and OakInk-V2 folders as their documented layouts (shared/reference/datasets.md)."""

    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.rng = np.random.default_rng(2)
        mano_fixture.write_model(self.dir, self.rng)
        self.mano = os.path.join(self.dir, "MANO_RIGHT.pkl")
        self.model = mano.load(self.mano)

    def arctic(self, T=16, object_rows=None, hands=None):
        seqs = os.path.join(self.dir, "arctic", "raw_seqs", "s01")
        meta = os.path.join(self.dir, "arctic", "meta", "object_vtemplates", "box")
        os.makedirs(seqs, exist_ok=True)
        os.makedirs(meta, exist_ok=True)
        hand = lambda: {"rot": 0.1 * self.rng.standard_normal((T, 3)), "pose": 0.2 * self.rng.standard_normal((T, 45)),
                        "trans": np.tile([0.1, 0.6, 0.9], (T, 1)) + 0.002 * np.arange(T)[:, None],
                        "shape": 0.3 * self.rng.standard_normal(10), "fitting_err": np.zeros(T)}
        hands = hands if hands is not None else {"right": hand(), "left": hand()}
        np.save(os.path.join(seqs, "box_grab_01.mano.npy"), np.array(hands, dtype=object), allow_pickle=True)
        obj = np.zeros((object_rows or T, 7))
        obj[:, 0] = 0.3  # articulation: the top part only
        obj[:, 3] = np.linspace(0, 0.5, len(obj))  # axis-angle about z
        obj[:, 4:7] = [150.0, 620.0, 880.0]  # mm: resting on a table at 0.85 m (bottom half 30 mm)
        np.save(os.path.join(seqs, "box_grab_01.object.npy"), obj)
        write_obj(os.path.join(meta, "bottom.obj"), 30, 1.0)
        write_obj(os.path.join(meta, "top.obj"), 30, 1.0)
        return hands, obj

    def test_arctic(self):
        hands, obj = self.arctic()
        out = os.path.join(self.dir, "arctic.h5")
        p = run("import_arctic.py", os.path.join(self.dir, "arctic"), "s01", "box_grab_01", out, "--mano", self.mano,
                "--split", "S0")
        self.assertIn("ARCTIC is bimanual: importing the right hand", p.stdout)
        self.assertIn("resampled 16 frames at 30 fps to 31 at 60 fps", p.stdout)
        self.assertIn("table at z = 0.850 m", p.stdout)
        self.assertIn("sequence 'arctic_s01_box_grab_01' (31 frames, object arctic_box)", p.stdout)
        with h5py.File(out, "r") as f:
            s = f["sequences/arctic_s01_box_grab_01"]
            k, pos, q = s["mano_keypoints"][()], s["object_pos"][()], s["object_quat"][()]
            v = f["objects/arctic_s01_box_grab_01_object/mesh_vertices"][()]
        np.testing.assert_allclose(v.max(axis=0), [0.03] * 3, atol=1e-12)  # mm -> m
        np.testing.assert_allclose(pos[0], [0, 0, 0.03], atol=1e-9)  # on our table, centred
        np.testing.assert_allclose(2 * np.arctan2(q[-1, 3], q[-1, 0]), 0.5, atol=1e-9)  # axis-angle about z
        r = hands["right"]
        first = mano.keypoints(self.model, r["rot"][0], r["pose"][0], r["trans"][0], betas=r["shape"], pca=False,
                               flat_hand_mean=False)  # smplx's layer: the mean pose added, trans added
        np.testing.assert_allclose(k[0], first - [0.15, 0.62, 0.85], atol=1e-9)

    def test_arctic_refusals(self):
        self.arctic(object_rows=12)
        out = os.path.join(self.dir, "bad.h5")
        p = run("import_arctic.py", os.path.join(self.dir, "arctic"), "s01", "box_grab_01", out, "--mano", self.mano, ok=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("box_grab_01.object.npy: expected shape (16, 7)", p.stderr)
        self.arctic(hands={"left": {}})
        p = run("import_arctic.py", os.path.join(self.dir, "arctic"), "s01", "box_grab_01", out, "--mano", self.mano, ok=False)
        self.assertIn("expected a dict with 'right'", p.stderr)
        p = run("import_arctic.py", os.path.join(self.dir, "arctic"), "s02", "box_grab_01", out, "--mano", self.mano, ok=False)
        self.assertIn("no such file (ARCTIC layout", p.stderr)
        self.assertFalse(os.path.exists(out))

    def oakink2(self, T=24):
        root = os.path.join(self.dir, "oakink2")
        os.makedirs(os.path.join(root, "anno_preview"), exist_ok=True)
        for obj in ("O01", "O02"):
            os.makedirs(os.path.join(root, "object_raw", "align_ds", obj), exist_ok=True)
            write_obj(os.path.join(root, "object_raw", "align_ds", obj, "model.obj"), 0.025, 1.0)
        fids = list(range(100, 100 + T))
        quat = lambda: np.concatenate([np.ones((16, 1)), 0.1 * self.rng.standard_normal((16, 3))], axis=1)
        raw = {}
        for t, fid in enumerate(fids):
            q = quat()
            q /= np.linalg.norm(q, axis=1, keepdims=True)
            raw[fid] = {"rh__pose_coeffs": q[None], "rh__tsl": np.array([[0.2, 0.1, 0.8 + 0.001 * t]]),
                        "rh__betas": np.zeros((1, 10)), "lh__pose_coeffs": quat()[None], "lh__tsl": np.zeros((1, 3)),
                        "lh__betas": np.zeros((1, 10))}
        transf = {}
        for obj, x in (("O01", 0.25), ("O02", -0.3)):
            transf[obj] = {}
            for t, fid in enumerate(fids):
                m = np.eye(4)
                m[:3, 3] = [x, 0.1, 0.725 + 0.002 * t]
                transf[obj][fid] = m
        data = {"mocap_frame_id_list": fids, "obj_list": ["O01", "O02"], "obj_transf": transf, "raw_mano": raw}
        with open(os.path.join(root, "anno_preview", "scene_01__A001++seq__0001.pkl"), "wb") as f:
            pickle.dump(data, f)
        return root, data

    def test_oakink2(self):
        root, data = self.oakink2()
        out = os.path.join(self.dir, "oak.h5")
        p = run("import_oakink2.py", root, "scene_01__A001++seq__0001", out, "--mano", self.mano, ok=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("the sequence has 2 objects (O01, O02); pick one with --object-id", p.stderr)
        p = run("import_oakink2.py", root, "scene_01__A001++seq__0001", out, "--mano", self.mano, "--object-id", "O01")
        self.assertIn("OakInk-V2 is bimanual: importing the right hand", p.stdout)
        self.assertIn("resampled 24 frames at 120 fps to 12 at 60 fps", p.stdout)
        self.assertIn("table at z = 0.700 m", p.stdout)
        with h5py.File(out, "r") as f:
            s = f["sequences/oakink2_scene_01__A001++seq__0001"]
            k, pos = s["mano_keypoints"][()], s["object_pos"][()]
        # manotorch with center_idx 0: tsl is the wrist's position
        np.testing.assert_allclose(k[:, 0] - pos, [[0.2 - 0.25, 0.0, 0.075 - 0.001 * t] for t in range(0, 24, 2)],
                                   atol=1e-9)
        np.testing.assert_allclose(pos[-1], [0, 0, 0.025 + 0.044], atol=1e-9)


if __name__ == "__main__":
    unittest.main(verbosity=1)
