"""The program VAE: shipped weights, constrained decoding, training and resuming."""

import json

import pytest

torch = pytest.importorskip("torch")

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from innatecoder.agents.latent import default_weights_path  # noqa: E402
from innatecoder.agents.latent.training import (  # noqa: E402
    TrainConfig,
    reconstruction_accuracy,
    train_vae,
)
from innatecoder.agents.latent.vae import (  # noqa: E402
    ProgramVAE,
    VAEConfig,
    WeightsError,
    load_vae,
)
from innatecoder.dsl.karel import parse  # noqa: E402

#: The shipped weights must reconstruct at least this share of their held-out
#: programs exactly (greedy decode of the posterior mean). Measured: 0.694 on the 500
#: shipped in held_out.txt, 0.706 on all 5,000 held out (vae.json).
ROUND_TRIP_THRESHOLD = 0.65

WEIGHTS = default_weights_path()


@pytest.fixture(scope="module")
def vae():
    """The shipped VAE."""
    return load_vae()


def test_shipped_weights_round_trip_held_out_programs(vae):
    """Held-out programs decode back exactly from their mean (over 65% of them)."""
    lines = (WEIGHTS.parent / "held_out.txt").read_text().splitlines()
    programs = [parse(t) for t in lines]
    accuracy = reconstruction_accuracy(vae, programs)
    recorded = json.loads((WEIGHTS.parent / "vae.json").read_text())
    assert accuracy >= ROUND_TRIP_THRESHOLD
    assert recorded["held_out_reconstruction_accuracy"] >= ROUND_TRIP_THRESHOLD


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([0.5, 1.0, 3.0, 10.0]))
def test_random_latents_always_decode_to_valid_programs(vae, seed, scale):
    """Any latent vector, even far from the prior, decodes to a parsable program."""
    g = torch.Generator().manual_seed(seed)
    z = torch.randn(8, vae.config.latent, generator=g) * scale
    for program in vae.decode(z) + vae.decode(z, greedy=False, generator=g):
        assert parse(program.to_leaps()) == program
        assert program.tokens <= 45 and program.depth <= 4
        assert program.max_sequence <= 6


@pytest.mark.parametrize("scale", [0.3, 1.0, 3.0])
def test_batched_decode_writes_the_stepwise_programs(vae, scale):
    """The batched GRU decode gives the plain nn.GRU loop's program for each latent."""
    z = torch.randn(200, vae.config.latent, generator=torch.Generator().manual_seed(7))
    z = z * scale
    assert vae.decode(z) == vae.decode_stepwise(z)


def test_batched_decode_writes_the_stepwise_programs_of_a_cem_population(vae):
    """Near-identical latents (a late CEM population) decode as the stepwise loop does."""
    g = torch.Generator().manual_seed(11)
    mean = torch.randn(vae.config.latent, generator=g)
    z = mean + 0.1 * torch.randn(160, vae.config.latent, generator=g)
    assert vae.decode(z) == vae.decode_stepwise(z)


def test_a_latent_decodes_to_the_same_program_alone_or_in_a_batch(vae):
    """Batch size and company do not change a vector's program (CEM relies on it)."""
    z = torch.randn(40, vae.config.latent, generator=torch.Generator().manual_seed(8))
    together = vae.decode(z)
    assert [vae.decode(v)[0] for v in z[:10]] == together[:10]
    assert vae.decode(z.flip(0)) == together[::-1]


def test_decode_follows_changed_weights():
    """The decoder's cached weight tables are rebuilt after an in-place update."""
    model = load_vae()
    z = torch.randn(30, model.config.latent, generator=torch.Generator().manual_seed(9))
    before = model.decode(z)
    with torch.no_grad():
        while_ = next(p for p in model.codec.grammar.productions if p.name == "WHILE")
        model.out.bias[while_.index] += 50.0
    after = model.decode(z)
    assert after == model.decode_stepwise(z)
    assert after != before


def test_decode_checks_the_latent_shape(vae):
    """A vector of the wrong size is a ValueError naming the expected shape."""
    with pytest.raises(ValueError, match=r"\(B, 256\)"):
        vae.decode(torch.zeros(2, 3))


def test_missing_weights_file_is_a_clear_error(tmp_path):
    """A missing file raises WeightsError naming it."""
    path = tmp_path / "nope.pt"
    with pytest.raises(WeightsError, match="nope.pt does not exist"):
        load_vae(path)


def test_corrupt_weights_file_is_a_clear_error(tmp_path):
    """A file that is not a VAE checkpoint raises WeightsError naming it."""
    path = tmp_path / "bad.pt"
    path.write_bytes(b"not a torch file")
    with pytest.raises(WeightsError, match="bad.pt is corrupt"):
        load_vae(path)


TINY = VAEConfig(latent=8, hidden=16, embed=8)


def test_training_writes_weights_and_resumes(tmp_path):
    """A tiny run writes vae.pt/vae.json/held_out.txt; a rerun resumes its epochs."""
    cfg = TrainConfig(programs=120, held_out=0.25, epochs=1, batch_size=32, seed=3)
    first = train_vae(tmp_path, cfg, TINY, progress=False)
    assert first["epochs"] == 1 and first["held_out_programs"] == 30
    assert 0.0 <= first["held_out_reconstruction_accuracy"] <= 1.0
    load_vae(tmp_path / "vae.pt")
    assert len((tmp_path / "held_out.txt").read_text().splitlines()) == 30
    more = TrainConfig(programs=120, held_out=0.25, epochs=2, batch_size=32, seed=3)
    second = train_vae(tmp_path, more, TINY, progress=False)
    assert second["epochs"] == 2
    assert second["history"][0] == first["history"][0]


def test_resuming_with_other_settings_is_refused(tmp_path):
    """A checkpoint of other settings is a ValueError, not a silent mix."""
    cfg = TrainConfig(programs=60, epochs=1, batch_size=32)
    train_vae(tmp_path, cfg, TINY, progress=False)
    other = TrainConfig(programs=60, epochs=1, batch_size=16)
    with pytest.raises(ValueError, match="other settings"):
        train_vae(tmp_path, other, TINY, progress=False)


def test_train_embedding_command(tmp_path, capsys):
    """``innatecoder karel train-embedding`` trains and prints the record."""
    from innatecoder.agents.cli import main

    out = tmp_path / "emb"
    argv = ["karel", "train-embedding", "--out", str(out), "--programs", "60"]
    argv += ["--epochs", "1", "--latent", "8", "--hidden", "16", "--no-progress"]
    assert main(argv) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["epochs"] == 1 and (out / "vae.pt").is_file()


def test_untrained_model_loss_is_finite():
    """The masked loss has no NaN from padded positions (a bug caught in development)."""
    from innatecoder.agents.latent import training

    model = ProgramVAE(TINY)
    programs = training.sample_dataset(40, 1000, 0, TINY)
    batch = training._collate(model, training._tensors(model, programs))
    loss, rec, kl = training._loss(model, batch, 0.1)
    assert torch.isfinite(loss) and rec > 0
