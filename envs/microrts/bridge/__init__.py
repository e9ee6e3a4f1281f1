"""A bridge to the Java MicroRTS engine: play this suite's policies in real Java games.

The Java engine's ``ai.socket.SocketAI`` (and its ``CLIENT`` launch mode) connects to a
server, sends the unit table and, every cycle, the game state as JSON, and plays the
orders it reads back. :class:`BridgeServer` is that server: it turns each state into
this engine's :class:`~innatecoder.envs.microrts.engine.GameState`, asks a policy (a
scripted bot, a MicroLanguage ``ProgramBot`` or a callable) for orders and answers in
the protocol's JSON. ``innatecoder microrts serve`` runs it from the command line;
``docs/microrts-bridge.md`` says how to point a MicroRTS checkout at it.

* :mod:`.protocol`: the messages (:func:`parse_command`, ports, size limit).
* :mod:`.convert`: Java JSON <-> engine (:func:`state_from_json`, :func:`state_to_json`,
  :func:`utt_from_json`, :func:`utt_to_json`, :func:`actions_to_json`,
  :func:`actions_from_json`).
* :mod:`.session`: one connection's exchange without sockets (:class:`BridgeSession`).
* :mod:`.server`: the threaded TCP server (:class:`BridgeServer`, :func:`warm_up`).
* :mod:`.env_policy`: a policy trained through the PettingZoo env (``act(obs)`` ->
  gridnet action) as a bridge player (:class:`EnvPolicyPlayer`).
* :mod:`.client`: the Java side in Python (:class:`SocketAIClient`, :func:`play_through`),
  for checking and timing a server without Java.

Example:
    >>> from innatecoder.envs.microrts.bots import make_bot
    >>> from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
    >>> from innatecoder.envs.microrts.maps import load_map
    >>> utt = make_unit_type_table(2)
    >>> session = BridgeSession(make_bot("WorkerRush"))
    >>> session.receive("budget 100 0"), session.receive("utt")
    (['ack'], [])
    >>> session.receive(utt_to_json(utt))
    ['ack']
    >>> state = GameState.from_map(load_map("basesWorkers8x8"), utt)
    >>> session.receive("getAction 0"), len(session.receive(state_to_json(state))[0]) > 2
    ([], True)
"""

from .client import SocketAIClient, play_through
from .convert import (
    BridgeFormatError,
    Constants,
    actions_from_json,
    actions_to_json,
    state_from_json,
    state_to_json,
    utt_from_json,
    utt_to_json,
)
from .env_policy import EnvPolicyPlayer, env_observation
from .protocol import (
    ACK,
    DEFAULT_HOST,
    DEFAULT_PORT,
    MAX_MESSAGE_BYTES,
    Command,
    ProtocolError,
    parse_command,
)
from .server import DEFAULT_IDLE_TIMEOUT, DEFAULT_MAX_CLIENTS, BridgeServer, warm_up
from .session import BridgeSession, Player, as_player

__all__ = [
    "ACK",
    "BridgeFormatError",
    "BridgeServer",
    "BridgeSession",
    "Command",
    "Constants",
    "DEFAULT_HOST",
    "DEFAULT_IDLE_TIMEOUT",
    "DEFAULT_MAX_CLIENTS",
    "DEFAULT_PORT",
    "EnvPolicyPlayer",
    "MAX_MESSAGE_BYTES",
    "Player",
    "ProtocolError",
    "SocketAIClient",
    "actions_from_json",
    "actions_to_json",
    "as_player",
    "env_observation",
    "parse_command",
    "play_through",
    "state_from_json",
    "state_to_json",
    "utt_from_json",
    "utt_to_json",
    "warm_up",
]
