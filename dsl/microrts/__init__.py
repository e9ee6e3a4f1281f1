"""The MicroLanguage (MicroRTS DSL): grammar, printed and stored forms, sampling, mutation.

The interpreter (:class:`ProgramBot` for the engine's game loop, :class:`ProgramPolicy`
for the PettingZoo env) loads the MicroRTS engine on first use, so importing this
package stays light.

>>> from innatecoder.dsl.microrts import parse
>>> p = parse("for(Unit u){ u.train(Worker,EnemyDir,5); u.harvest(2) }")
>>> p.to_text()
'for(Unit u){u.train(Worker,EnemyDir,5) u.harvest(2)}'
>>> p.to_stored()
'S;For_S;S;S_S;S;C;Train;Worker;EnemyDir;5;S;C;Harvest;2'
"""

from .language import (
    BOOLEANS,
    COMMANDS,
    DIRECTIONS,
    MICRORTS_GRAMMAR,
    NUMBERS,
    PARAMETER_SYMBOLS,
    PLAYER_BOOLEANS,
    RANDOM_POLICY,
    TARGET_PLAYERS,
    TARGET_POLICIES,
    UNIT_TYPES,
    MicroNode,
    seq,
    statements,
)
from .mutation import MAX_MUTATION_BUDGET, Site, apply_site, mutate, mutation_sites
from .parser import find_programs, parse, parse_answer, parse_fragment
from .printer import to_text
from .sampling import (
    DEFAULT_BUDGET,
    sample_boolean,
    sample_command,
    sample_parameter,
    sample_program,
    sample_statement,
)
from .stored import from_stored, to_stored

_LAZY = {
    "ProgramBot": "interpreter",
    "ProgramPolicy": "policy",
    "state_from_snapshot": "policy",
    "encode_orders": "policy",
}


def __getattr__(name: str) -> object:
    """Load the interpreter names on first use (they import the MicroRTS engine)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f".{module}", __name__), name)


#: Short alias of :data:`MICRORTS_GRAMMAR`.
GRAMMAR = MICRORTS_GRAMMAR

__all__ = [
    "UNIT_TYPES",
    "NUMBERS",
    "DIRECTIONS",
    "TARGET_POLICIES",
    "RANDOM_POLICY",
    "TARGET_PLAYERS",
    "COMMANDS",
    "BOOLEANS",
    "PLAYER_BOOLEANS",
    "PARAMETER_SYMBOLS",
    "MICRORTS_GRAMMAR",
    "GRAMMAR",
    "MicroNode",
    "seq",
    "statements",
    "parse",
    "parse_fragment",
    "parse_answer",
    "find_programs",
    "to_text",
    "to_stored",
    "from_stored",
    "DEFAULT_BUDGET",
    "sample_program",
    "sample_statement",
    "sample_command",
    "sample_boolean",
    "sample_parameter",
    "MAX_MUTATION_BUDGET",
    "Site",
    "mutation_sites",
    "apply_site",
    "mutate",
    "ProgramBot",
    "ProgramPolicy",
    "state_from_snapshot",
    "encode_orders",
]
