"""Programs as token sequences, and the grammar mask that keeps decoding valid.

A program is written as its productions in pre-order (one token per syntax-tree node,
``SEQ`` included), so a token sequence and a tree are one-to-one. The mask at each step
is read off the DSL's own :class:`~innatecoder.dsl.grammar.Grammar`: the slot on top of
the stack of open slots, with the same depth and sequence caps as the DSL's sampler
(``dsl.sampling.grow``), plus a token cap (LEAPS' 45) and a length cap that both leave
room to close every open slot. Any sequence the mask allows therefore ends as a
complete tree within the search limits; no second grammar is written here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from innatecoder.dsl.ast import Node
from innatecoder.dsl.grammar import Grammar, Production

__all__ = ["BatchDecodeState", "DecodeState", "ProgramCodec"]


@dataclass
class _Open:
    """An open slot: which productions may fill it and the context they get."""

    key: int  # row of ProgramCodec.slot_masks
    depth: int  # current depth of the parent node
    child_seq: int  # sequence count a child of this parent receives


class DecodeState:
    """One program being decoded token by token (a stack of open slots)."""

    __slots__ = ("codec", "stack", "tokens", "length", "out")

    def __init__(self, codec: ProgramCodec) -> None:
        self.codec = codec
        self.stack: list[_Open] = [_Open(codec.root_key, 0, 0)]
        self.tokens = 0
        self.length = 0
        self.out: list[int] = []

    @property
    def done(self) -> bool:
        """Whether every slot is filled (the token sequence is a whole program)."""
        return not self.stack

    def mask(self) -> np.ndarray:
        """Bool mask over the vocabulary of the productions allowed next."""
        c = self.codec
        top = self.stack[-1]
        pending = len(self.stack)
        mask = c.slot_masks[top.key].copy()
        mask &= c.token_cost <= c.max_tokens - self.tokens - pending
        mask &= c.n_slots <= c.max_length - self.length - pending
        return mask

    def limits(self) -> tuple[int, int, int]:
        """``(slot key, tokens left, length left)``: the mask's inputs, for batching."""
        c = self.codec
        pending = len(self.stack)
        return (
            self.stack[-1].key,
            c.max_tokens - self.tokens - pending,
            c.max_length - self.length - pending,
        )

    def push(self, token: int) -> None:
        """Fill the top slot with production ``token`` and open its slots."""
        c = self.codec
        top = self.stack.pop()
        p = c.grammar.productions[token]
        self.out.append(token)
        self.tokens += p.tokens
        self.length += 1
        depth = top.depth + p.depth
        if p.slots:
            allow_depth = depth < c.max_depth
            allow_seq = not (p.sequence and top.child_seq + 1 >= c.max_sequence)
            child_seq = top.child_seq + 1 if p.sequence else 1
            for i in range(len(p.slots) - 1, -1, -1):
                key = c.key_of[(p.index, i, allow_depth, allow_seq)]
                self.stack.append(_Open(key, depth, child_seq))


class BatchDecodeState:
    """Many programs decoded in step, as arrays (``DecodeState`` without the Python loop).

    Row ``i`` holds program ``i``'s stack of open slots (key, parent depth, child
    sequence count) and its token and node counts; ``limits`` and ``push`` act on a
    set of rows at once with the same rules as ``DecodeState``, so one decoder step
    of a whole population costs a few array operations.

    Args:
        codec: The codec whose grammar and caps apply.
        n: Programs in the batch.
    """

    def __init__(self, codec: ProgramCodec, n: int) -> None:
        self.codec = codec
        # A stack never holds more slots than the nodes still allowed plus one
        # production's slots.
        cap = codec.max_length + int(codec.n_slots.max()) + 1
        self.keys = np.zeros((n, cap), dtype=np.int64)
        self.depths = np.zeros((n, cap), dtype=np.int64)
        self.child_seq = np.zeros((n, cap), dtype=np.int64)
        self.keys[:, 0] = codec.root_key
        self.size = np.ones(n, dtype=np.int64)
        self.tokens = np.zeros(n, dtype=np.int64)
        self.length = np.zeros(n, dtype=np.int64)

    @property
    def done(self) -> np.ndarray:
        """Bool per row: every slot of that program is filled."""
        return self.size == 0

    def masks(self, rows: np.ndarray) -> np.ndarray:
        """Bool masks ``(len(rows), V)`` of the productions allowed next in ``rows``."""
        c = self.codec
        pending = self.size[rows]
        mask = c.slot_masks[self.keys[rows, pending - 1]]
        tokens_left = c.max_tokens - self.tokens[rows] - pending
        length_left = c.max_length - self.length[rows] - pending
        mask &= c.token_cost <= tokens_left[:, None]
        mask &= c.n_slots <= length_left[:, None]
        return mask

    def push(self, rows: np.ndarray, tokens: np.ndarray) -> None:
        """Fill the top slot of each row in ``rows`` with its production in ``tokens``."""
        c = self.codec
        top = self.size[rows] - 1
        depth = self.depths[rows, top] + c.prod_depth[tokens]
        parent_seq = self.child_seq[rows, top]
        is_seq = c.prod_sequence[tokens]
        allow_depth = (depth < c.max_depth).astype(np.int64)
        allow_seq = (~(is_seq & (parent_seq + 1 >= c.max_sequence))).astype(np.int64)
        # Every row writes all its push slots; those past its new size are unused.
        r = rows[:, None]
        pos = top[:, None] + np.arange(c.push_keys.shape[3])
        self.keys[r, pos] = c.push_keys[tokens, allow_depth, allow_seq]
        self.depths[r, pos] = depth[:, None]
        self.child_seq[r, pos] = np.where(is_seq, parent_seq + 1, 1)[:, None]
        self.tokens[rows] += c.prod_tokens[tokens]
        self.length[rows] += 1
        self.size[rows] = top + c.n_slots[tokens]


class ProgramCodec:
    """Token encoding of a grammar's programs, with the per-step validity mask.

    Args:
        grammar: The DSL's grammar (``innatecoder.dsl.karel.KAREL_GRAMMAR``).
        max_depth: Depth cap, as the DSL's sampler counts it (reference 4).
        max_sequence: Most statements in one sequence (reference 6).
        max_tokens: Cap on the program's LEAPS token count (reference 45).
        max_length: Cap on the number of tree nodes (decoder steps).

    Attributes:
        vocab_size: Productions (token ids ``0..len(productions)-1``).
        pad: Id used after a program ends (not a production).
        bos: Id fed to the decoder at the first step (not a production).
    """

    def __init__(
        self,
        grammar: Grammar,
        max_depth: int = 4,
        max_sequence: int = 6,
        max_tokens: int = 45,
        max_length: int = 64,
    ) -> None:
        for name, cap in (
            ("max_depth", max_depth),
            ("max_sequence", max_sequence),
            ("max_tokens", max_tokens),
            ("max_length", max_length),
        ):
            if isinstance(cap, bool) or not isinstance(cap, int) or cap < 1:
                raise ValueError(f"{name} must be a positive int, got {cap!r}")
        self.grammar = grammar
        self.max_depth = max_depth
        self.max_sequence = max_sequence
        self.max_tokens = max_tokens
        self.max_length = max_length
        prods = grammar.productions
        self.vocab_size = len(prods)
        self.pad = self.vocab_size
        self.bos = self.vocab_size + 1
        self.n_slots = np.array([len(p.slots) for p in prods], dtype=np.int64)
        # Tokens a production adds beyond the one each open slot already reserves.
        self.token_cost = np.array(
            [p.tokens + len(p.slots) - 1 for p in prods], dtype=np.int64
        )
        masks: list[np.ndarray] = []
        self.key_of: dict[tuple[int, int, bool, bool], int] = {}
        for p in prods:
            for i, table in enumerate(p.choices):
                for d in (False, True):
                    for q in (False, True):
                        masks.append(self._mask_of(table[d][q]))
                        self.key_of[(p.index, i, d, q)] = len(masks) - 1
        root = np.zeros(self.vocab_size, dtype=bool)
        root[grammar.start_production.index] = True
        masks.append(root)
        self.root_key = len(masks) - 1
        self.slot_masks = np.stack(masks)
        # The same tables as arrays, for BatchDecodeState.
        self.prod_depth = np.array([p.depth for p in prods], dtype=np.int64)
        self.prod_tokens = np.array([p.tokens for p in prods], dtype=np.int64)
        self.prod_sequence = np.array([p.sequence for p in prods], dtype=bool)
        # push_keys[p, d, q, j]: the j-th slot key pushed for production p (its last
        # slot first, so the first slot ends on top), 0 past its slots.
        most = max(int(self.n_slots.max()), 1)
        self.push_keys = np.zeros((self.vocab_size, 2, 2, most), np.int64)
        for (p_index, i, d, q), key in self.key_of.items():
            j = len(prods[p_index].slots) - 1 - i
            self.push_keys[p_index, int(d), int(q), j] = key

    def _mask_of(self, choice: object) -> np.ndarray:
        mask = np.zeros(self.vocab_size, dtype=bool)
        if choice is not None:
            for p in choice.productions:  # type: ignore[attr-defined]
                mask[p.index] = True
        return mask

    def encode(self, program: Node) -> list[int]:
        """Pre-order production ids of ``program``.

        Raises:
            ValueError: the program is not of this grammar or breaks the caps.
        """
        tokens = [node.production.index for _, node in program.iter_nodes()]
        state = DecodeState(self)
        for t in tokens:
            if state.done or not state.mask()[t]:
                raise ValueError(
                    f"program {program} is outside the codec's limits "
                    f"(depth {self.max_depth}, sequence {self.max_sequence}, "
                    f"{self.max_tokens} tokens, {self.max_length} nodes)"
                )
            state.push(t)
        return tokens

    def trace(self, program: Node) -> tuple[list[int], list[tuple[int, int, int]]]:
        """Tokens of ``program`` and the mask inputs before each one (for training)."""
        tokens = self.encode(program)
        state = DecodeState(self)
        limits = []
        for t in tokens:
            limits.append(state.limits())
            state.push(t)
        return tokens, limits

    def decode(self, tokens: Sequence[int], check: bool = True) -> Node:
        """The tree a complete pre-order token sequence spells.

        Args:
            tokens: Production ids in pre-order.
            check: Verify each child against its slot (a masked decode may skip it:
                the mask already allowed only what the slot takes).

        Raises:
            ValueError: the sequence is not one whole program.
        """
        prods = self.grammar.productions
        make = self.grammar.node_class
        pos = 0

        def build() -> Node:
            nonlocal pos
            if pos >= len(tokens):
                raise ValueError(f"token sequence {list(tokens)} ends mid-program")
            t = int(tokens[pos])
            if not 0 <= t < len(prods):
                raise ValueError(f"token {t} is not a production id")
            p: Production = prods[t]
            pos += 1
            kids = tuple(build() for _ in p.slots)
            return make(p, kids, check=check)

        tree = build()
        if pos != len(tokens):
            raise ValueError(f"token sequence {list(tokens)} runs past the program")
        return tree

    def new_state(self) -> DecodeState:
        """An empty decode (only the root slot is open)."""
        return DecodeState(self)

    def new_batch(self, n: int) -> BatchDecodeState:
        """``n`` empty decodes, stepped together."""
        return BatchDecodeState(self, n)
