"""The PettingZoo env: API checks, seeding, encoding, masks, decoding, rewards, opponents."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, seed_test

from innatecoder.envs import microrts
from innatecoder.envs.microrts.engine import GameState, Unit, make_unit_type_table
from innatecoder.envs.microrts.gridnet import action_mask, decode_action, encode_planes
from innatecoder.envs.microrts.snapshot import snapshot

UTT = make_unit_type_table(2)


def test_parallel_api():
    """PettingZoo's parallel_api_test passes on a small map."""
    parallel_api_test(microrts.parallel_env(map_name="NoWhereToRun9x8"), num_cycles=300)


def test_parallel_api_with_decision_points_and_shaped_reward():
    """The API test also passes with skipping and the shaped reward."""
    e = microrts.parallel_env(
        map_name="basesWorkers8x8",
        decision_points=True,
        reward="shaped",
        max_cycles=400,
    )
    parallel_api_test(e, num_cycles=300)


def test_parallel_seed():
    """Two envs reset with one seed produce the same observations, rewards and infos."""
    parallel_seed_test(
        lambda: microrts.parallel_env(map_name="basesWorkers8x8"), num_cycles=200
    )


def test_aec_api_and_seed():
    """The AEC form passes api_test and seed_test."""
    api_test(microrts.env(map_name="NoWhereToRun9x8", max_cycles=200), num_cycles=100)
    seed_test(
        lambda: microrts.env(map_name="NoWhereToRun9x8", max_cycles=200), num_cycles=50
    )


def test_spaces_are_cached_and_shaped_like_gym_microrts():
    """Spaces are built once; 7 choices per cell; 29 planes; 78 mask entries per cell."""
    e = microrts.parallel_env(map_name="basesWorkers16x16A")
    assert e.action_space("player_0") is e.action_space("player_1")
    assert e.observation_space("player_0") is e.observation_space("player_0")
    assert list(e.action_space("player_0").nvec[:7]) == [6, 4, 4, 4, 4, 7, 49]
    assert e.action_space("player_0").shape == (16 * 16 * 7,)
    sp = e.observation_space("player_0")
    assert sp["planes"].shape == (16, 16, 29)
    assert sp["invalid_action_mask"].shape == (256, 78)


def _small_state():
    s = GameState(UTT, 4, 4, [0] * 16, (5, 5))
    s.add_unit(Unit(UTT["Resource"], 0, -1, 0, 0, resources=7))
    s.add_unit(Unit(UTT["Worker"], 1, 0, 1, 0))
    s.add_unit(Unit(UTT["Base"], 2, 0, 1, 1))
    s.add_unit(Unit(UTT["Light"], 3, 1, 2, 0))
    s.add_unit(Unit(UTT["Worker"], 4, 1, 3, 3, resources=2))
    return s


def test_planes_encode_units_relative_to_the_observer():
    """One-hot planes: hp, resources (capped at 4), relative owner, type, action, terrain."""
    s = _small_state()
    p0, p1 = encode_planes(s, 0), encode_planes(s, 1)
    assert p0.dtype == np.uint8 and p0.sum(axis=2).max() == 6
    light = p0[0, 2]
    assert light[4] == 1  # hp 4 -> ">=4"
    assert light[10 + 2] == 1 and p1[0, 2][10 + 1] == 1  # enemy for P0, own for P1
    assert light[13 + 5] == 1  # type Light (id 4) + 1
    resource = p0[0, 0]
    assert resource[5 + 4] == 1 and resource[10 + 0] == 1  # 7 left -> ">=4", no owner
    assert (
        p0[2, 2][0] == 1 and p0[2, 2][13] == 1 and p0[2, 2][27] == 1
    )  # empty free cell


def test_mask_lists_legal_choices_of_idle_units():
    """The mask is the union of a unit's legal actions; busy and enemy cells stay zero."""
    s = _small_state()
    m = action_mask(s, 0)
    worker = m[1]  # cell (1, 0)
    assert list(worker[:6]) == [
        1,
        0,
        1,
        0,
        0,
        1,
    ]  # none, harvest, attack (no free cell? no)
    assert worker[10 + 3] == 1  # harvest left
    assert worker[29 + 3 * 7 + 4] == 1  # attack right (dx=+1, dy=0)
    base = m[1 + 4]
    assert base[4] == 1 and base[22 + 3] == 1  # produce a worker
    assert list(base[18:22]) == [0, 1, 1, 1]  # up is taken by the worker
    assert not m[2].any() and not m[15].any()  # enemy cells


def test_decode_drops_clashing_orders_in_cell_order_and_parks_the_rest():
    """Orders are read in cell order, clashing ones dropped, idle units left get NONE(1)."""
    s = GameState(UTT, 4, 1, [0] * 4, (5, 5))
    a = Unit(UTT["Worker"], 0, 0, 0, 0)
    b = Unit(UTT["Worker"], 1, 0, 2, 0)
    s.add_unit(a)
    s.add_unit(b)
    act = np.zeros((4, 7), dtype=np.int64)
    act[0, 0], act[0, 1] = 1, 1  # a moves right into (1, 0)
    act[2, 0], act[2, 1] = 1, 3  # b moves left into (1, 0): clash, dropped
    orders = decode_action(s, 0, act)
    assert [(u.id, o.type, o.parameter) for u, o in orders] == [(0, 1, 1), (1, 0, 1)]
    with pytest.raises(ValueError, match="component 1 of cell 0"):
        bad = act.copy()
        bad[0, 1] = 4
        decode_action(s, 0, bad)
    with pytest.raises(ValueError, match=r"shape \(28,\) or \(4, 7\)"):
        decode_action(s, 0, np.zeros(5, dtype=np.int64))
    with pytest.raises(TypeError):
        decode_action(s, 0, np.full(28, 0.5))


def test_shaped_reward_counts_issued_harvests():
    """A harvest order earns gym-microrts' resource-gather reward at issue time."""
    e = microrts.parallel_env(map_name="basesWorkers8x8", reward="shaped")
    obs, infos = e.reset(seed=0)
    act = np.zeros((64, 7), dtype=np.int64)
    act[1 + 1 * 8, 0], act[1 + 1 * 8, 2] = (
        2,
        3,
    )  # P0 worker at (1,1): harvest up? no: left
    m = obs["player_0"]["invalid_action_mask"][1 + 8]
    direction = int(np.flatnonzero(m[10:14])[0]) if m[2] else 0
    act[1 + 8, 2] = direction
    _, rewards, _, _, infos = e.step({"player_0": act.reshape(-1), "player_1": None})
    if m[2]:
        assert infos["player_0"]["raw_rewards"][1] == 1.0
        assert rewards["player_0"] == pytest.approx(1.0)
    else:
        assert infos["player_0"]["raw_rewards"][1] == 0.0


def test_info_state_is_a_full_read_only_snapshot():
    """infos[agent]["state"] lists units in engine order with their pending actions."""
    e = microrts.parallel_env(map_name="basesWorkers8x8")
    _, infos = e.reset(seed=1)
    snap = infos["player_0"]["state"]
    assert snap is infos["player_1"]["state"]
    assert snap == snapshot(e.state_now)
    assert [u.type for u in snap.units][:2] == ["Resource", "Resource"]
    assert snap.banks == (5, 5) and snap.time == 0 and snap.max_cycles == 3000
    assert all(u.action is None for u in snap.units)
    with pytest.raises(AttributeError):
        snap.units[0].x = 3  # type: ignore[misc]
    act = np.zeros(64 * 7, dtype=np.int64)
    _, _, _, _, infos = e.step({"player_0": act, "player_1": act})
    assert snap.time == 0 and infos["player_0"]["state"].time == 1


def _golden(map_name, p0, p1):
    import json
    from pathlib import Path

    games = json.loads(
        (Path(__file__).parent / "data" / "bots_java_golden.json").read_text()
    )
    return next(
        g
        for g in games["games"]
        if (g["map"], g["utt_version"], g["p0"], g["p1"]) == (map_name, 2, p0, p1)
    )


@pytest.mark.parametrize("decision_points", [False, True])
def test_gym_env_against_bot_reproduces_java(decision_points):
    """A learner parking its units like PassiveAI ends as Java's PassiveAI vs LightRush."""
    g = _golden("basesWorkers8x8", "PassiveAI", "LightRush")
    e = microrts.single_agent_env(
        "LightRush",
        map_name="basesWorkers8x8",
        decision_points=decision_points,
        none_duration=10,
    )
    assert isinstance(e, gymnasium.Env)
    obs, info = e.reset(seed=0)
    zero = np.zeros(e.action_space.shape, dtype=np.int64)
    steps = 0
    done = False
    while not done:
        obs, reward, term, trunc, info = e.step(zero)
        steps += 1
        done = term or trunc
    assert term and reward == -1.0 and info["winner"] == 1
    assert info["time"] == g["cycles"]
    assert (steps < g["cycles"]) == decision_points
    assert sorted(u.type for u in info["state"].units if u.owner == 1)


def test_gym_env_passes_gymnasium_checker_and_serves_masks():
    """The single-agent env passes gymnasium's check_env and gives MaskablePPO masks."""
    from gymnasium.utils.env_checker import check_env

    e = microrts.single_agent_env(
        "WorkerRush", map_name="NoWhereToRun9x8", max_cycles=50
    )
    check_env(e, skip_render_check=True)
    e.reset(seed=0)
    m = e.action_masks()
    assert m.dtype == bool and m.shape == (9 * 8 * 78,)


def test_decision_points_skip_busy_cycles():
    """With decision_points every step ends in a cycle where some unit is idle."""
    e = microrts.parallel_env(
        map_name="basesWorkers8x8",
        decision_points=True,
        none_duration=10,
        max_cycles=600,
    )
    obs, infos = e.reset(seed=0)
    times = []
    while e.agents:
        acts = {
            a: e.action_space(a).sample(mask=infos[a]["action_mask"]) for a in e.agents
        }
        obs, _, _, _, infos = e.step(acts)
        snap = infos["player_0"]["state"]
        times.append(snap.time)
        if e.agents:
            assert snap.idle_units(0) or snap.idle_units(1)
    assert len(times) < times[-1] / 2


def test_bad_arguments_are_named():
    """Wrong constructor arguments raise clear errors."""
    with pytest.raises(ValueError, match="nowhere"):
        microrts.parallel_env(map_name="nowhere")
    with pytest.raises(ValueError, match="utt_version"):
        microrts.parallel_env(utt_version=7)
    with pytest.raises(ValueError, match="reward"):
        microrts.parallel_env(reward="dense")
    with pytest.raises(ValueError, match="render_mode"):
        microrts.parallel_env(render_mode="human")
    with pytest.raises(ValueError, match="unknown bot"):
        microrts.single_agent_env(opponent="Nobody")
    with pytest.raises(ValueError, match="max_cycles"):
        microrts.parallel_env(max_cycles=0)
    with pytest.raises(TypeError, match="decision_points must be True or False"):
        microrts.parallel_env(decision_points="yes")
    with pytest.raises(TypeError, match="info_state"):
        microrts.single_agent_env(opponent="WorkerRush", info_state=1)


def _both_forms(**kwargs):
    """The two-player env and the single-agent env on one map, for the same checks."""
    return [
        microrts.parallel_env(**kwargs),
        microrts.single_agent_env(opponent="WorkerRush", **kwargs),
    ]


def test_reset_takes_numpy_integer_seeds_and_names_bad_ones():
    """reset(seed=np.int64(3)) equals reset(seed=3); bools, floats, negatives are named."""
    for e in _both_forms(map_name="basesWorkers8x8"):
        e.reset(seed=3)
        a = (
            e.action_space
            if isinstance(e, gymnasium.Env)
            else e.action_space("player_0")
        )
        first = a.sample()
        for seed in (np.int64(3), np.uint16(3), np.int32(3)):
            e.reset(seed=seed)
            assert (a.sample() == first).all()
        for bad in (True, np.bool_(False), 2.0, "3", [3]):
            with pytest.raises(TypeError, match="seed must be an int or None"):
                e.reset(seed=bad)
        with pytest.raises(ValueError, match="seed must be non-negative, got -3"):
            e.reset(seed=-3)


def test_step_takes_only_the_documented_action_shapes():
    """A flat (H*W*7,) or an (H*W, 7) action is read; a transposed (7, H*W) one is refused."""
    e = microrts.parallel_env(map_name="basesWorkers8x8")
    e.reset(seed=0)
    cells = np.zeros((64, 7), dtype=np.int64)
    e.step({"player_0": cells, "player_1": cells.reshape(-1)})
    for shape in ((7, 64), (8, 8, 7)):
        expected = rf"\(448,\) or \(64, 7\).*got shape \({', '.join(map(str, shape))}\)"
        with pytest.raises(ValueError, match=expected):
            e.step({"player_0": np.zeros(shape, np.int64), "player_1": cells})
    g = microrts.single_agent_env(opponent="PassiveAI", map_name="basesWorkers8x8")
    g.reset(seed=0)
    with pytest.raises(ValueError, match=r"got shape \(7, 64\)"):
        g.step(np.zeros((7, 64), np.int64))


def test_step_before_reset_asks_for_reset():
    """A step before the first reset says reset() must come first, not that the game is over."""
    for e in _both_forms(map_name="NoWhereToRun9x8"):
        act = np.zeros(9 * 8 * 7, np.int64)
        step = (
            e.step
            if isinstance(e, gymnasium.Env)
            else (lambda a, e=e: e.step({"player_0": a, "player_1": a}))
        )
        with pytest.raises(
            RuntimeError, match=r"reset\(\) must be called before step\(\)"
        ):
            step(act)


def test_step_after_the_end_says_the_game_is_over():
    """After the last step, another step says the game is over and to call reset()."""
    for e in _both_forms(map_name="NoWhereToRun9x8", max_cycles=2):
        e.reset(seed=0)
        act = np.zeros(9 * 8 * 7, np.int64)
        step = (
            e.step
            if isinstance(e, gymnasium.Env)
            else (lambda a, e=e: e.step({"player_0": a, "player_1": a}))
        )
        step(act)
        step(act)
        with pytest.raises(RuntimeError, match=r"the game is over: call reset\(\)"):
            step(act)


def test_parallel_env_points_opponent_users_to_single_agent_env():
    """parallel_env returns only the two-player env; opponent= names single_agent_env."""
    e = microrts.parallel_env(map_name="NoWhereToRun9x8")
    assert isinstance(e, microrts.MicroRTSParallelEnv)
    with pytest.raises(TypeError, match="single_agent_env"):
        microrts.parallel_env(map_name="NoWhereToRun9x8", opponent="WorkerRush")
    g = microrts.single_agent_env(opponent="WorkerRush", map_name="NoWhereToRun9x8")
    assert isinstance(g, gymnasium.Env) and isinstance(g, microrts.MicroRTSGymEnv)


def test_package_import_stays_light():
    """Importing the MicroRTS package loads neither torch nor matplotlib."""
    import subprocess
    import sys

    code = (
        "import sys, innatecoder.envs.microrts; "
        "print('torch' in sys.modules, 'matplotlib' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["False", "False"]


def _gridnet(state, orders):
    """Encode a bot's orders as a gridnet action (NONE parks for none_duration)."""
    w = state.width
    a = np.zeros((state.width * state.height, 7), dtype=np.int64)
    for u, o in orders:
        c = a[u.x + u.y * w]
        c[0] = o.type
        if o.type in (1, 2, 3):
            c[o.type] = o.parameter
        elif o.type == 4:
            c[4], c[5] = o.parameter, o.unit_type.id
        elif o.type == 5:
            c[6] = (o.y - u.y + 3) * 7 + (o.x - u.x + 3)
    return a.reshape(-1)


def _env_games():
    import json
    from pathlib import Path

    games = json.loads(
        (Path(__file__).parent / "data" / "bots_java_golden.json").read_text()
    )
    return [
        g
        for g in games["games"]
        if g["utt_version"] == 2
        and g["map"] == "basesWorkers8x8"
        and g["p0"] != "PassiveAI"
    ]


@pytest.mark.parametrize("decision_points", [False, True])
@pytest.mark.parametrize("game", _env_games(), ids=lambda g: f"{g['p0']}-{g['p1']}")
def test_bot_through_gridnet_actions_reproduces_java(game, decision_points):
    """A rush bot playing through the env's gridnet actions ends as in Java."""
    e = microrts.single_agent_env(
        game["p1"],
        map_name=game["map"],
        decision_points=decision_points,
        none_duration=10,
        info_action_mask=False,
    )
    e.reset(seed=0)
    me = microrts.make_bot(game["p0"])
    me.reset()
    done = False
    while not done:
        state = e.state_now
        _, _, term, trunc, info = e.step(_gridnet(state, me.get_action(0, state)))
        done = term or trunc
    assert (info["time"], info["winner"]) == (game["cycles"], game["winner"])
    assert info["state"].banks == tuple(game["banks"])


def test_sample_masked_action_draws_only_allowed_values():
    """The vectorised sampler picks, per cell and component, only values the mask allows."""
    from innatecoder.envs.microrts.gridnet import sample_masked_action

    e = microrts.parallel_env(map_name="basesWorkers8x8")
    obs, _ = e.reset(seed=0)
    mask = obs["player_0"]["invalid_action_mask"]
    rng = np.random.default_rng(0)
    bounds = np.cumsum([0, 6, 4, 4, 4, 4, 7, 49])
    seen_types = set()
    for _ in range(50):
        act = sample_masked_action(mask, rng).reshape(64, 7)
        for cell in np.flatnonzero(mask.any(axis=1)):
            for g in range(7):
                part = mask[cell, bounds[g] : bounds[g + 1]]
                if part.any():
                    assert part[act[cell, g]] == 1
            seen_types.add(int(act[cell, 0]))
        assert not act[~mask.any(axis=1)].any()
    assert seen_types == {0, 1, 4}  # wait, move (worker), produce (both)
    with pytest.raises(ValueError, match="shape"):
        sample_masked_action(np.zeros((3, 5)), rng)


def test_engine_and_bots_import_without_pettingzoo():
    """Without pettingzoo the engine and bots still import; the env names say what is missing."""
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['pettingzoo'] = None\n"
        "import innatecoder.envs.microrts as m\n"
        "from innatecoder.envs.microrts.engine import GameState\n"
        "print(m.make_bot('LightRush').name)\n"
        "try:\n    m.parallel_env\nexcept ImportError as e:\n    print(e)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    lines = out.stdout.splitlines()
    assert lines[0] == "LightRush" and "needs pettingzoo" in lines[1]
