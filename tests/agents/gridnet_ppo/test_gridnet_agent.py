"""GridnetPPO: it learns, it checkpoints and resumes, its policy plays as a bot."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from innatecoder.agents.gridnet_ppo import (  # noqa: E402
    GridnetBot,
    GridnetPolicy,
    GridnetPPO,
    GridnetVecEnv,
)
from innatecoder.agents.gridnet_ppo.encoding import planes_from_state  # noqa: E402
from innatecoder.agents.gridnet_ppo.network import GridnetNet  # noqa: E402
from innatecoder.envs import microrts  # noqa: E402
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table  # noqa: E402

MAP = "basesWorkers8x8"


def _small(**kw) -> GridnetPPO:
    base = dict(n_envs=4, n_steps=32, batch_size=64, eval_interval=128, device="cpu")
    base.update(kw)
    return GridnetPPO(**base)


def _reward_per_step(policy: GridnetPolicy) -> float:
    # 16 games for 400 steps: over 8 games and 200 steps one sampling stream moved
    # the figure by 40% (0.040 against 0.057 for the same untrained network).
    venv = GridnetVecEnv(
        MAP,
        16,
        "PassiveAI",
        seed=123,
        reward="shaped",
        max_cycles=200,
        decision_points=True,
    )
    obs = venv.reset()
    total = 0.0
    for _ in range(400):
        venv.step_async(policy.act_batch(obs["planes"], obs["mask"]))
        obs, rew, _, _ = venv.step_wait()
        total += float(rew.mean())
    return total / 400


def test_tiny_training_run_improves_against_passive_ai():
    """2,048 steps of shaped-reward PPO raise the reward per step against PassiveAI.

    Seeds 0-2 gave 1.20-1.27x, and their untrained networks scored within 5% of
    each other (0.046-0.048), so the test asks for 1.1x.
    """
    agent = GridnetPPO(
        opponent="PassiveAI",
        n_envs=8,
        n_steps=32,
        batch_size=128,
        n_epochs=10,
        learning_rate=3e-3,
        reward="shaped",
        max_cycles=200,
        eval_interval=10**6,
        device="cpu",
    )
    untrained = GridnetPolicy(copy.deepcopy(agent.build_model(MAP, 0).policy.net))
    before = _reward_per_step(untrained)
    trained = agent.learn(MAP, 2048, seed=0)
    after = _reward_per_step(trained)
    assert trained.final.steps == 2048
    assert after > before * 1.1, (before, after)


def test_checkpoints_resume_the_same_run(tmp_path):
    """A second learn() on the same folder continues from the saved step count."""
    points = []
    agent = _small(checkpoint_dir=tmp_path, max_cycles=100)
    agent.learn(MAP, 256, seed=3, callback=lambda p: points.append(p.steps) or True)
    assert points == [128, 256]
    state = json.loads((tmp_path / "state.json").read_text())
    assert state["counters"][2] == 256
    for name in ("model.zip", "policy.pt", "curve.csv"):
        assert (tmp_path / name).is_file()
    points.clear()
    again = _small(checkpoint_dir=tmp_path, max_cycles=100)
    policy = again.learn(
        MAP, 512, seed=3, callback=lambda p: points.append(p.steps) or True
    )
    assert points == [384, 512]
    assert policy.final.steps == 512
    rows = (tmp_path / "curve.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["128", "256", "384", "512"]
    other = _small(checkpoint_dir=tmp_path, max_cycles=100, reward="shaped")
    with pytest.raises(ValueError, match="another run"):
        other.learn(MAP, 1024, seed=3)


def test_a_resumed_run_goes_on_from_its_saved_seconds(tmp_path):
    """The clock continues from state.json's seconds: the curve's, the budget's."""
    _small(checkpoint_dir=tmp_path, max_cycles=100).learn(MAP, 128, seed=3)
    path = tmp_path / "state.json"
    state = json.loads(path.read_text())
    saved = state["seconds"]
    assert saved > 0
    seconds = []
    _small(checkpoint_dir=tmp_path, max_cycles=100).learn(
        MAP, 256, seed=3, callback=lambda p: seconds.append(p.seconds) or True
    )
    assert len(seconds) == 1 and seconds[0] >= saved
    assert json.loads(path.read_text())["seconds"] >= seconds[0]
    rows = (tmp_path / "curve.csv").read_text().splitlines()[1:]
    curve = [float(r.split(",")[2]) for r in rows]
    assert len(curve) == 2 and curve[1] >= saved > 0
    # A run that had spent 100 s has no time left of 60: it trains no further (and a
    # callback that stops at the first point would see one if it did).
    state = json.loads(path.read_text())
    path.write_text(json.dumps({**state, "seconds": 100.0}))
    points = []
    policy = _small(checkpoint_dir=tmp_path, max_cycles=100).learn(
        MAP, "60 seconds", seed=3, callback=lambda p: points.append(p) or False
    )
    assert points == []
    assert policy.final.steps == 256 and policy.final.seconds >= 100.0


def test_a_checkpoint_without_seconds_still_resumes(tmp_path):
    """A state.json written before the seconds were saved resumes, its clock from 0."""
    _small(checkpoint_dir=tmp_path, max_cycles=100).learn(MAP, 128, seed=3)
    path = tmp_path / "state.json"
    state = json.loads(path.read_text())
    state.pop("seconds", None)
    path.write_text(json.dumps(state))
    steps = []
    policy = _small(checkpoint_dir=tmp_path, max_cycles=100).learn(
        MAP, 256, seed=3, callback=lambda p: steps.append(p.steps) or True
    )
    assert steps == [256] and policy.final.steps == 256
    assert json.loads(path.read_text())["seconds"] > 0


def test_policy_acts_on_env_observations_and_plays_as_a_bot(tmp_path):
    """The policy reads the env's dict; saved and loaded, it plays a whole game."""
    torch.manual_seed(0)
    policy = GridnetPolicy(GridnetNet((8, 16)), seed=4)
    env = microrts.parallel_env(map_name="NoWhereToRun9x8")
    obs, _ = env.reset(seed=0)
    a = policy.act(obs["player_0"])
    assert a.shape == env.action_space("player_0").shape
    assert env.action_space("player_0").contains(a.astype(np.int64))
    path = policy.save(tmp_path / "p.pt")
    loaded = GridnetPolicy.load(path, seed=4)
    policy.reset()
    assert np.array_equal(loaded.act(obs["player_0"]), policy.act(obs["player_0"]))
    own = {
        "planes": planes_from_state(env.state_now, 0),
        "mask": obs["player_0"]["invalid_action_mask"],
    }
    policy.reset()
    loaded.reset()
    assert np.array_equal(policy.act(own), loaded.act(obs["player_0"]))
    bot = GridnetBot(path, seed=1)
    state = GameState.from_map(
        microrts.load_map(MAP), make_unit_type_table(2), max_cycles=300, seed=0
    )
    result = microrts.play_game(state, bot, microrts.make_bot("WorkerRush"))
    assert result.cycles <= 300
    assert result.winner in (-1, 0, 1)


def test_saved_policy_errors_name_the_file(tmp_path):
    """A file that is not a saved policy is a ValueError naming it."""
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match="bad.pt"):
        GridnetPolicy.load(bad)
    with pytest.raises(TypeError, match="observation"):
        GridnetPolicy(GridnetNet((8,))).act(np.zeros((8, 8, 29)))
    with pytest.raises(TypeError, match="GridnetPolicy"):
        GridnetBot(42)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_envs": 0}, "n_envs"),
        ({"n_steps": 1.5}, "n_steps"),
        ({"batch_size": 10_000}, "exceeds"),
        ({"gamma": 1.5}, "gamma"),
        ({"learning_rate": 0}, "learning_rate"),
        ({"ent_coef": float("nan")}, "ent_coef"),
        ({"channels": ()}, "channels"),
        ({"channels": (16, -1)}, "channels"),
        ({"opponent": "WorkerRushh"}, "WorkerRushh"),
    ],
)
def test_bad_settings_are_clear_errors(kwargs, match):
    """Each bad setting raises a ValueError naming it."""
    with pytest.raises(ValueError, match=match):
        GridnetPPO(**kwargs)


@pytest.mark.parametrize(
    ("budget", "match"),
    [("10 evaluations", "steps, episodes or seconds"), (-5, "positive")],
)
def test_bad_budgets_are_clear_errors(budget, match):
    """A budget in evaluations, or a negative one, is refused by name."""
    with pytest.raises(ValueError, match=match):
        _small().learn(MAP, budget)


def test_bad_env_settings_surface_from_the_env():
    """An env option the env refuses (reward name) fails before any training."""
    with pytest.raises(ValueError, match="reward"):
        _small(reward="points").learn(MAP, 128)


def test_self_play_and_a_bot_mixture_train_on_16x16():
    """Self-play seats and bot seats train together on a 16x16 map."""
    points = []
    agent = _small(opponent=["self", "RandomBiasedAI"], n_envs=3, batch_size=32)
    policy = agent.learn(
        "basesWorkers16x16A",
        96,
        seed=1,
        callback=lambda p: points.append(p.steps) or True,
    )
    assert points == [96]
    assert policy.final.steps == 96
