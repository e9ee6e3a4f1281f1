"""The grammar-derived token codec: no torch needed."""

import random
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from innatecoder.agents.latent.codec import ProgramCodec
from innatecoder.dsl.karel import KAREL_GRAMMAR, parse, sample_program

CODEC = ProgramCodec(KAREL_GRAMMAR)


def test_sampled_programs_round_trip_through_tokens():
    """encode then decode gives the same tree for programs within the limits."""
    rng = random.Random(0)
    for _ in range(300):
        p = sample_program(rng, max_tokens=45)
        assert CODEC.decode(CODEC.encode(p)) == p


def test_the_mask_allows_every_sampled_program():
    """Each token of a DSL sample is allowed by the mask before it (trace succeeds)."""
    rng = random.Random(1)
    for _ in range(300):
        tokens, limits = CODEC.trace(sample_program(rng, max_tokens=45))
        assert len(tokens) == len(limits)


def test_programs_past_the_caps_are_refused():
    """A program over 45 tokens is outside the codec's limits."""
    long = parse("run { " + "move " * 45 + "}")
    with pytest.raises(ValueError, match="outside the codec's limits"):
        CODEC.encode(long)


def test_decode_rejects_incomplete_token_sequences():
    """A token list that stops mid-program is an error, not a partial tree."""
    tokens = CODEC.encode(parse("run { WHILE (frontIsClear) { move } }"))
    with pytest.raises(ValueError, match="ends mid-program"):
        CODEC.decode(tokens[:-1])


def test_decode_rejects_bad_and_overlong_token_sequences():
    """Tokens past a whole program, an empty list and unknown ids are errors."""
    tokens = CODEC.encode(parse("run { move }"))
    with pytest.raises(ValueError, match="runs past the program"):
        CODEC.decode(tokens + tokens)
    with pytest.raises(ValueError, match="ends mid-program"):
        CODEC.decode([])
    with pytest.raises(ValueError, match="not a production id"):
        CODEC.decode([*tokens[:-1], CODEC.vocab_size])


def test_unchecked_decode_builds_the_checked_tree():
    """The decoder's fast path (no slot checks) builds the same trees."""
    rng = random.Random(3)
    for _ in range(200):
        p = sample_program(rng, max_tokens=45)
        tokens = CODEC.encode(p)
        assert CODEC.decode(tokens, check=False) == CODEC.decode(tokens) == p


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32), st.floats(0.0, 1.0))
def test_any_masked_choice_sequence_is_a_valid_program(seed, bias):
    """Picking any allowed token at every step ends as a parsable program in limits."""
    rng = random.Random(seed)
    state = CODEC.new_state()
    for _ in range(CODEC.max_length):
        if state.done:
            break
        allowed = state.mask().nonzero()[0]
        assert len(allowed) > 0
        # compound productions (WHILE, REPEAT, SEQ, IF...) have the lowest ids: biasing
        # towards them drives the decode into the depth, sequence and token caps
        pick = 0 if rng.random() < bias else rng.randrange(len(allowed))
        state.push(int(allowed[pick]))
    assert state.done
    program = CODEC.decode(state.out)
    assert parse(program.to_leaps()) == program
    assert program.tokens <= 45 and program.depth <= 4 and program.max_sequence <= 6


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32), st.floats(0.0, 1.0))
def test_batch_state_masks_match_the_single_state(seed, bias):
    """BatchDecodeState allows exactly what DecodeState allows, row by row, each step."""
    import numpy as np

    rng = random.Random(seed)
    n = 6
    singles = [CODEC.new_state() for _ in range(n)]
    batch = CODEC.new_batch(n)
    rows = np.arange(n)  # the single state behind each batch row
    lengths = {}
    for _ in range(CODEC.max_length):
        done = batch.done
        for row, length in zip(rows[done], batch.length[done], strict=True):
            lengths[int(row)] = int(length)
        batch.keep(~done)
        rows = rows[~done]
        assert [i for i in range(n) if not singles[i].done] == rows.tolist()
        if not len(rows):
            break
        picks = []
        for row, mask in zip(rows, batch.masks(), strict=True):
            assert (mask == singles[row].mask()).all()
            allowed = mask.nonzero()[0]
            picks.append(
                int(allowed[0 if rng.random() < bias else rng.randrange(len(allowed))])
            )
        batch.push(np.array(picks))
        for row, t in zip(rows, picks, strict=True):
            singles[row].push(t)
    assert len(batch) == 0
    assert [lengths[i] for i in range(n)] == [len(s.out) for s in singles]


def test_importing_the_latent_package_does_not_import_torch():
    """innatecoder.agents.latent, cem, ppo and hprl_ppo load torch only when used."""
    code = (
        "import sys, innatecoder.agents, innatecoder.agents.latent, "
        "innatecoder.agents.cem, innatecoder.agents.ppo, innatecoder.agents.hprl_ppo\n"
        "from innatecoder.agents import CEM, PPO, HPRLPPO\n"
        "print('torch' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
