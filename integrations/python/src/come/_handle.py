"""Ownership of one libcome handle: freed once, by close(), a with-block or garbage collection."""

import ctypes


class Handle:
    _free_name = None  # the come_*_free function of the handle's type

    def __init__(self, pointer, lib):
        self._pointer = ctypes.c_void_p(pointer)
        self._lib = lib

    @property
    def _h(self):
        """The handle for a call; ValueError once closed (the library would refuse it too)."""
        if not self._pointer:
            raise ValueError(f"{type(self).__name__} is closed")
        return self._pointer

    def close(self):
        if self._pointer:
            getattr(self._lib, self._free_name)(self._pointer)
            self._pointer = ctypes.c_void_p()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the library may be gone already
            pass
