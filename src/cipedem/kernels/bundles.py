"""Fast numba typing of the EDEM kernels' bundles (named tuples of arrays).

Numba's dispatcher types each argument at every call.  Arrays, scalars, plain tuples and
named tuples of one dtype it types in C from a cached fingerprint (about 1 us); a named tuple
whose arrays have different dtypes (``Particles``, ``Pairs``, ``Walls``, ``Groups``) it types
in Python, member by member, building the tuple type anew: 0.17 ms for six arrays on this
machine (numba 0.60), so 0.5-0.7 ms per call of a sub-step kernel, which on two ranks runs
once per sub-step (measured: a third of the EDEM's time in the dam break on an
elastic wall, 1 rank).  :func:`register` gives numba a typing function for those classes
that keys the type on what numba's own typing reads from each array (dtype, ndim, C/F
contiguity, writeable: :func:`numba.core.typing.typeof._typeof_ndarray`) and returns the
cached type, so the type is the same one numba would build and only its construction is
skipped.  The bundle object typed last is remembered with its type (a named tuple cannot be
given other arrays, and an array's dtype, shape kind and contiguity do not change; nothing
in cipedem toggles an array's writeable flag).
"""
import numpy as np
from numba.core.typing.typeof import typeof_impl
from numba.core import types


def _key(a):
    if type(a) is not np.ndarray:
        return None
    f = a.flags
    return (a.dtype, a.ndim, f.c_contiguous, f.f_contiguous, f.writeable)


def register(*classes):
    """Cache numba's type of each named-tuple class in ``classes`` per member layout (a
    member that is not a plain ndarray is typed by numba as before, without the cache)."""
    for cls in classes:
        cache = {}
        last = [None, None]   # the bundle object typed last and its type: the kernels of a
        #                       sub-step loop are handed the same bundles until the next rebuild

        def _typeof(val, c, cache=cache, cls=cls, last=last):
            if val is last[0]:
                return last[1]
            key = tuple(_key(a) for a in val)
            tp = cache.get(key)
            if tp is None:
                tys = [typeof_impl(v, c) for v in val]
                if any(t is None for t in tys):
                    return None
                tp = types.BaseTuple.from_types(tys, cls)
                if None not in key:
                    cache[key] = tp
            if None not in key:
                last[0], last[1] = val, tp
            return tp

        typeof_impl.register(cls)(_typeof)
