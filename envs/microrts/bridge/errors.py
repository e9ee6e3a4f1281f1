"""Exceptions of the bridge: a protocol line or payload that is not what Java sends."""

from __future__ import annotations

from ..engine import MicroRTSError

__all__ = ["BridgeFormatError", "ProtocolError"]


class ProtocolError(MicroRTSError):
    """A protocol line is not one of the messages ``SocketAI`` sends."""


class BridgeFormatError(MicroRTSError):
    """A protocol payload (unit table, game state or action list) is not what Java writes."""
