#!/usr/bin/env python3
"""Every dataset of every HDF5 file under the given directories says what it holds: non-empty
`description` and `units` attributes.
Usage: described_check.py DIR..."""
import pathlib
import sys

import h5py


def main(dirs):
    files = sorted({p for d in dirs for pattern in ("*.h5", "*.hdf5") for p in pathlib.Path(d).rglob(pattern)})
    assert files, f"no HDF5 file under {dirs}"
    count, missing = 0, []

    def visit(name, obj):
        nonlocal count
        if isinstance(obj, h5py.Dataset):
            count += 1
            for attr in ("description", "units"):
                value = obj.attrs.get(attr)
                if value is None or len(value) == 0:
                    missing.append(f"{obj.file.filename}:/{name} lacks {attr}")

    for path in files:
        with h5py.File(path, "r") as f:
            f.visititems(visit)
    assert not missing, "\n".join(missing[:10])
    print(f"{count} datasets in {len(files)} files ({', '.join(p.name for p in files)}): all carry description and units")


if __name__ == "__main__":
    main(sys.argv[1:])
