"""Read a legacy PyTorch checkpoint (``torch.save`` before 1.6) without torch.

The legacy format is a stream of pickles: a magic number, a protocol version, a
system-info dict, the state dict itself (whose tensors point at storages through
pickle *persistent ids*), the list of storage keys, and then each storage's raw
bytes, each preceded by its element count as a little-endian u64.

``pickle.load`` on an untrusted file can run arbitrary code, so the unpickler here
resolves exactly four globals (``OrderedDict``, ``torch._utils._rebuild_tensor_v2``
and the storage type names) and refuses everything else.
"""

import collections
import pickle
import struct

import numpy as np

MAGIC = 0x1950A86A20F9469CFC6C
STORAGE_DTYPES = {
    "FloatStorage": np.float32,
    "DoubleStorage": np.float64,
    "HalfStorage": np.float16,
    "LongStorage": np.int64,
    "IntStorage": np.int32,
    "ShortStorage": np.int16,
    "CharStorage": np.int8,
    "ByteStorage": np.uint8,
    "BoolStorage": np.bool_,
}


class _StorageRef:
    def __init__(self, key, dtype, numel):
        self.key, self.dtype, self.numel = key, dtype, numel


class _TensorRef:
    def __init__(self, storage, offset, size, stride):
        self.storage, self.offset, self.size, self.stride = storage, offset, tuple(size), tuple(stride)


def _rebuild_tensor_v2(storage, offset, size, stride, *_rest):
    return _TensorRef(storage, offset, size, stride)


class _RestrictedUnpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if (module, name) == ("collections", "OrderedDict"):
            return collections.OrderedDict
        if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
            return _rebuild_tensor_v2
        if module == "torch" and name in STORAGE_DTYPES:
            return name
        raise pickle.UnpicklingError(f"refusing to load global {module}.{name} from a checkpoint")

    def persistent_load(self, pid):
        if not (isinstance(pid, tuple) and len(pid) >= 5 and pid[0] == "storage"):
            raise pickle.UnpicklingError(f"unexpected persistent id {pid!r}")
        _, storage_type, key, _location, numel = pid[:5]
        if storage_type not in STORAGE_DTYPES:
            raise pickle.UnpicklingError(f"unsupported storage type {storage_type!r}")
        return _StorageRef(key, STORAGE_DTYPES[storage_type], numel)


def load_state_dict(path):
    """Return ``{name: np.ndarray}`` for a legacy checkpoint at ``path``."""
    with open(path, "rb") as f:
        if _RestrictedUnpickler(f).load() != MAGIC:
            raise ValueError(f"{path}: not a legacy torch checkpoint (bad magic number)")
        _RestrictedUnpickler(f).load()  # protocol version
        _RestrictedUnpickler(f).load()  # system info
        state = _RestrictedUnpickler(f).load()
        keys = _RestrictedUnpickler(f).load()
        storages = {}
        dtypes = {}
        for ref in _tensor_refs(state):
            dtypes[ref.storage.key] = ref.storage.dtype
        for key in keys:
            (numel,) = struct.unpack("<Q", f.read(8))
            dtype = np.dtype(dtypes.get(key, np.uint8))
            data = f.read(numel * dtype.itemsize)
            if len(data) != numel * dtype.itemsize:
                raise ValueError(f"{path}: truncated storage {key}")
            storages[key] = np.frombuffer(data, dtype=dtype.newbyteorder("<"))
    out = collections.OrderedDict()
    for name, value in state.items():
        if isinstance(value, _TensorRef):
            out[name] = _materialise(value, storages[value.storage.key])
    return out


def _tensor_refs(state):
    return [v for v in state.values() if isinstance(v, _TensorRef)]


def _materialise(ref, storage):
    itemsize = storage.dtype.itemsize
    view = np.lib.stride_tricks.as_strided(
        storage[ref.offset :],
        shape=ref.size,
        strides=tuple(s * itemsize for s in ref.stride),
        writeable=False,
    )
    return np.array(view, dtype=storage.dtype.newbyteorder("="))
