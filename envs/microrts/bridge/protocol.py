"""The line protocol of the Java engine's ``ai.socket.SocketAI`` (JSON language).

The Java side connects and drains whatever welcome lines the server sends. Then, one
message per line, it sends (``<...>`` is one further line of JSON):

=================================  ==================================================
Java sends                         the server answers (one line)
=================================  ==================================================
``budget <ms> <iterations>``       ``ack`` (a new game starts: the policy is reset)
``utt`` + ``<unit type table>``    ``ack``
``preGameAnalysis <ms> ["dir"]``   ``ack``
``+ <game state>``
``getAction <player>``             the player's orders, ``[{"unitID": .., "unitAction":
``+ <game state>``                 {"type": .., "parameter": .., "unitType": ..}}, ..]``
``gameOver <winner>``              ``ack``
=================================  ==================================================

Java's own server (``JSONSocketWrapperAI``) also reads ``end``, which stops it; here it
only closes that connection. The protocol has no error message: a reply the client
does not wait for would shift every later answer by one, so a line that cannot be
understood gets no answer (a command) or the safe answer (``[]`` to ``getAction``, so
every unit waits, and ``ack`` otherwise), and a log line says why.
"""

from __future__ import annotations

from typing import NamedTuple

from .errors import ProtocolError

__all__ = [
    "ACK",
    "DEFAULT_HOST",
    "DEFAULT_PORT",
    "MAX_MESSAGE_BYTES",
    "COMMANDS",
    "PAYLOAD_COMMANDS",
    "Command",
    "ProtocolError",
    "parse_command",
]

#: Java's ``SocketAI`` default server address and port.
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 9898
#: Longest line accepted, newline included (a 64x64 state is about 0.2 MB).
MAX_MESSAGE_BYTES = 4 * 1024 * 1024
ACK = "ack"

#: The commands the Java side sends, and ``end`` from Java's wrapper server.
COMMANDS = ("budget", "utt", "preGameAnalysis", "getAction", "gameOver", "end")
#: The commands followed by one line of JSON.
PAYLOAD_COMMANDS = frozenset({"utt", "preGameAnalysis", "getAction"})

_JAVA_INT = 2**31 - 1


class Command(NamedTuple):
    """One command line, split into its name and integer arguments.

    Attributes:
        name: One of :data:`COMMANDS`.
        numbers: Its integer arguments (``budget``: time and iterations; ``getAction``:
            the player; ``preGameAnalysis``: milliseconds; ``gameOver``: the winner).
        folder: ``preGameAnalysis``'s read/write folder, or ``None``.
    """

    name: str
    numbers: tuple[int, ...]
    folder: str | None = None


def _number(text: str, what: str) -> int:
    t = text.strip()
    digits = t.lstrip("+-")
    if not digits.isascii() or not digits.isdigit() or len(digits) > 10:
        raise ProtocolError(f"{what} must be an integer, got {text!r}")
    n = int(t)
    if not -_JAVA_INT - 1 <= n <= _JAVA_INT:
        raise ProtocolError(f"{what} = {n} is outside the Java int range")
    return n


def parse_command(line: str) -> Command:
    """Split a command line as the Java wrapper does (``startsWith`` then ``split(" ")``).

    Raises:
        ProtocolError: An unknown command, or missing or non-integer arguments.

    Example:
        >>> parse_command("getAction 1")
        Command(name='getAction', numbers=(1,), folder=None)
        >>> parse_command('preGameAnalysis 1000  "/tmp/x"').folder
        '/tmp/x'
    """
    text = line.strip()
    name, _, rest = text.partition(" ")
    if name not in COMMANDS:
        shown = text if len(text) <= 60 else text[:60] + "..."
        raise ProtocolError(
            f"unknown command {shown!r} (expected one of {', '.join(COMMANDS)})"
        )
    parts = rest.split()
    if name == "budget":
        if len(parts) != 2:
            raise ProtocolError(f"budget needs <ms> <iterations>, got {text!r}")
        return Command(
            name,
            (_number(parts[0], "budget ms"), _number(parts[1], "budget iterations")),
        )
    if name in ("getAction", "gameOver"):
        if len(parts) != 1:
            raise ProtocolError(f"{name} needs one integer, got {text!r}")
        number = _number(
            parts[0], "getAction player" if name == "getAction" else "gameOver winner"
        )
        if name == "getAction" and number not in (0, 1):
            raise ProtocolError(f"getAction player must be 0 or 1, got {number}")
        return Command(name, (number,))
    if name == "preGameAnalysis":
        ms, _, folder = rest.strip().partition(" ")
        if not ms:
            raise ProtocolError(f"preGameAnalysis needs <ms>, got {text!r}")
        folder = folder.strip()
        if len(folder) >= 2 and folder[0] == folder[-1] == '"':
            folder = folder[1:-1]
        return Command(name, (_number(ms, "preGameAnalysis ms"),), folder or None)
    if parts:
        raise ProtocolError(f"{name} takes no arguments, got {text!r}")
    return Command(name, ())
