"""Writing dextrack human references (docs/reference-format.md: hand "mano") from Python, shared by
the importers: the keypoint orders datasets ship, the capture-to-scene conventions (units, up axis,
frame rate, table height, centring), object shapes (primitives or OBJ meshes, with an offset), and
the atomic write (a temporary file, then a rename; --append copies the old file first)."""
import os
import pickle
import sys

import h5py
import numpy as np

import mano

PRIMITIVES = {"sphere": (1, 1), "box": (2, 3), "capsule": (3, 2), "cylinder": (4, 2)}
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}

# Keypoint orders as datasets ship them: for each, the source index of each of the 21 keypoints in
# our (manopth / MediaPipe / OpenPose) order: wrist, thumb 1-3 + tip, index, middle, ring, pinky.
JOINT_ORDERS = {
    "mediapipe": ("wrist, then thumb, index, middle, ring, pinky (3 joints + tip each; manopth, OpenPose)",
                  list(range(21))),
    "mano": ("wrist, index, middle, pinky, ring, thumb (3 joints each), then the tips thumb, index, middle, "
             "ring, pinky (MANO's native order, smplx with its tip selector)",
             [0, 13, 14, 15, 16, 1, 2, 3, 17, 4, 5, 6, 18, 10, 11, 12, 19, 7, 8, 9, 20]),
}
JOINT_ORDERS["openpose"] = JOINT_ORDERS["manopth"] = JOINT_ORDERS["mediapipe"]

# Bone lengths (m) of an adult right hand along our order's 20 bones (wrist->1, 1->2, 2->3, 3->4,
# wrist->5, ...): the proportions the joint-order check compares against (shape only: scale is fitted).
HUMAN_BONES = np.array([0.035, 0.035, 0.030, 0.028,   # thumb: CMC, MCP, IP, tip
                        0.090, 0.038, 0.023, 0.022,   # index
                        0.090, 0.042, 0.026, 0.023,   # middle
                        0.083, 0.038, 0.025, 0.023,   # ring
                        0.077, 0.030, 0.018, 0.020])  # pinky
BONES = [(0 if j % 4 == 0 else j, j + 1) for j in range(20)]

# Rotations taking a capture's frame, given its up axis, to ours (z up).
UP_AXES = {
    "z": np.eye(3),
    "-z": np.diag([1.0, -1.0, -1.0]),
    "y": np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),
    "-y": np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]),
    "x": np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]]),
    "-x": np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
}


def fail(tool, message):
    print(f"{tool}: {message}", file=sys.stderr)
    sys.exit(2)


def note(tool, message):
    print(f"{tool}: {message}")


# --- reading ----------------------------------------------------------------------------------


def unpickle(tool, path):
    try:
        with open(path, "rb") as f:
            return pickle.load(f, encoding="latin1")
    except FileNotFoundError:
        fail(tool, f"{path}: no such file")
    except ModuleNotFoundError as e:
        fail(tool, f"{path}: unpickling needs the Python module '{e.name}' (torch tensors: apt-get install python3-torch)")
    except (pickle.UnpicklingError, EOFError, ValueError) as e:
        fail(tool, f"{path}: not a readable pickle ({e})")


def load_npy(tool, path):
    """A .npy, including one that holds a pickled object (a dict, a list): that object."""
    try:
        return np.load(path)
    except ValueError:
        data = np.load(path, allow_pickle=True)  # the user's own file: pickled objects are allowed
        return data.item() if data.dtype == object and data.ndim == 0 else data
    except FileNotFoundError:
        fail(tool, f"{path}: no such file")


def as_array(tool, value, where):
    """A tensor, an array, or a list of per-frame arrays -> a float64 array."""
    if hasattr(value, "detach"):
        value = value.detach().cpu().numpy()
    if isinstance(value, (list, tuple)):
        value = [as_array(tool, v, where) for v in value]
    try:
        return np.asarray(value, dtype=np.float64)
    except (ValueError, TypeError):
        fail(tool, f"{where}: not an array of numbers (or its frames differ in shape)")


def values(tool, value, where, size):
    """A tensor or array of exactly `size` finite numbers -> a flat float64 array."""
    a = as_array(tool, value, where)
    if a.size != size:
        fail(tool, f"{where}: expected {size} values, got shape {a.shape}")
    a = a.reshape(-1)
    if not np.isfinite(a).all():
        fail(tool, f"{where}: not finite")
    return a


def add_mano_argument(ap):
    ap.add_argument("--mano", required=True, help="the user's MANO_RIGHT.pkl (numpy-only, see tools/mano.py)")


def load_mano(tool, path):
    try:
        return mano.load(path)
    except mano.ManoError as e:
        fail(tool, str(e))


def frame_order(key):
    text = str(key)
    return (0, int(text)) if text.isdigit() else (1, text)


def pick(tool, data, key, where):
    """A dict's array under `key`, or a dict keyed by frame (every value an array) stacked in order."""
    if key in data:
        return data[key]
    if data and all(str(k).isdigit() for k in data):
        return [data[k] for k in sorted(data, key=frame_order)]
    fail(tool, f"{where}: no entry '{key}' (it has: {', '.join(map(str, list(data)[:12]))}); pick one with --key")


def load_array(tool, path, key):
    """.npy (an array, or a pickled dict / list), .npz, .pkl (an array, a list of frames, a dict
    holding `key`, or a dict keyed by frame), .csv (one frame per row)."""
    if not os.path.exists(path):
        fail(tool, f"{path}: no such file")
    ext = os.path.splitext(path)[1].lower()
    if ext == ".npy":
        data = load_npy(tool, path)
    elif ext == ".npz":
        data = np.load(path, allow_pickle=True)
        if key not in data.files:
            fail(tool, f"{path}: no array '{key}' (it has: {', '.join(data.files)})")
        data = data[key]
        data = data.item() if data.dtype == object and data.ndim == 0 else data
    elif ext == ".pkl":
        data = unpickle(tool, path)
    elif ext == ".csv":
        data = np.loadtxt(path, delimiter=",", ndmin=2)
    else:
        fail(tool, f"{path}: expected .npy, .npz, .pkl or .csv")
    if isinstance(data, dict):
        data = pick(tool, data, key, path)
    return as_array(tool, data, path)


# --- the joint order --------------------------------------------------------------------------


def order_score(keypoints):
    """How unlike a hand the keypoints are, read in our order (0 for a perfect hand): the four
    knuckles (5, 9, 13, 17) at about the same distance from the wrist and close to their
    neighbours; the palm and the bones rigid over time; the bones in human proportions."""
    d = lambda a, b: np.linalg.norm(keypoints[:, a] - keypoints[:, b], axis=1)
    knuckles = np.stack([d(0, j) for j in (5, 9, 13, 17)], axis=1)
    if np.any(np.median(knuckles, axis=0) <= 0):
        return np.inf
    spread = float(np.median(np.std(knuckles, axis=1) / np.mean(knuckles, axis=1)))
    neighbours = float(np.median(np.mean([d(a, b) for a, b in ((5, 9), (9, 13), (13, 17))], axis=0) / np.mean(knuckles, axis=1)))
    lengths = np.stack([d(a, b) for a, b in BONES] + [d(a, b) for a in (0, 1, 5, 9, 13, 17) for b in (5, 9, 13, 17) if a < b], axis=1)
    typical = np.median(lengths, axis=0)
    if np.any(typical <= 0):
        return np.inf
    rigidity = float(np.mean(np.std(lengths, axis=0) / typical))
    log_ratio = np.log(typical[:20] / HUMAN_BONES)
    shape = float(np.mean(np.abs(log_ratio - np.median(log_ratio))))
    return spread + max(0.0, neighbours - 0.25) + rigidity + 0.5 * shape


def hand_length(keypoints):
    """Median over frames of the farthest keypoint from the wrist (m): keypoint 0 in every order."""
    return float(np.median(np.max(np.linalg.norm(keypoints - keypoints[:, :1], axis=2), axis=1)))


def reorder(tool, keypoints, order, where):
    """(T, 21, 3) keypoints in a named order -> ours, refused when the bones say another order fits."""
    if order not in JOINT_ORDERS:
        fail(tool, f"--joint-order: expected one of {', '.join(JOINT_ORDERS)}, got '{order}'")
    scores = {name: order_score(keypoints[:, perm]) for name, (_, perm) in JOINT_ORDERS.items()}
    best = min(scores, key=scores.get)
    same = JOINT_ORDERS[best][1] == JOINT_ORDERS[order][1]
    if not same and scores[best] < 0.5 * scores[order]:
        fail(tool, f"{where}: the keypoints do not look like the '{order}' joint order (bone-shape score "
                   f"{scores[order]:.2f}) but like '{best}' ({scores[best]:.2f}): {JOINT_ORDERS[best][0]}. "
                   f"Pass --joint-order {best}")
    return keypoints[:, JOINT_ORDERS[order][1]]


def check_size(tool, keypoints, where):
    length = hand_length(keypoints)
    if not 0.08 <= length <= 0.5:
        guess = " (millimetres? pass --units mm)" if length > 50 else " (centimetres? pass --units cm)" if length > 5 else ""
        fail(tool, f"{where}: the hand reaches {length:.3g} m from its wrist; expected a human hand "
                   f"(0.08-0.5 m){guess}")


# --- rotations --------------------------------------------------------------------------------


def quat_wxyz(R):
    """(T, 3, 3) rotation matrices -> (T, 4) unit quaternions, w first, w >= 0."""
    q = np.empty((R.shape[0], 4))
    for i, m in enumerate(R):
        w = np.sqrt(max(0.0, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
        x = np.copysign(np.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
        y = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
        z = np.copysign(np.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
        q[i] = [w, x, y, z]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def quat_matrix(q):
    """(T, 4) w-first quaternions -> (T, 3, 3)."""
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                     2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                     2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1).reshape(-1, 3, 3)


def resample(times, values, new_times):
    """Linear interpolation along axis 0 of (T, ...) values sampled at `times`."""
    flat = values.reshape(values.shape[0], -1)
    out = np.stack([np.interp(new_times, times, flat[:, i]) for i in range(flat.shape[1])], axis=1)
    return out.reshape((len(new_times),) + values.shape[1:])


def resample_quat(times, quats, new_times):
    """Spherical linear interpolation of (T, 4) quaternions (signs made continuous first)."""
    q = quats / np.linalg.norm(quats, axis=1, keepdims=True)
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    i = np.clip(np.searchsorted(times, new_times, side="right") - 1, 0, len(times) - 2)
    u = np.clip((new_times - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0)[:, None]
    a, b = q[i], q[i + 1]
    angle = np.arccos(np.clip(np.sum(a * b, axis=1, keepdims=True), -1.0, 1.0))
    small = angle < 1e-6
    sin = np.where(small, 1.0, np.sin(angle))
    wa = np.where(small, 1 - u, np.sin((1 - u) * angle) / sin)
    wb = np.where(small, u, np.sin(u * angle) / sin)
    out = wa * a + wb * b
    return out / np.linalg.norm(out, axis=1, keepdims=True)


# --- objects ----------------------------------------------------------------------------------


def load_obj(tool, path, scale):
    """Vertices (scaled to metres) and triangles of an OBJ file."""
    vertices, faces = [], []
    try:
        f = open(path)
    except FileNotFoundError:
        fail(tool, f"{path}: no such file")
    with f:
        for number, line in enumerate(f, 1):
            fields = line.split()
            if not fields:
                continue
            try:
                if fields[0] == "v":
                    vertices.append([float(x) for x in fields[1:4]])
                elif fields[0] == "f":
                    ids = [int(x.split("/")[0]) for x in fields[1:]]
                    ids = [i - 1 if i > 0 else len(vertices) + i for i in ids]
                    faces.extend([ids[0], ids[i], ids[i + 1]] for i in range(1, len(ids) - 1))
            except (ValueError, IndexError):
                fail(tool, f"{path}:{number}: malformed '{fields[0]}' line")
    if len(vertices) < 4 or not faces:
        fail(tool, f"{path}: expected a mesh (at least 4 vertices and a face), got {len(vertices)} vertices, {len(faces)} faces")
    v, fa = scale * np.asarray(vertices), np.asarray(faces, dtype=np.int64)
    if fa.min() < 0 or fa.max() >= len(v):
        fail(tool, f"{path}: a face refers to a vertex that does not exist")
    return v, fa


class Shape:
    """The object's geometry in its own frame: primitive parts (rows of 11: type, 3 sizes, position,
    w-first quaternion) or a mesh (vertices, faces)."""

    def __init__(self, category, parts, mesh=None):
        self.category, self.parts, self.mesh = category, parts, mesh

    def none(self):
        """A hand-only capture: no object (category 'none', no parts, no mesh)."""
        return self.mesh is None and len(self.parts) == 0

    def offset(self, position, quat):
        """Moves the shape by a rigid offset (the capture's object frame -> the shape's)."""
        R = quat_matrix(np.asarray([quat], dtype=np.float64))[0]
        if self.mesh is not None:
            self.mesh = (self.mesh[0] @ R.T + position, self.mesh[1])
        for row in self.parts:
            row[4:7] = R @ row[4:7] + position
            row[7:11] = quat_wxyz((R @ quat_matrix(row[None, 7:11])[0])[None])[0]

    def lowest(self, rotation, position):
        """The shape's lowest world z at one pose (3 x 3, 3)."""
        if self.mesh is not None:
            return float(np.min((self.mesh[0] @ rotation.T)[:, 2]) + position[2])
        low = np.inf
        for row in self.parts:
            R = rotation @ quat_matrix(row[None, 7:11])[0]
            centre = rotation @ row[4:7] + position
            kind, size = int(row[0]), row[1:4]
            if kind == 1:
                reach = size[0]
            elif kind == 2:
                reach = np.sum(np.abs(R[2]) * size)
            else:  # capsule / cylinder along the part's z: half length size[1], radius size[0]
                axial = abs(R[2, 2]) * size[1]
                reach = axial + size[0] if kind == 3 else axial + size[0] * np.sqrt(max(0.0, 1 - R[2, 2] ** 2))
            low = min(low, centre[2] - reach)
        return float(low)


def parse_object(tool, spec, mesh_units="m"):
    """'box:0.03,0.03,0.03' (half extents, m), 'mesh:PATH.obj', 'none' (a hand-only capture) -> Shape."""
    name, _, sizes = spec.partition(":")
    if name == "none":
        if sizes:
            fail(tool, f"--object none takes no sizes, got '{sizes}'")
        return Shape("none", np.zeros((0, 11)))
    if name == "mesh":
        if not sizes:
            fail(tool, "--object mesh: expected mesh:PATH.obj")
        category = os.path.splitext(os.path.basename(sizes))[0]
        return Shape(category, np.zeros((0, 11)), load_obj(tool, sizes, UNITS[mesh_units]))
    if name not in PRIMITIVES:
        fail(tool, f"--object: expected one of {', '.join(PRIMITIVES)}, mesh:PATH.obj or none, got '{name}'")
    try:
        values = [float(v) for v in sizes.split(",") if v]
    except ValueError:
        fail(tool, f"--object {name}: sizes must be numbers, got '{sizes}'")
    code, count = PRIMITIVES[name]
    if len(values) != count:
        fail(tool, f"--object {name}: expected {count} size value(s), got {len(values)}")
    parts = np.array([[code, *(values + [0.0] * (3 - count)), 0, 0, 0, 1, 0, 0, 0]], dtype=np.float64)
    return Shape(name, parts)


def parse_pose(tool, text, option):
    """'x,y,z' or 'x,y,z,qw,qx,qy,qz' -> (position, quaternion)."""
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        fail(tool, f"{option}: expected numbers, got '{text}'")
    if len(v) not in (3, 7):
        fail(tool, f"{option}: expected x,y,z or x,y,z,qw,qx,qy,qz, got {len(v)} value(s)")
    q = np.array(v[3:] if len(v) == 7 else [1.0, 0, 0, 0])
    if abs(np.linalg.norm(q) - 1) > 1e-3:
        fail(tool, f"{option}: the quaternion {v[3:]} is not of unit length")
    return np.array(v[:3]), q / np.linalg.norm(q)


# --- the capture -> our scene -----------------------------------------------------------------


def add_arguments(ap, input_fps=None, units=False):
    """The options every importer shares. input_fps: the dataset's rate; None when the input does not
    say (then --input-fps, default --fps); a text when the file says (the importer sets it); units:
    whether the input's length unit is asked for."""
    ap.add_argument("--fps", type=float, default=60.0, help="the references' frame rate (resampled to it)")
    if input_fps is None:
        ap.add_argument("--input-fps", type=float, help="the capture's frame rate (default: --fps, no resampling)")
    elif isinstance(input_fps, str):
        ap.add_argument("--input-fps", type=float, help=f"the capture's frame rate (default: {input_fps})")
    else:
        ap.add_argument("--input-fps", type=float, default=input_fps, help=f"the capture's frame rate ({input_fps:g})")
    if units:
        ap.add_argument("--units", choices=list(UNITS), default="m", help="the capture's length unit")
    ap.add_argument("--up", choices=[*UP_AXES, "auto"], default="z",
                    help="the capture's up axis; auto: the one on which the object starts resting on a table the hand "
                         "stays above (refused unless exactly one axis fits)")
    ap.add_argument("--table-height", default="auto",
                    help="the capture's table height (after --up and units), moved to our table top (z = 0): a "
                         "number, 'auto' (the object's lowest point over the sequence) or 'keep'")
    ap.add_argument("--centre", choices=["object", "none"], default="object",
                    help="move the capture horizontally so the object starts above the origin (the table's centre)")
    ap.add_argument("--object-offset", help="the shape's pose in the capture's object frame: x,y,z[,qw,qx,qy,qz] (m; --object-offset=-0.1,... for a leading minus)")
    ap.add_argument("--mesh-units", choices=list(UNITS), default="m", help="the unit of an --object mesh's vertices")
    ap.add_argument("--density", type=float, default=500.0)
    ap.add_argument("--name")
    ap.add_argument("--split", default="all")
    ap.add_argument("--append", action="store_true", help="add the sequence to an existing file")


def up_axis_misfits(keypoints, object_pos, object_quat, shape):
    """Per candidate up axis, how badly a capture whose object starts resting on a table the hand stays
    above fits it: the share of hand keypoints more than 1 cm under the table (the object's lowest
    point over the sequence), plus how far beyond 5 mm the object starts above it (in 2 cm)."""
    misfits = {}
    for name, A in UP_AXES.items():
        k, p, R = keypoints @ A.T, object_pos @ A.T, A[None] @ quat_matrix(object_quat)
        low = np.array([shape.lowest(R[t], p[t]) for t in range(len(p))])
        table = float(low.min())
        misfits[name] = float(np.mean(k[:, :, 2] < table - 0.01)) + max(0.0, float(low[0] - table) - 0.005) / 0.02
    return misfits


def detect_up(tool, keypoints, object_pos, object_quat, shape):
    """--up auto: the one axis that fits (misfit below 0.05). The true up always fits; a sideways axis
    fits too when the hand stays on one side of the object along it (a side grasp, or a carry that
    starts at one end), and then nothing in the kinematics tells them apart: refused, with the
    figures, rather than guessed."""
    if shape.none():
        fail(tool, "--up auto finds the table from the object, and this capture has none: give --up")
    misfits = up_axis_misfits(keypoints, object_pos, object_quat, shape)
    fits = [name for name, misfit in misfits.items() if misfit < 0.05]
    listed = ", ".join(f"{n} {m:.2f}" for n, m in sorted(misfits.items(), key=lambda x: x[1]))
    if len(fits) != 1:
        fail(tool, f"--up auto: {'no axis fits' if not fits else ' and '.join(fits) + ' fit'} a capture whose "
                   f"object starts on a table the hand stays above (misfit per axis: {listed}); give --up")
    note(tool, f"up axis: {fits[0]} (misfit per axis: {listed})")
    return fits[0]


def to_scene(tool, args, keypoints, object_pos, object_quat, shape):
    """Applies the shared conventions: up axis, resampling to --fps, table height, centring, the
    shape's offset. keypoints (T, 21, 3), object_pos (T, 3) in metres; returns the three, resampled."""
    if args.fps <= 0 or (args.input_fps is not None and args.input_fps <= 0):
        fail(tool, "--fps and --input-fps must be positive")
    A = UP_AXES[detect_up(tool, keypoints, object_pos, object_quat, shape) if args.up == "auto" else args.up]
    keypoints, object_pos = keypoints @ A.T, object_pos @ A.T
    object_quat = quat_wxyz(A[None] @ quat_matrix(object_quat))
    if args.object_offset:
        shape.offset(*parse_pose(tool, args.object_offset, "--object-offset"))
    input_fps = args.input_fps or args.fps
    T = keypoints.shape[0]
    if abs(input_fps - args.fps) > 1e-9:
        times = np.arange(T) / input_fps
        new_times = np.arange(0.0, times[-1] + 1e-9, 1.0 / args.fps)
        keypoints, object_pos = resample(times, keypoints, new_times), resample(times, object_pos, new_times)
        object_quat = resample_quat(times, object_quat, new_times)
        note(tool, f"resampled {T} frames at {input_fps:g} fps to {len(new_times)} at {args.fps:g} fps")
    shift = np.zeros(3)
    if args.table_height == "auto" and shape.none():
        # No object to rest on the table: the hand's lowest point over the sequence goes 2 cm above it.
        table = float(np.min(keypoints[:, :, 2])) - 0.02
        shift[2] = -table
        note(tool, f"no object: the hand's lowest point moved 2 cm above the table top (capture z = {table:.3f} m -> 0)")
    elif args.table_height == "auto":
        R = quat_matrix(object_quat)
        table = min(shape.lowest(R[t], object_pos[t]) for t in range(len(object_pos)))
        shift[2] = -table
        note(tool, f"table at z = {table:.3f} m in the capture (the object's lowest point), moved to z = 0")
    elif args.table_height != "keep":
        try:
            shift[2] = -float(args.table_height)
        except ValueError:
            fail(tool, f"--table-height: expected a number, 'auto' or 'keep', got '{args.table_height}'")
    if args.centre == "object" and shape.none():
        shift[:2] = -keypoints[0, 0, :2]  # no object: the wrist starts above the table's centre
    elif args.centre == "object":
        shift[:2] = -object_pos[0, :2]
    if np.any(shift != 0):
        keypoints, object_pos = keypoints + shift, object_pos + shift
        note(tool, f"moved the capture by ({shift[0]:.3f}, {shift[1]:.3f}, {shift[2]:.3f}) m")
    below = float(np.min(keypoints[:, :, 2]))
    if below < -0.02:
        note(tool, f"warning: a keypoint goes {-below * 1000:.0f} mm below the table top; check --up and --table-height")
    return keypoints, object_pos, object_quat


def write(tool, output, name, keypoints, object_pos, object_quat, shape, fps, split, density=500.0, append=False):
    """One sequence and its object, atomically (the old file is untouched until the rename)."""
    string = lambda s: np.bytes_(s.encode())
    T = keypoints.shape[0]
    if keypoints.shape != (T, 21, 3) or object_pos.shape != (T, 3) or object_quat.shape != (T, 4):
        fail(tool, f"internal: inconsistent shapes {keypoints.shape}, {object_pos.shape}, {object_quat.shape}")
    if not (np.isfinite(keypoints).all() and np.isfinite(object_pos).all() and np.isfinite(object_quat).all()):
        fail(tool, "a keypoint or object pose is not finite")
    norms = np.linalg.norm(object_quat, axis=1)
    if np.any(np.abs(norms - 1) > 1e-3):
        fail(tool, f"object pose frame {int(np.argmax(np.abs(norms - 1) > 1e-3))}: not a unit quaternion")
    object_id = f"{name}_object"
    if append and os.path.exists(output):
        try:
            with h5py.File(output, "r") as f:
                if name in f.get("sequences", {}) or object_id in f.get("objects", {}):
                    fail(tool, f"{output}: already holds a sequence '{name}'; give another --name")
        except OSError as e:
            fail(tool, f"{output}: not an HDF5 file to append to ({e})")
    temp = f"{output}.tmp.{os.getpid()}"
    try:
        if append and os.path.exists(output):
            with open(output, "rb") as src, open(temp, "wb") as dst:
                dst.write(src.read())
        # HDF5 1.10's format (metadata checksums), which dextrack's reader requires; an appended
        # file keeps its own.
        with h5py.File(temp, "a" if append else "w", libver=("v110", "v110")) as f:
            if "schema" not in f.attrs:
                f.attrs["schema"] = string("dextrack.references")
                f.attrs["version"] = 1.0
                f.attrs["hand"] = string("mano")
            elif f.attrs["hand"].decode() != "mano":
                fail(tool, f"{output}: holds robot references, not human ones")
            o = f.require_group("objects").create_group(object_id)
            o.attrs["category"] = string(shape.category)
            o.attrs["density"] = float(density)
            o.attrs["friction"] = 1.0
            o.create_dataset("parts", data=np.asarray(shape.parts, dtype=np.float64).reshape(-1, 11))
            if shape.mesh is not None:
                o.create_dataset("mesh_vertices", data=np.asarray(shape.mesh[0], dtype=np.float64))
                o.create_dataset("mesh_faces", data=np.asarray(shape.mesh[1], dtype=np.int64))
            s = f.require_group("sequences").create_group(name)
            s.attrs["object_id"] = string(object_id)
            s.attrs["motion"] = string("")
            s.attrs["split"] = string(split)
            s.attrs["fps"] = float(fps)
            s.create_dataset("mano_keypoints", data=keypoints)
            s.create_dataset("object_pos", data=object_pos)
            s.create_dataset("object_quat", data=object_quat / norms[:, None])
        os.replace(temp, output)
    except BaseException:
        if os.path.exists(temp):
            os.remove(temp)
        raise
    what = "no object: retarget and render take it, eval and training need an object" if shape.none() else f"object {shape.category}"
    print(f"wrote {output}: sequence '{name}' ({T} frames, {what})")


def finish(tool, args, name, keypoints, object_pos, object_quat, shape):
    """to_scene, then write: the end of every importer."""
    keypoints, object_pos, object_quat = to_scene(tool, args, keypoints, object_pos, object_quat, shape)
    write(tool, args.output, args.name or name, keypoints, object_pos, object_quat, shape, args.fps, args.split,
          args.density, args.append)
