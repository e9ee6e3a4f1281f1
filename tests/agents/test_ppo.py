"""PPO and HPRL-PPO: the SB3 wiring, budgets, checkpoints and suite policies."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402

import innatecoder.envs  # noqa: E402, F401
from innatecoder.agents import HPRLPPO, PPO, Policy  # noqa: E402
from innatecoder.agents.evaluation import evaluate_policy  # noqa: E402
from innatecoder.agents.hprl_ppo import (  # noqa: E402
    ProgramCompositionEnv,
    batched_decoding,
)
from innatecoder.agents.ppo import small_grid_cnn  # noqa: E402

TINY_PPO = {
    "n_envs": 2,
    "n_steps": 32,
    "batch_size": 64,
    "n_epochs": 1,
    "eval_max_steps": 50,
}


@pytest.mark.parametrize("shape", [(16, 8, 8), (16, 14, 22)])
def test_small_grid_cnn_fits_karel_grids(shape):
    """The extractor takes 8x8 to 14x22 grids of 16 channels (NatureCNN cannot)."""
    space = gym.spaces.Box(0, 1, shape, np.uint8)
    net = small_grid_cnn()(space, features_dim=32)
    out = net(torch.zeros((3, *shape), dtype=torch.uint8))
    assert out.shape == (3, 32)


def test_small_grid_cnn_has_the_same_weights_for_every_grid_size():
    """No weight per cell: the 8x8 and 14x22 extractors have the same parameters."""
    sizes = [
        sum(
            p.numel()
            for p in small_grid_cnn()(gym.spaces.Box(0, 1, s, np.uint8)).parameters()
        )
        for s in [(16, 8, 8), (16, 14, 22)]
    ]
    assert sizes[0] == sizes[1]


def test_small_grid_cnn_reads_the_robot_cell_wherever_it_is():
    """The same surroundings at two positions give the same robot-cell features."""
    space = gym.spaces.Box(0, 1, (16, 8, 8), np.uint8)
    net = small_grid_cnn()(space)
    grids = torch.zeros((2, 16, 8, 8), dtype=torch.uint8)
    grids[:, 5] = 1  # no markers anywhere
    grids[0, 1, 2, 2] = grids[1, 1, 4, 5] = 1  # the robot facing East, two cells
    with torch.no_grad():
        f = net.conv(grids.float())
    assert torch.allclose(f[0, :, 2, 2], f[1, :, 4, 5])
    with pytest.raises(ValueError, match="first 4 channels"):
        small_grid_cnn()(gym.spaces.Box(0, 1, (3, 8, 8), np.uint8))


@pytest.mark.parametrize("shape", [(16, 8, 8), (16, 14, 22)])
def test_small_grid_cnn_reads_the_robot_cell_and_the_map_mean(shape):
    """Its features are the head over (convolutions at the robot's cell, their mean)."""
    space = gym.spaces.Box(0, 1, shape, np.uint8)
    net = small_grid_cnn()(space)
    g = torch.Generator().manual_seed(0)
    grids = (torch.rand((5, *shape), generator=g) < 0.3).to(torch.uint8)
    grids[:, :4] = 0
    for i, cell in enumerate(torch.randint(0, shape[1] * shape[2], (5,), generator=g)):
        grids[i, i % 4].view(-1)[cell] = 1  # one robot per grid, heading i % 4
    with torch.no_grad():
        x = grids.float()
        f = net.conv(x)
        at_robot = (f * x[:, :4].sum(dim=1, keepdim=True)).sum(dim=(2, 3))
        expected = net.head(torch.cat([at_robot, f.mean(dim=(2, 3))], dim=1))
        assert torch.allclose(net(grids), expected, atol=1e-6)


def test_ppo_spends_a_step_budget_and_returns_a_suite_policy():
    """A steps budget stops training there; the policy acts through the env API."""
    points = []
    agent = PPO(eval_interval=64, **TINY_PPO)
    policy = agent.learn(
        "Karel-Harvester-v0", "200 steps", seed=0, callback=points.append
    )
    assert isinstance(policy, Policy)
    assert policy.final.steps == 200 and policy.final.episodes > 0
    assert [p.steps for p in points][-1] == 200
    result = evaluate_policy(policy, "Karel-Harvester-v0", range(4), max_steps=100)
    assert result.episodes == 4
    obs, _ = gym.make("Karel-Harvester-v0").reset(seed=0)
    assert policy.act(obs) in range(5)
    assert policy.act(obs) == int(policy.model.predict(obs, deterministic=True)[0])


def test_ppo_learn_leaves_no_logger_folder_in_the_temp_dir(tmp_path, monkeypatch):
    """learn() writes no SB3-<date> folder (SB3's default logger makes one per call)."""
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    PPO(eval_interval=64, **TINY_PPO).learn("Karel-Harvester-v0", "64 steps", seed=0)
    assert list(tmp_path.glob("SB3-*")) == []


def test_ppo_counts_an_evaluation_as_sixteen_episodes():
    """A budget of 2 evaluations trains for 32 env episodes (+ those ending together)."""
    policy = PPO(eval_interval=10_000, **TINY_PPO).learn(
        "Karel-DoorKey-v0", budget=2, seed=0
    )
    assert 32 <= policy.final.episodes < 32 + TINY_PPO["n_envs"]


def test_ppo_resumes_from_its_checkpoint(tmp_path):
    """A second learn() of the same run continues from the saved counters."""
    agent = PPO(eval_interval=64, checkpoint_dir=tmp_path, **TINY_PPO)
    agent.learn("Karel-Harvester-v0", "128 steps", seed=0)
    assert (tmp_path / "Karel-Harvester-v0-seed0" / "model.zip").is_file()
    again = agent.learn("Karel-Harvester-v0", "128 steps", seed=0)
    assert again.final.steps == 128  # already spent: nothing more to train
    with pytest.raises(ValueError, match="another run"):
        agent.learn("Karel-Harvester-v0", "256 steps", seed=0)


def test_ppo_refuses_an_env_instance():
    """PPO builds its own env copies, so it needs an id."""
    with pytest.raises(TypeError, match="env id"):
        PPO().learn(gym.make("Karel-Harvester-v0"), 10)


def test_composition_env_runs_decoded_programs_in_turn():
    """Each meta-step runs one decoded program; five programs end the episode."""
    agent = HPRLPPO()
    env = ProgramCompositionEnv(
        gym.make("Karel-Harvester-v0", crashable=False), agent.vae, max_programs=5
    )
    env.reset(seed=0)
    ended, steps = False, 0
    while not ended:
        _, _, term, trunc, info = env.step(env.action_space.sample())
        assert info["env_steps"] >= 0
        ended, steps = term or trunc, steps + 1
    assert steps <= 5 and len(env.last_programs) == steps


def test_batched_decoding_steps_like_one_by_one_decoding():
    """Decoding a step's latents in one batch runs the same programs, same rewards."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    vae = HPRLPPO().vae

    def venv():
        return DummyVecEnv(
            [
                lambda: ProgramCompositionEnv(gym.make("Karel-TopOff-v0"), vae)
                for _ in range(4)
            ]
        )

    plain, batched = venv(), batched_decoding(venv(), vae)
    plain.seed(3)
    batched.seed(3)
    assert np.array_equal(plain.reset(), batched.reset())
    rng = np.random.default_rng(0)
    for _ in range(6):
        z = rng.standard_normal((4, vae.config.latent)).astype(np.float32)
        o1, r1, d1, _ = plain.step(z)
        o2, r2, d2, _ = batched.step(z)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2)
        assert np.array_equal(d1, d2)
    programs = [e.last_programs for e in plain.envs]
    assert programs == [e.last_programs for e in batched.venv.envs]


def test_hprl_ppo_learns_within_an_episode_budget():
    """A tiny HPRL-PPO run counts inner episodes and yields a suite policy."""
    agent = HPRLPPO(
        n_envs=2, n_steps=16, n_minibatches=2, eval_interval=32, seeds=range(2)
    )
    policy = agent.learn("Karel-Harvester-v0", "20 episodes", seed=0)
    assert policy.final.episodes >= 20 and policy.final.evaluations >= 1
    result = evaluate_policy(policy, "Karel-Harvester-v0", range(2), max_steps=200)
    assert result.episodes == 2 and 1 <= len(policy.programs) <= 5
    assert agent.entropy_for("Karel-OneStroke-v0") == 0.1
