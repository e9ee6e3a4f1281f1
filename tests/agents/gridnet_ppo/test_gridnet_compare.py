"""PPO gridnet as a ``microrts compare`` agent: runs, resume, both experiments, play."""

from __future__ import annotations

import json
import time

import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from innatecoder.agents.callbacks import as_callback  # noqa: E402
from innatecoder.agents.cli import main  # noqa: E402
from innatecoder.agents.gridnet_ppo import GridnetPolicy  # noqa: E402
from innatecoder.agents.gridnet_ppo.network import GridnetNet  # noqa: E402
from innatecoder.agents.gridnet_ppo.rts_agent import (  # noqa: E402
    GridnetPPORTS,
    _Snapshots,
)
from innatecoder.agents.harness import microrts_games  # noqa: E402
from innatecoder.agents.harness.microrts_report import (  # noqa: E402
    GameTable,
    MicroRTSRun,
    run_experiments,
    run_player,
)
from innatecoder.agents.harness.registry import AgentSpec  # noqa: E402
from innatecoder.agents.harness.runs import (  # noqa: E402
    RunSpec,
    execute_run,
    read_curve_csv,
)
from innatecoder.agents.types import Budget  # noqa: E402

MAP = "basesWorkers8x8"
#: A few hundred env steps: 2 self-play games of at most 60 cycles at a time.
TINY = {
    "n_envs": 4,
    "n_steps": 16,
    "batch_size": 64,
    "n_epochs": 1,
    "channels": [4, 8],
    "max_cycles": 60,
    "eval_interval": 32,
    "snapshots": 3,
    "device": "cpu",
}
PARAMS = [
    arg
    for key, value in TINY.items()
    for arg in ("--param", f"ppo.{key}={json.dumps(value)}")
]


class Cut(Exception):
    """Stands for the process being killed."""


@pytest.fixture(scope="module")
def compare_out(tmp_path_factory):
    """One tiny ``microrts compare --agents ppo`` run (no experiments yet)."""
    out = tmp_path_factory.mktemp("compare")
    argv = ["microrts", "compare", "--map", MAP, "--agents", "ppo", *PARAMS]
    argv += ["--seeds", "1", "--games", "6", "--out", str(out)]
    assert main([*argv, "--no-experiments", "--no-progress"]) == 0
    return out


@pytest.fixture
def policy_file(tmp_path):
    """An untrained policy saved as GridnetPolicy.save writes it."""
    return GridnetPolicy(GridnetNet((4, 8), 16)).save(tmp_path / "policy.pt")


def test_compare_with_ppo_writes_snapshot_rows_counted_in_games(compare_out):
    """Rows name saved policies; a self-play game's two seat-episodes count once."""
    folder = compare_out / "runs" / MAP / "ppo"
    rows = read_curve_csv(folder / "seed_0.csv")
    assert len(rows) >= 2
    assert all(r["best_program"].startswith("policy:seed_0.checkpoint/") for r in rows)
    for r in rows:
        assert (folder / r["best_program"].removeprefix("policy:")).is_file()
    games = [r["episodes"] for r in rows]
    assert games == sorted(games) and games[-1] >= 6
    state = json.loads((folder / "seed_0.checkpoint" / "state.json").read_text())
    evaluations, seat_episodes, steps = state["counters"]
    assert (rows[-1]["evaluations"], rows[-1]["steps"]) == (evaluations, steps)
    assert seat_episodes == 2 * rows[-1]["episodes"]
    meta = json.loads((folder / "seed_0.json").read_text())
    assert meta["settings"]["budget"] == {"amount": 6, "unit": "games"}


def test_compare_plays_ppo_final_policy_in_both_experiments(compare_out, monkeypatch):
    """The final PPO policy plays itself, a checkpoint and a rush bot, from each side."""
    seats = []
    play = microrts_games.play_match

    def spy(map_name, bot0, bot1, **kwargs):
        seats.append((type(bot0).__name__, type(bot1).__name__))
        return play(map_name, bot0, bot1, **kwargs)

    monkeypatch.setattr(microrts_games, "play_match", spy)
    result = run_experiments(
        compare_out,
        MAP,
        ["ppo"],
        [0],
        [2, 6],
        progress=False,
        bots=("WorkerRush",),
        max_cycles=200,
    )
    assert ("GridnetBot", "WorkerRush") in seats
    assert ("WorkerRush", "GridnetBot") in seats
    assert 0.0 <= result.tournament["ppo"]["WorkerRush"][0] <= 1.0
    assert result.head_to_head["ppo"]["ppo"] == [0.5]  # itself, from both sides
    lines = (compare_out / "games" / f"{MAP}.cycles200.jsonl").read_text()
    players = [
        p for line in lines.splitlines() for p in json.loads(json.loads(line)["key"])
    ]
    assert all(
        p[1].startswith(f"runs/{MAP}/ppo/seed_0.checkpoint/policies/")
        for p in players
        if p[0] == "policy"
    )
    assert ["bot", "WorkerRush"] in players
    seats.clear()
    run_experiments(
        compare_out,
        MAP,
        ["ppo"],
        [0],
        [2, 6],
        progress=False,
        bots=("WorkerRush",),
        max_cycles=200,
    )
    assert seats == []  # a rerun reads every game back


def _cut_after_first_snapshot(tmp_path, monkeypatch) -> RunSpec:
    """A 6-game PPO run cut right after its first snapshot row (snapshots restored)."""
    spec = RunSpec(
        task=MAP,
        env_id=MAP,
        agent=AgentSpec("innatecoder.agents.gridnet_ppo.rts_agent:GridnetPPORTS", TINY),
        seed=0,
        budget=Budget(6, "games"),
        out_dir=str(tmp_path),
        domain="microrts",
    )
    snap = _Snapshots._snapshot

    def snap_then_die(self, seconds, final):
        rows = len(self.rows)
        go_on = snap(self, seconds, final)
        if len(self.rows) > rows:
            raise Cut
        return go_on

    monkeypatch.setattr(_Snapshots, "_snapshot", snap_then_die)
    with pytest.raises(Cut):
        execute_run(spec)
    monkeypatch.setattr(_Snapshots, "_snapshot", snap)
    return spec


def test_an_interrupted_ppo_run_resumes_its_checkpoint_and_rows(tmp_path, monkeypatch):
    """Cut after the first snapshot row: the rerun keeps it and trains on, not over."""
    spec = _cut_after_first_snapshot(tmp_path, monkeypatch)
    before = spec.part_path.read_text().splitlines()
    assert len(before) == 2  # the header and the first row
    from stable_baselines3 import PPO as SB3PPO

    started = []
    learn = SB3PPO.learn

    def spy(self, *args, **kwargs):
        started.append(self.num_timesteps)
        return learn(self, *args, **kwargs)

    monkeypatch.setattr(SB3PPO, "learn", spy)
    summary = execute_run(spec)
    after = spec.csv_path.read_text().splitlines()
    assert after[:2] == before
    assert started and started[0] > 0  # training went on from the checkpoint
    rows = read_curve_csv(spec.csv_path)
    assert rows[-1]["episodes"] == summary.episodes >= 6
    assert [r["evaluations"] for r in rows] == sorted(r["evaluations"] for r in rows)
    assert [r["seconds"] for r in rows] == sorted(r["seconds"] for r in rows)


@pytest.mark.parametrize("saved", ["state", "old state"])
def test_a_resumed_ppo_run_counts_its_seconds_once(tmp_path, monkeypatch, saved):
    """After a cut the rows' seconds go on from the time spent: not from 0, not twice.

    The cut run is made to have spent 1,000 s more: in state.json's seconds and the
    snapshot rows' clock, or for a checkpoint written before state.json held seconds
    ("old state"), in the rows' clock alone. Every row of the rerun then lies between
    the clock it resumed from and that clock plus the rerun's own wall time; an
    earlier-seconds offset added twice would put them 1,000 s above.
    """
    spec = _cut_after_first_snapshot(tmp_path, monkeypatch)
    folder = spec.folder / "seed_0.checkpoint"
    listed = json.loads((folder / "snapshots.json").read_text())
    for row in listed["snapshots"]:
        row["seconds"] += 1000.0
        row["clock"] += 1000.0
    (folder / "snapshots.json").write_text(json.dumps(listed))
    state = json.loads((folder / "state.json").read_text())
    if saved == "state":
        state["seconds"] += 1000.0
        start = state["seconds"]
    else:
        del state["seconds"]
        start = listed["snapshots"][-1]["clock"]
    (folder / "state.json").write_text(json.dumps(state))
    t0 = time.perf_counter()
    execute_run(spec)
    wall = time.perf_counter() - t0
    rows = read_curve_csv(spec.csv_path)
    assert len(rows) >= 2
    assert rows[0]["seconds"] < 1000.0  # the row kept from before the cut
    for row in rows[1:]:
        assert start <= row["seconds"] <= start + wall, (start, wall, row["seconds"])
    resumed = json.loads((folder / "state.json").read_text())["seconds"]
    assert start <= resumed <= start + wall  # a further resume goes on from here


def _snapshot_file(folder, weights: bytes) -> str:
    """The row a snapshot of a checkpoint holding ``weights`` gets, in a new run."""
    folder.mkdir(parents=True)
    (folder / "state.json").write_text(json.dumps({"counters": [3, 4, 99]}))
    (folder / "policy.pt").write_bytes(weights)
    agent = GridnetPPORTS(checkpoint_dir=folder, device="cpu")
    recorder = _Snapshots(agent, Budget(2, "games"), as_callback(None), None)
    recorder._snapshot(1.0, final=True)
    return recorder.rows[-1]["file"]


def test_a_retrained_run_names_its_snapshots_afresh(tmp_path):
    """Games are keyed by the file's path: other weights at that point, another path.

    A run folder deleted and trained again (other settings) must not reuse the old
    snapshots' names, or the game table would read back the old policies' scores.
    """
    import shutil

    folder = tmp_path / "runs" / MAP / "ppo" / "seed_0.checkpoint"
    first = _snapshot_file(folder, b"weights of the first run")
    shutil.rmtree(folder)
    again = _snapshot_file(folder, b"weights of the first run")
    shutil.rmtree(folder)
    other = _snapshot_file(folder, b"weights of a retrained run")
    assert first == again  # a resume that snapshots the same checkpoint: same row
    assert first.startswith("policy:seed_0.checkpoint/policies/games000002-point00003")
    assert other != first
    assert (folder.parent / other.removeprefix("policy:")).read_bytes() == (
        b"weights of a retrained run"
    )


def test_learn_without_checkpoints_reports_games_and_returns_the_policy():
    """Used directly, the agent counts games and returns the trained policy."""
    points = []
    agent = GridnetPPORTS(**{k: v for k, v in TINY.items() if k != "snapshots"})
    policy = agent.learn(MAP, 2, seed=1, callback=points.append)
    assert isinstance(policy, GridnetPolicy)
    assert points and points[-1].episodes >= 2 and points[-1].best_program is None
    assert policy.final == points[-1]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"opponent": ["self", "WorkerRush"]}, "mixes self-play and bot games"),
        ({"snapshots": 0}, "snapshots must be a positive int"),
    ],
)
def test_bad_settings_are_clear_errors(kwargs, message):
    """A mixed opponent list or a bad snapshot count raises ValueError naming it."""
    with pytest.raises(ValueError, match=message):
        GridnetPPORTS(**kwargs)


def test_a_budget_in_evaluations_is_refused():
    """PPO scores no programs: a budget in evaluations is a clear error."""
    with pytest.raises(ValueError, match="games, steps, episodes or seconds"):
        GridnetPPORTS(device="cpu").learn(MAP, Budget(3, "evaluations"))


def test_policy_rows_become_players_relative_to_the_output_folder(tmp_path):
    """policy:FILE rows resolve under runs/<map>/<agent>/; program rows stay texts."""
    run = MicroRTSRun(MAP, "ppo", 0, (1,), ("policy:seed_0.checkpoint/p.pt",))
    assert run_player(run, run.final_program) == (
        "policy",
        f"runs/{MAP}/ppo/seed_0.checkpoint/p.pt",
    )
    assert run_player(run, "S;Empty") == ("program", "S;Empty")
    table = GameTable(tmp_path / "g.jsonl", MAP)
    a, b = ("policy", "x.pt"), ("program", "S;Empty")
    table.add(a, b, 0.75)
    assert table.get(b, a) == 0.25  # learned policies: one order serves both


def test_a_worker_plays_policy_games_on_one_torch_thread(policy_file, monkeypatch):
    """In a fresh pool worker torch loads with the first policy file: still one thread.

    The worker is stood for by this process with torch unloaded until the policy file
    is read (as a forkserver worker has it); the games must then run on one thread.
    """
    import sys

    import torch

    from innatecoder.agents.harness import microrts_report

    read = microrts_games.read_policy_file

    def read_loading_torch(path):
        monkeypatch.setitem(sys.modules, "torch", torch)
        return read(path)

    threads = []

    def games(map_name, make_a, make_b, max_cycles=None):
        threads.append(torch.get_num_threads())
        return 0.5

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        monkeypatch.setattr(microrts_games, "read_policy_file", read_loading_torch)
        monkeypatch.setattr(microrts_games, "score_both_sides", games)
        monkeypatch.delitem(sys.modules, "torch")
        a, b = ("policy", str(policy_file)), ("bot", "WorkerRush")
        assert microrts_report._play_pair(MAP, a, b) == 0.5
        assert threads == [1]
        assert torch.get_num_threads() == 2  # restored after the games
    finally:
        torch.set_num_threads(before)


def test_play_takes_a_policy_player(policy_file, capsys):
    """microrts play --p0 policy:FILE plays the saved network."""
    argv = ["microrts", "play", "--map", MAP, "--p0", f"policy:{policy_file}"]
    assert main([*argv, "--p1", "PassiveAI", "--max-cycles", "50", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["p0"] == "policy:policy.pt" and out["cycles"] <= 50


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "does not exist"),
        (b"not a torch file", "is not a saved GridnetPPO policy"),
        ("folder", "is a folder"),
    ],
)
def test_bad_policy_files_are_clear_errors(tmp_path, capsys, content, message):
    """A missing, corrupt or folder policy:FILE exits 2 naming the file."""
    path = tmp_path / "policy.pt"
    if content == "folder":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    assert main(["microrts", "play", "--p0", f"policy:{path}"]) == 2
    err = capsys.readouterr().err
    assert message in err and str(path) in err and "Traceback" not in err


def test_serve_refuses_a_missing_or_corrupt_policy(tmp_path, capsys):
    """serve --policy with a bad file exits 2 with one line naming the file."""
    from tests.envs.microrts.bridge.test_bridge_cli import run_cli

    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"\x00garbage")
    for path, message in ((tmp_path / "none.pt", "does not exist"), (bad, "is not")):
        assert run_cli(["serve", "--policy", str(path), "--port", "0"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and str(path) in err
        assert err.count("\n") == 1


def test_serve_policy_answers_get_action_on_loopback(policy_file):
    """The command serves a saved policy: handshake, getAction answers, a whole game."""
    import os
    import signal
    import subprocess
    import sys
    import textwrap

    from innatecoder.envs.microrts.bots import make_bot
    from innatecoder.envs.microrts.bridge import SocketAIClient, play_through
    from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
    from innatecoder.envs.microrts.maps import load_map

    code = textwrap.dedent(
        """
        import argparse, sys
        from innatecoder.agents.cli.microrts_serve import add_serve_parser
        parser = argparse.ArgumentParser()
        add_serve_parser(parser.add_subparsers(dest="command", required=True))
        args = parser.parse_args(sys.argv[1:])
        sys.exit(args.handler(args))
        """
    )
    argv = [sys.executable, "-c", code, "serve", "--policy", str(policy_file)]
    proc = subprocess.Popen(
        [*argv, "--port", "0", "--no-warm-up"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, OMP_NUM_THREADS="1"),
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith(f"serving policy {policy_file} on 127.0.0.1:"), line
        port = int(line.split("127.0.0.1:")[1].split()[0])
        utt = make_unit_type_table(2)
        state = GameState.from_map(load_map(MAP), utt, max_cycles=60)
        with SocketAIClient("127.0.0.1", port) as client:
            client.handshake(utt)
            first = client.get_action(0, state)
            assert isinstance(first, list)  # answered, in the protocol's form
            assert all(unit.player == 0 for unit, _ in first)
            play_through(client.get_action, state, make_bot("PassiveAI"))
            client.game_over(state.winner())
        assert state.time >= 60 or state.gameover()
    finally:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130
    assert "game over" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "text",
    ['{"snapshots": [{"evaluations": 3}]}', '{"snapshots": [7]}', '{"rows": []}', "{"],
)
def test_a_damaged_snapshot_list_is_a_clear_error(tmp_path, text):
    from innatecoder.agents.gridnet_ppo.rts_agent import _read_snapshots

    (tmp_path / "snapshots.json").write_text(text)
    with pytest.raises(ValueError, match="snapshot list .*snapshots.json is damaged"):
        _read_snapshots(tmp_path)


def test_a_bad_policy_file_is_named_once(tmp_path):
    """The reader's error names the file once, with the loader's reason, not its sentence."""
    path = tmp_path / "policy.pt"
    path.write_bytes(b"not a torch file")
    with pytest.raises(ValueError) as info:
        microrts_games.read_policy_file(path)
    message = str(info.value)
    assert message.count("policy.pt") == 1
    assert "is not a saved GridnetPPO policy (" in message
    assert "is not a saved gridnet policy" not in message
