"""Where the binding's tests find libcome, the model and the shared data.

COME_LIBRARY: libcome.so (required: ctest passes the one it built). COME_MODEL_DIR: a packaged
model (default: the repository's assets/models/default). COME_SHARED_DIR: the shared data folder
(default: COME_DEFAULT_SHARED_DIR, the build's configured one, else ../shared next to the
repository); tests that read it skip with a message without it.
"""

import ast
import os
import struct
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[3]


def pytest_configure(config):
    if not os.environ.get("COME_LIBRARY"):
        raise pytest.UsageError("set COME_LIBRARY to the libcome.so under test")


@pytest.fixture(scope="session")
def come():
    import come as module

    module.set_num_threads(int(os.environ.get("COME_THREADS", "0")))
    return module


@pytest.fixture(scope="session")
def model_dir():
    return Path(os.environ.get("COME_MODEL_DIR", REPOSITORY / "assets" / "models" / "default"))


@pytest.fixture(scope="session")
def model(come, model_dir):
    with come.Model(str(model_dir)) as loaded:
        yield loaded


@pytest.fixture(scope="session")
def shared_dir():
    return Path(os.environ.get("COME_SHARED_DIR") or os.environ.get("COME_DEFAULT_SHARED_DIR") or
                REPOSITORY.parent / "shared")


def shared_file(shared_dir, relative):
    path = shared_dir / relative
    if not path.is_file():
        pytest.skip(f"{path} not found (set COME_SHARED_DIR to the shared data folder)")
    return path


def read_npy_float32(path):
    """(shape, flat values) of a little-endian float32 .npy file (numpy's format, version 1-3)."""
    data = Path(path).read_bytes()
    assert data[:6] == b"\x93NUMPY", f"{path}: not a .npy file"
    major = data[6]
    size_bytes = 2 if major == 1 else 4
    header_len = int.from_bytes(data[8:8 + size_bytes], "little")
    header = data[8 + size_bytes:8 + size_bytes + header_len].decode("latin1")
    header_dict = ast.literal_eval(header)  # a Python literal, by the format's spec
    assert header_dict["descr"] == "<f4" and not header_dict["fortran_order"], header
    shape = tuple(header_dict["shape"])
    body = data[8 + size_bytes + header_len:]
    count = 1
    for n in shape:
        count *= n
    return shape, struct.unpack(f"<{count}f", body[:4 * count])
