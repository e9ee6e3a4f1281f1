"""Programs as token sequences, and the grammar mask that keeps decoding valid.

A program is written as its productions in pre-order (one token per syntax-tree node,
``SEQ`` included), so a token sequence and a tree are one-to-one. The mask at each step
is read off the DSL's own :class:`~innatecoder.dsl.grammar.Grammar`: the slot on top of
the stack of open slots, with the same depth and sequence caps as the DSL's sampler
(``dsl.sampling.grow``), plus a token cap (LEAPS' 45) and a length cap that both leave
room to close every open slot. Any sequence the mask allows therefore ends as a
complete tree within the search limits; no second grammar is written here. The
batched decoder reads the same rules from tables over numbered parser states
(``BatchDecodeState``), built from that grammar when the codec is made.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from innatecoder.dsl.ast import Node
from innatecoder.dsl.grammar import Grammar, Production
from innatecoder.dsl.karel.sampling import MAX_DEPTH, MAX_SEQUENCE, MAX_TOKENS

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

    Row ``i`` holds program ``i``'s stack of open slots, each slot as its parser state
    (slot key, parent depth and child sequence count in one id, see
    ``ProgramCodec.push_states``), and the tokens and nodes the program may still add
    once its open slots are closed. ``masks`` and ``push`` act on every row at once by
    table lookups (``ProgramCodec.mask_index``, ``push_states``) that encode the same
    rules as ``DecodeState``, so one decoder step of a whole population costs a few
    array operations; ``keep`` drops finished rows.

    Args:
        codec: The codec whose grammar and caps apply.
        n: Programs in the batch.
    """

    def __init__(self, codec: ProgramCodec, n: int) -> None:
        self.codec = codec
        # A stack never holds more slots than the nodes still allowed plus one
        # production's slots.
        self.cap = codec.max_length + codec.most_slots + 1
        self.stack = np.zeros((n, self.cap), dtype=np.int64)  # state 0: the root
        self.size = np.ones(n, dtype=np.int64)
        # DecodeState.limits' last two entries, kept up to date by push.
        self.tokens_left = np.full(n, codec.max_tokens - 1, dtype=np.int64)
        self.length_left = np.full(n, codec.max_length - 1, dtype=np.int64)
        self._flat_rows = np.arange(n) * self.cap  # row starts in stack.ravel()

    def __len__(self) -> int:
        return len(self.size)

    @property
    def done(self) -> np.ndarray:
        """Bool per row: every slot of that program is filled."""
        return self.size == 0

    @property
    def length(self) -> np.ndarray:
        """Tokens pushed so far, per row."""
        return self.codec.max_length - self.length_left - self.size

    def mask_ids(self) -> np.ndarray:
        """Per row, the row of ``ProgramCodec.step_masks`` that applies next.

        Every row must still be open (``done`` false).
        """
        c = self.codec
        top = self.stack.ravel()[self._flat_rows + self.size - 1]
        return c.mask_index[
            top,
            np.minimum(self.tokens_left, c.mask_index.shape[1] - 1),
            np.minimum(self.length_left, c.mask_index.shape[2] - 1),
        ]

    def masks(self) -> np.ndarray:
        """Bool masks ``(rows, V)`` of the productions allowed next (open rows only)."""
        return self.codec.step_masks[self.mask_ids()]

    def push(self, tokens: np.ndarray) -> None:
        """Fill the top slot of every row with its production in ``tokens``.

        Every row must still be open (``keep`` the open ones first).
        """
        c = self.codec
        flat = self.stack.ravel()
        top = self._flat_rows + self.size - 1
        # Every row writes all its push slots; those past its new size are unused.
        opened = c.push_states[tokens, flat[top]]
        flat[top[:, None] + np.arange(c.most_slots)] = opened
        self.size += c.n_slots[tokens] - 1
        self.tokens_left -= c.token_cost[tokens]
        self.length_left -= c.n_slots[tokens]

    def keep(self, rows: np.ndarray) -> None:
        """Drop every row not in ``rows`` (indices or a bool mask), keeping the order."""
        self.stack = self.stack[rows]
        self.size = self.size[rows]
        self.tokens_left = self.tokens_left[rows]
        self.length_left = self.length_left[rows]
        self._flat_rows = np.arange(len(self.size)) * self.cap


class ProgramCodec:
    """Token encoding of a grammar's programs, with the per-step validity mask.

    Args:
        grammar: The DSL's grammar (``innatecoder.dsl.karel.KAREL_GRAMMAR``).
        max_depth: Depth cap, as the DSL's sampler counts it (Karel's search
            limit by default, the reference's 4).
        max_sequence: Most statements in one sequence (Karel's, 6).
        max_tokens: Cap on the program's LEAPS token count (Karel's, 45).
        max_length: Cap on the number of tree nodes (decoder steps).

    Attributes:
        vocab_size: Productions (token ids ``0..len(productions)-1``).
        pad: Id used after a program ends (not a production).
        bos: Id fed to the decoder at the first step (not a production).
        push_states: ``(V, states, most_slots)``: the parser states a production
            opens in each state (see ``_step_tables``).
        step_masks: The distinct step masks ``(masks, V)``.
        mask_index: ``(states, tokens left, length left)`` -> row of ``step_masks``.
    """

    def __init__(
        self,
        grammar: Grammar,
        max_depth: int = MAX_DEPTH,
        max_sequence: int = MAX_SEQUENCE,
        max_tokens: int = MAX_TOKENS,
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
        self.most_slots = max(int(self.n_slots.max()), 1)
        self._step_tables()

    def _step_tables(self) -> None:
        """Number the parser states of ``BatchDecodeState`` and tabulate its steps.

        A parser state is an open slot as ``DecodeState`` holds it: its key, its
        parent's depth and the sequence count its children get; the slots a
        production opens depend on nothing else. Walking from the root slot over every
        production each key allows numbers the reachable states (the root is 0) and
        fills ``push_states[p, s]``: the states production ``p`` opens in state ``s``,
        last slot first (0 past its slots). The mask of a step depends on the key, the
        tokens left and the length left, and the last two matter only up to the
        largest token cost and slot count: ``mask_index[s, tokens, length]`` is the
        row of ``step_masks`` (the distinct masks) for state ``s``.
        """
        prods = self.grammar.productions
        states = [(self.root_key, 0, 0)]
        number = {states[0]: 0}
        pushes: dict[tuple[int, int], list[int]] = {}
        i = 0
        while i < len(states):
            key, depth, seq = states[i]
            for t in np.flatnonzero(self.slot_masks[key]).tolist():
                p = prods[t]
                d = depth + p.depth
                allow_depth = d < self.max_depth
                allow_seq = not (p.sequence and seq + 1 >= self.max_sequence)
                child_seq = seq + 1 if p.sequence else 1
                opened = []
                for slot in range(len(p.slots) - 1, -1, -1):
                    s = (self.key_of[(t, slot, allow_depth, allow_seq)], d, child_seq)
                    if s not in number:
                        if max(d, child_seq) > self.max_length:
                            raise ValueError(
                                f"grammar {self.grammar.start!r}: parser states grow "
                                "without bound (a slot at the depth or sequence cap "
                                "still allows a production that deepens or extends)"
                            )
                        number[s] = len(states)
                        states.append(s)
                    opened.append(number[s])
                pushes[(t, i)] = opened
            i += 1
        self.push_states = np.zeros(
            (self.vocab_size, len(states), self.most_slots), np.int64
        )
        for (t, s), opened in pushes.items():
            self.push_states[t, s, : len(opened)] = opened
        keys = np.array([key for key, _, _ in states])
        costs = np.arange(max(int(self.token_cost.max()), 0) + 1)
        lengths = np.arange(int(self.n_slots.max()) + 1)
        table = (
            self.slot_masks[keys][:, None, None, :]
            & (self.token_cost <= costs[:, None, None])
            & (self.n_slots <= lengths[:, None])
        )
        flat = table.reshape(-1, self.vocab_size)
        self.step_masks, inverse = np.unique(flat, axis=0, return_inverse=True)
        self.mask_index = inverse.reshape(table.shape[:3])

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
