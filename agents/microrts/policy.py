"""The policy a MicroRTS agent returns: its final program, as a bot or an env player.

>>> from innatecoder.dsl.microrts import parse
>>> p = RTSPolicy(parse("for(Unit u){u.harvest(1)}"))
>>> p.text
'for(Unit u){u.harvest(1)}'
>>> type(p.bot()).__name__
'ProgramBot'
"""

from __future__ import annotations

from typing import Any

from innatecoder.agents.types import LearningCurvePoint
from innatecoder.dsl.ast import Node

__all__ = ["RTSPolicy"]


class RTSPolicy:
    """A learned MicroLanguage program.

    Use :meth:`bot` for the engine's game loop (``play_game``), or :meth:`act` in
    ``microrts.parallel_env`` (pass ``infos[agent]["state"]``; :attr:`player` says which
    side it plays, :meth:`for_player` gives one for the other side).

    Args:
        program: The program.
        player: The side :meth:`act` plays (0 or 1).
        final: The run's last learning-curve point, when it came from a run.
        seed: Seeds the ``Random`` target policy.

    Attributes:
        program: The program.
        text: Its printed form.
        final: The run's last learning-curve point (or None).
    """

    def __init__(
        self,
        program: Node,
        player: int = 0,
        final: LearningCurvePoint | None = None,
        seed: int | None = None,
    ) -> None:
        from innatecoder.dsl.microrts.policy import ProgramPolicy

        if not isinstance(program, Node):
            raise TypeError(f"program must be a MicroLanguage tree, got {program!r}")
        self.program = program
        self.text = program.canonical()
        self.final = final
        self.seed = seed
        self._env = ProgramPolicy(program, player, seed)

    @property
    def player(self) -> int:
        """The side :meth:`act` plays."""
        return self._env.player

    def for_player(self, player: int) -> RTSPolicy:
        """The same program playing ``player`` in the env."""
        return RTSPolicy(self.program, player, self.final, self.seed)

    def bot(self, seed: int | None = None) -> Any:
        """A fresh :class:`~innatecoder.dsl.microrts.ProgramBot` for the game loop."""
        from innatecoder.dsl.microrts.interpreter import ProgramBot

        return ProgramBot(self.program, self.seed if seed is None else seed)

    def reset(self) -> None:
        """Start a game in the env."""
        self._env.reset()

    def act(self, observation: Any) -> Any:
        """The gridnet action for ``infos[agent]["state"]`` (a ``GameSnapshot``)."""
        return self._env.act(observation)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by program (the compiled bot is rebuilt), e.g. across processes."""
        return (RTSPolicy, (self.program, self.player, self.final, self.seed))

    def __repr__(self) -> str:
        return f"RTSPolicy({self.text!r}, player={self.player})"
