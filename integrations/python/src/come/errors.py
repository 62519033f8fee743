"""Failures of libcome calls as Python exceptions, carrying the library's status and message."""

from . import _library as L


class ComeError(RuntimeError):
    """A libcome call failed; `status` is its come_status, the message come_last_error()."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


class InvalidArgument(ComeError, ValueError):
    """COME_ERR_ARG: a parameter is invalid (out of range, bad handle, unmappable skeleton)."""


class FileError(ComeError, OSError):
    """COME_ERR_IO: a file could not be read or written."""


class ModelError(ComeError):
    """COME_ERR_MODEL: the model directory is missing, malformed or incompatible."""


class Cancelled(ComeError):
    """COME_ERR_CANCELLED: the job or model load was cancelled."""


class Unsupported(ComeError):
    """COME_ERR_UNSUPPORTED: the request needs something the model or build lacks."""


_BY_STATUS = {
    L.ERR_ARG: InvalidArgument,
    L.ERR_IO: FileError,
    L.ERR_MODEL: ModelError,
    L.ERR_CANCELLED: Cancelled,
    L.ERR_UNSUPPORTED: Unsupported,
}


def error_for(status, what):
    message = L.load().come_last_error().decode("utf-8", "replace")
    return _BY_STATUS.get(status, ComeError)(status, f"{what}: {message or 'failed'}")


def check(status, what):
    """Raises the matching ComeError for a negative status; returns the status otherwise."""
    if status < 0:
        raise error_for(status, what)
    return status


def copied_string(fill, what):
    """A string the library copies out: asks for the size, then copies (come.h's size query)."""
    import ctypes

    needed = check(fill(None, 0), what)
    buffer = ctypes.create_string_buffer(max(int(needed), 1))
    check(fill(buffer, needed), what)
    return buffer.value.decode("utf-8")
