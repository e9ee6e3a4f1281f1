"""A deep-RL run cut off and rerun through the harness resumes its checkpoint and CSV."""

import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

import innatecoder.envs  # noqa: E402, F401
from innatecoder.agents.harness.registry import AgentSpec  # noqa: E402
from innatecoder.agents.harness.runs import (  # noqa: E402
    CsvCurveWriter,
    RunSpec,
    execute_run,
    read_curve_csv,
)
from innatecoder.agents.ppo import SB3Trainer  # noqa: E402
from innatecoder.agents.types import Budget, LearningCurvePoint  # noqa: E402

TINY = {
    "n_envs": 2,
    "n_steps": 32,
    "batch_size": 64,
    "n_epochs": 1,
    "eval_max_steps": 30,
    "eval_interval": 64,
    "seeds": [0, 1],
    "target_return": None,
}


class Cut(Exception):
    """Stands for the process being killed."""


def test_interrupted_ppo_run_resumes_its_checkpoint_and_curve(tmp_path, monkeypatch):
    """Rerun after a cut: the curve keeps its rows and training goes on, not over."""
    spec = RunSpec(
        task="Harvester",
        env_id="Karel-Harvester-v0",
        agent=AgentSpec("ppo", TINY),
        seed=0,
        budget=Budget(640, "steps"),
        out_dir=str(tmp_path),
    )
    save = SB3Trainer._checkpoint
    saved = []

    def save_then_die(self, model, improved):
        save(self, model, improved)
        saved.append(model.num_timesteps)
        if len(saved) == 4:
            raise Cut

    monkeypatch.setattr(SB3Trainer, "_checkpoint", save_then_die)
    with pytest.raises(Cut):
        execute_run(spec)
    before = spec.part_path.read_text().splitlines()
    assert len(before) >= 2  # the header and at least the first point
    monkeypatch.setattr(SB3Trainer, "_checkpoint", save)
    learned = []
    from stable_baselines3 import PPO as SB3PPO

    learn = SB3PPO.learn

    def spy(self, *args, **kwargs):
        learned.append(self.num_timesteps)
        return learn(self, *args, **kwargs)

    monkeypatch.setattr(SB3PPO, "learn", spy)
    summary = execute_run(spec)
    after = spec.csv_path.read_text().splitlines()
    assert after[: len(before)] == before  # the rows before the cut, untouched
    assert learned == [256]  # training went on from the checkpoint's 256 steps
    rows = read_curve_csv(spec.csv_path)
    assert rows[-1]["steps"] == summary.steps == 640
    assert rows[-1]["evaluations"] == 10  # one curve point per 64 steps, in all
    assert [r["seconds"] for r in rows] == sorted(r["seconds"] for r in rows)
    assert (spec.folder / "seed_0.checkpoint").is_dir()


def _point(evaluations: int, best: float) -> LearningCurvePoint:
    return LearningCurvePoint(
        evaluations, 16 * evaluations, 100 * evaluations, 1.0, best, improved=True
    )


def test_curve_writer_keeps_sound_rows_up_to_the_checkpoint(tmp_path):
    """Rows past the checkpoint and a row cut off mid-write are dropped on resume."""
    path = tmp_path / "seed_0.part.csv"
    writer = CsvCurveWriter(path)
    for e, best in ((1, 0.1), (2, 0.2), (3, 0.3)):
        writer.write(_point(e, best))
    writer.close()
    path.write_text(path.read_text() + "4,64,400,1.0,0.")  # a kill mid-row
    resumed = CsvCurveWriter(path, keep_upto=2)
    resumed._on_start(None)  # type: ignore[arg-type]
    resumed._on_evaluation(_point(3, 0.25))
    resumed.close()
    rows = read_curve_csv(path)
    assert [(r["evaluations"], r["best_return"]) for r in rows] == [
        (1, 0.1),
        (2, 0.2),
        (3, 0.25),
    ]
    assert resumed.kept == 2
