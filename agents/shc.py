"""SHC: the reference stochastic hill climbing over Karel programs.

Paper: Carvalho et al., "Reclaiming the Source of Programmatic Policies: Programmatic
versus Latent Spaces", ICLR 2024 (prog_policies' ``StochasticHillClimbing2``), the SHC
baseline of Moraes et al., "InnateCoder", 2024.
"""

from __future__ import annotations

from typing import Any

from innatecoder.agents.program_search import HillClimbingAgent

__all__ = ["SHC"]


class SHC(HillClimbingAgent):
    """Stochastic hill climbing in the space of programs, syntax mutations only.

    Paper: Carvalho et al., ICLR 2024 (SHC); InnateCoder's syntax-only baseline.

    From a random program (depth 4, sequences of at most 6, no token cap, as the
    reference), build neighbours one at a time by the reference syntax mutation (a
    random non-root node regrown with depth 2 and sequence 4; the whole program must
    stay within depth 4, sequence 6 and 45 tokens) and move to the first strictly better
    one; when ``k`` neighbours in a row are no better, restart from a fresh random
    program. Stops at return ``target_return`` (1.0) or when the budget is spent.
    Evaluation: mean return over the 16 initial states ``seeds``; a program text is
    evaluated once per run.

    Args:
        k: Neighbours per step (reference code 250; the paper describes 1000).
        best_of_k: Evaluate all ``k`` neighbours and move to the best (the paper's
            description) instead of the first improvement (the reference code).
        **kwargs: ``language`` (Karel by default), ``seeds``, ``make_kwargs``,
            ``target_return``, ``max_depth``, ``max_sequence``, ``max_tokens``,
            ``restart_max_tokens`` (see ``ProgramSearchAgent``).

    Example:
        >>> import innatecoder.envs
        >>> policy = SHC(k=20).learn("Karel-Harvester-v0", budget=30, seed=0)
        >>> policy.final.evaluations <= 30
        True
    """

    name = "SHC"

    def __init__(self, *, k: int = 250, best_of_k: bool = False, **kwargs: Any) -> None:
        super().__init__(k=k, best_of_k=best_of_k, **kwargs)
