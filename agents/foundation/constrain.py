"""The DSL grammars as text for constrained decoding (xgrammar, llama.cpp, vLLM)."""

from __future__ import annotations

__all__ = ["LANGUAGES", "program_grammar"]

#: Languages whose grammar can constrain decoding.
LANGUAGES = ("karel", "microrts")


def program_grammar(
    language: str = "karel",
    *,
    dialect: str = "ebnf",
    max_depth: int | None = 4,
    max_sequence: int | None = 6,
    flexible_space: bool = False,
) -> str:
    """The grammar of ``language``'s programs as text, for constrained decoding.

    Args:
        language: ``"karel"`` (brace syntax) or ``"microrts"`` (the printed form).
        dialect: ``"ebnf"`` (xgrammar, vLLM) or ``"gbnf"`` (llama.cpp).
        max_depth: nesting bound (Karel counts ``run`` as 1, as the search does);
            None for the unbounded grammar. Karel's search uses 4.
        max_sequence: most statements in one block (Karel's search: 6).
        flexible_space: allow any whitespace between tokens.

    Raises:
        ValueError: an unknown language, dialect or limit.
    """
    from innatecoder.dsl.grammar import export_grammar

    if language == "karel":
        from innatecoder.dsl.karel.language import BRACE_SURFACE, KAREL_GRAMMAR

        grammar, surface = KAREL_GRAMMAR, BRACE_SURFACE
    elif language == "microrts":
        from innatecoder.dsl.microrts.language import MICRORTS_GRAMMAR, text_surface

        grammar, surface = MICRORTS_GRAMMAR, text_surface()
    else:
        raise ValueError(f"language must be one of {LANGUAGES}, got {language!r}")
    return export_grammar(
        grammar,
        surface,
        dialect=dialect,
        max_depth=max_depth,
        max_sequence=max_sequence,
        flexible_space=flexible_space,
    )
