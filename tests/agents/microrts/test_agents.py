"""The MicroRTS agents: a tiny 2L run that wins, determinism, errors, options, FM."""

from __future__ import annotations

import random

import pytest

from innatecoder.agents.callbacks import CurveRecorder
from innatecoder.agents.microrts import (
    Arena,
    FoundationModelRTS,
    InnateCoderRTS,
    LISSOnlineRTS,
    LISSRandomRTS,
    RTSPolicy,
    SelfPlaySHC,
    game_budget,
)
from innatecoder.agents.microrts.options import OptionLibrary, distinct_behaviours
from innatecoder.agents.types import Budget
from innatecoder.dsl.microrts import interpreter, parse, sample_program
from innatecoder.dsl.microrts.search import MicroLanguage
from innatecoder.dsl.search import SearchLanguage
from innatecoder.dsl.signatures import dedupe_by_behaviour
from innatecoder.envs import microrts
from innatecoder.envs.microrts.bots import make_bot
from innatecoder.envs.microrts.bots.match import play_game

MAP = "basesWorkers8x8"
TEXTS = [
    "<strategy>for(Unit u){u.attack(Closest)}</strategy>",
    "Harvest first.\n```\nfor(Unit u) {\n  u.harvest(2)\n  u.train(Worker,Up,4)\n}\n```",
    "for(Unit u){u.idle()}",
    "for(Unit u){u.attack(Closest)}",  # a duplicate
    "for(Unit u){u.fly()}",  # does not parse
]


def curve(agent, budget, seed, map_name=MAP):
    """The points of one run, without wall-clock seconds."""
    rec = CurveRecorder()
    points = []
    agent.learn(map_name, budget, seed=seed, callback=[rec, points.append])
    return [
        (p.evaluations, p.episodes, p.steps, p.best_program, p.best_return)
        for p in points
    ]


def test_tiny_2l_run_beats_passive_and_random_biased():
    """400 games of 2L self-play find a program that wins both sides vs both bots."""
    agent = SelfPlaySHC(selfplay="2l", climb_budget=80, max_cycles=1500)
    policy = agent.learn(MAP, 400, seed=0)
    assert isinstance(policy, RTSPolicy)
    assert 400 <= policy.final.episodes < 440
    arena = Arena(MAP)
    for name in ("PassiveAI", "RandomBiasedAI"):
        for bot_seed in (0, 1):

            def bot(name=name, bot_seed=bot_seed):
                return make_bot(name, bot_seed)

            assert arena.pair(policy.program, bot) == (1.0, 1.0), name


@pytest.mark.parametrize("selfplay", ["2l", "ibr", "fp"])
def test_same_seed_same_curve(selfplay):
    """Two runs with one seed give the same curve; another seed another one."""
    agent = SelfPlaySHC(selfplay=selfplay, climb_budget=20, max_cycles=400)
    first = curve(agent, 60, seed=3)
    assert first == curve(agent, 60, seed=3)
    assert first[-1][1] >= 60
    assert [p[:2] for p in first] != [p[:2] for p in curve(agent, 60, seed=4)]


def test_curve_counts_games_pairs_and_cycles():
    """evaluations = pairs, episodes = games, steps = cycles; output and its value."""
    points = []
    SelfPlaySHC(selfplay="ibr", climb_budget=10, max_cycles=300).learn(
        MAP, 30, seed=0, callback=points.append
    )
    last = points[-1]
    assert last.episodes >= 30 and last.evaluations >= last.episodes // 2 - 2
    assert last.steps <= 300 * last.episodes
    assert 0.0 <= last.best_return <= 1.0
    assert points[0].best_program == "e"
    assert all(
        b.episodes >= a.episodes for a, b in zip(points, points[1:], strict=False)
    )


def test_a_program_error_never_crashes_the_search(monkeypatch):
    """Programs whose attack raises lose their games; the run ends normally."""

    def boom(p, u, op):
        raise RuntimeError("broken attack")

    monkeypatch.setitem(interpreter._COMMANDS, "Attack", boom)
    policy = SelfPlaySHC(climb_budget=20, max_cycles=300).learn(MAP, 60, seed=1)
    assert policy.final.episodes >= 60
    assert "attack" not in policy.text


def test_policy_plays_in_the_engine_and_the_env():
    """The returned policy is an engine bot and a PettingZoo player (both sides)."""
    policy = RTSPolicy(parse("for(Unit u){u.attack(Closest)}"))
    result = play_game(Arena(MAP).new_state(), policy.bot(), make_bot("PassiveAI"))
    assert result.winner == 0
    env = microrts.parallel_env(map_name=MAP, none_duration=10)
    _, infos = env.reset(seed=0)
    p1 = policy.for_player(1)
    assert p1.player == 1 and policy.player == 0
    actions = {
        "player_0": policy.act(infos["player_0"]["state"]),
        "player_1": p1.act(infos["player_1"]["state"]),
    }
    env.step(actions)
    assert actions["player_0"].shape == (64, 7)


def test_policy_pickles():
    """The policy crosses process boundaries (it pickles by program)."""
    import pickle

    policy = RTSPolicy(parse("for(Unit u){u.harvest(1)}"), player=1)
    copy = pickle.loads(pickle.dumps(policy))
    assert copy.text == policy.text and copy.player == 1
    assert type(copy.bot()).__name__ == "ProgramBot"


def test_innatecoder_builds_options_from_the_model_programs():
    """Parse (rejects counted), dedupe, signature filter, typed sub-programs."""
    agent = InnateCoderRTS(programs=TEXTS, filter_states=40, climb_budget=10)
    policy = agent.learn(MAP, 24, seed=0)
    report = agent.option_report
    assert (report.answers, report.parsed, report.rejected) == (5, 4, 1)
    assert report.distinct == 3 and report.kept == 3
    assert report.options == len(agent.library) > 3
    assert policy.final.episodes >= 24


def test_lissr_options_come_from_as_many_random_programs():
    """LISS-r samples as many programs as the model's set has distinct ones."""
    agent = LISSRandomRTS(programs=TEXTS, filter_states=20, climb_budget=10)
    agent.learn(MAP, 12, seed=0)
    assert agent.option_report.source == "grammar"
    assert agent.option_report.distinct <= 3
    assert len(agent.library) > 0


def test_lisso_library_grows_from_accepted_programs():
    """LISS-o starts empty and takes the sub-programs of what the driver accepts."""
    agent = LISSOnlineRTS(climb_budget=40, max_cycles=600)
    agent.learn(MAP, 120, seed=0)
    assert len(agent.library) > 0


def test_fm_plays_a_round_robin_and_returns_the_best():
    """FM: every pair both sides; the attacker wins the round robin."""
    points = []
    policy = FoundationModelRTS(programs=TEXTS, max_cycles=600).learn(
        MAP, 100, seed=0, callback=points.append
    )
    assert policy.text == "for(Unit u){u.attack(Closest)}"
    assert points[-1].evaluations == 3  # the three distinct programs' pairs
    assert points[-1].episodes == 6
    with pytest.raises(ValueError, match="FM has nothing to evaluate"):
        FoundationModelRTS(programs=["u.fly()"]).learn(MAP, 10)


def test_fm_stops_at_the_budget():
    """A budget smaller than the round robin ends it early."""
    progs = [sample_program(random.Random(i)).to_text() for i in range(6)]
    policy = FoundationModelRTS(programs=progs, max_cycles=200).learn(MAP, 4, seed=0)
    assert policy.final.episodes == 4


def test_bad_settings_are_clear_errors():
    """Wrong map argument, driver, epsilon, programs: errors that say what."""
    with pytest.raises(TypeError, match="pass its name"):
        SelfPlaySHC().learn(None, 10)
    with pytest.raises(ValueError, match="selfplay must be one of"):
        SelfPlaySHC(selfplay="do")
    with pytest.raises(ValueError, match="epsilon must be in"):
        InnateCoderRTS(epsilon=2)
    with pytest.raises(TypeError, match="programs must be a list"):
        InnateCoderRTS(programs="for(Unit u){u.idle()}")
    with pytest.raises(ValueError, match="unknown map"):
        SelfPlaySHC().learn("NoSuchMap", 10)


def test_bare_budgets_count_games():
    """A number is games; explicit units are kept."""
    assert game_budget(50) == Budget(50, "games")
    assert game_budget("50") == Budget(50, "games")
    assert game_budget("20 evaluations") == Budget(20, "evaluations")
    assert game_budget(Budget(3, "seconds")) == Budget(3, "seconds")


def test_signature_filter_matches_whole_signature_dedupe():
    """The refining filter keeps exactly what whole-signature dedupe keeps."""
    rng = random.Random(5)
    lang = MicroLanguage(MAP, max_cycles=500, rollout_games=2)
    programs = [sample_program(rng, budget=4) for _ in range(25)]
    programs += programs[:3]
    states = lang.behaviour_states(rng, 30, programs)
    assert 0 < len(states) <= 30
    trace = lang.tracer()
    expected = dedupe_by_behaviour(programs, states, trace, mode="signature")
    assert distinct_behaviours(programs, states, trace) == expected
    assert len(expected) < len(set(programs))


def test_language_binding():
    """Load, key, mutation, sub-programs, node replacement, traces, scorer."""
    lang = MicroLanguage(MAP, max_cycles=300)
    assert isinstance(lang, SearchLanguage)
    programs, reasons = lang.load(TEXTS)
    assert len(programs) == 4 and len(reasons) == 1
    attack, harvest = programs[0], programs[1]
    rng = random.Random(0)
    assert lang.mutate(attack, rng) != attack
    kinds = {t for t, _ in lang.subprograms(harvest)}
    assert {"S", "C", "N", "T", "D"} <= kinds
    library = OptionLibrary(lang)
    library.add([harvest])
    assert lang.key(library.mutate(attack, rng)) != lang.key(attack)
    states = lang.behaviour_states(rng, 5, [attack, harvest])
    trace = lang.tracer()
    assert any(trace(attack, s) != trace(harvest, s) for s in states)
    score = lang.scorer([lambda: make_bot("PassiveAI")])(attack)
    assert (score.value, score.episodes) == (1.0, 2)
    answers, source = lang.model_answers("NoWhereToRun9x8")
    assert len(answers) > 50 and source == "corpus:NoWhereToRun9x8/hand"
    assert lang.check_corpus("hand") == "hand"
    for bad in ("", 3):
        with pytest.raises(TypeError, match="corpus must be a corpus name"):
            lang.check_corpus(bad)  # type: ignore[arg-type]
