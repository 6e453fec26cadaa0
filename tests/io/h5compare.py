"""Compare two output files object by object: every dataset's dtype, shape and bytes, every
attribute's value, and the tree itself."""
import h5py
import numpy as np

#: root attributes that may differ between two runs of the same case
VOLATILE = ("ranks", "created", "run_id")   # run_id: each run its own


def contents(path):
    """``{'/path': ('dataset', dtype, shape, bytes) | ('group',), '/path@attr': value}``."""
    out = {}
    with h5py.File(path, "r", driver=None) as f:
        def visit(name, obj):
            key = "/" + name
            if isinstance(obj, h5py.Dataset):
                a = obj[...]
                out[key] = ("dataset", str(a.dtype), a.shape, np.ascontiguousarray(a).tobytes())
            else:
                out[key] = ("group",)
            for k, v in obj.attrs.items():
                out[f"{key}@{k}"] = v.tolist() if hasattr(v, "tolist") else v
        for k, v in f.attrs.items():
            out[f"/@{k}"] = v.tolist() if hasattr(v, "tolist") else v
        f.visititems(visit)
    return out


def differences(a, b, ignore=VOLATILE):
    """Keys whose values differ (or exist in one file only), the volatile root attributes aside."""
    skip = {f"/@{k}" for k in ignore}
    keys = (set(a) | set(b)) - skip
    return sorted(k for k in keys if k not in a or k not in b or a[k] != b[k])
