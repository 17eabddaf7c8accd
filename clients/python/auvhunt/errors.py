"""The error both clients raise: a refused request with its status code."""

import grpc


class ServiceError(Exception):
    """A request a service (or the client, before sending) refused.

    Attributes:
        code: the ``grpc.StatusCode`` (e.g. ``INVALID_ARGUMENT``,
            ``NOT_FOUND``, ``FAILED_PRECONDITION``, ``RESOURCE_EXHAUSTED``,
            ``UNAVAILABLE``).
        message: the server's message; it names the offending field.
        rpc: the name of the call that failed, or None.
    """

    def __init__(self, code, message, rpc=None):
        self.code = code
        self.message = message
        self.rpc = rpc
        super().__init__(code, message)

    @property
    def code_name(self):
        """The status code's name, e.g. ``"INVALID_ARGUMENT"``."""
        return getattr(self.code, "name", str(self.code))

    def __str__(self):
        prefix = "%s failed: " % self.rpc if self.rpc else ""
        return "%s%s: %s" % (prefix, self.code_name, self.message)

    @classmethod
    def from_rpc_error(cls, error, rpc, address):
        """A ``grpc.RpcError`` of call ``rpc`` to the server at ``address``
        as this class; an unreachable server is named by its address."""
        code = error.code() if hasattr(error, "code") else None
        details = error.details() if hasattr(error, "details") else None
        message = details or str(error)
        if code == grpc.StatusCode.UNAVAILABLE:
            message = "server at %s unavailable: %s" % (address, message)
        return cls(code or grpc.StatusCode.UNKNOWN, message, rpc)
