import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from innatecoder.agents.harness import (
    AgentSpec,
    load_curves,
    plan_runs,
    run_sweep,
    write_report,
)
from innatecoder.agents.harness.cli import agent_specs, read_program_file

TOY = str(Path(__file__).with_name("toy_agents.py"))


def toy(name="OpenLoopSearch", label=None, **kwargs):
    return AgentSpec(f"{TOY}:{name}", kwargs, label or name.lower())


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_sweep_writes_one_csv_per_run_and_report(tmp_path):
    """A sweep writes a CSV and JSON per run, then a table and a plot."""
    runs = plan_runs(
        ["Harvester"], [toy(), toy(label="other")], range(2), 5, str(tmp_path)
    )
    result = run_sweep(runs, progress=False)
    assert len(result.ran) == 4 and not result.skipped
    for r in runs:
        rows = read_rows(r.csv_path)
        assert rows and int(rows[-1]["evaluations"]) == 5
        best = [float(x["best_return"]) for x in rows]
        assert best == sorted(best)
        assert json.loads(r.meta_path.read_text())["settings"]["seed"] == r.seed
        assert not r.part_path.exists()
    table, plots = write_report(tmp_path, ("evaluations", "episodes"))
    assert "| Harvester |" in table and "openloopsearch" in table
    assert (tmp_path / "table.csv").read_text().count("\n") == 3
    assert all(p.stat().st_size > 1000 for p in plots)


def test_interrupted_sweep_resumes_without_redoing_finished_runs(tmp_path):
    """A sweep killed mid-run keeps finished runs; the rerun does only the rest."""
    flag = tmp_path / "die"
    flag.touch()
    spec = toy("InterruptedAgent", "agent", flag=str(flag))
    runs = plan_runs(["Seeder"], [spec], range(3), 6, str(tmp_path / "out"))
    with pytest.raises(BaseException) as killed:
        run_sweep(runs, progress=False)
    assert type(killed.value).__name__ == "Killed"
    first = runs[0]
    assert first.csv_path.is_file() and first.meta_path.is_file()
    assert runs[1].part_path.is_file() and not runs[1].csv_path.exists()
    kept = first.csv_path.read_bytes()
    mtime = first.csv_path.stat().st_mtime_ns
    flag.unlink()
    result = run_sweep(runs, progress=False)
    assert [s.seed for s in result.ran] == [1, 2]
    assert [r.seed for r in result.skipped] == [0]
    assert first.csv_path.read_bytes() == kept
    assert first.csv_path.stat().st_mtime_ns == mtime
    assert not runs[1].part_path.exists()
    assert len(load_curves(tmp_path / "out")) == 3


def test_rerun_skips_all_finished_runs(tmp_path):
    """Running the same sweep twice does no work the second time."""
    runs = plan_runs(["Harvester"], [toy()], range(2), 3, str(tmp_path))
    run_sweep(runs, progress=False)
    again = run_sweep(runs, progress=False)
    assert not again.ran and len(again.skipped) == 2


def test_changed_settings_in_same_folder_is_an_error(tmp_path):
    """A finished run with another budget in the folder raises a clear ValueError."""
    run_sweep(plan_runs(["Harvester"], [toy()], [0], 3, str(tmp_path)), progress=False)
    with pytest.raises(ValueError, match="other settings"):
        run_sweep(
            plan_runs(["Harvester"], [toy()], [0], 4, str(tmp_path)), progress=False
        )


def test_agent_that_never_reports_gets_its_policy_evaluated(tmp_path):
    """The harness evaluates a silent agent's policy and writes a one-row curve."""
    (run,) = plan_runs(["Harvester"], [toy("SilentAgent")], [0], 3, str(tmp_path))
    (summary,) = run_sweep([run], progress=False).ran
    rows = read_rows(run.csv_path)
    assert len(rows) == 1 and int(rows[0]["episodes"]) == 16
    assert summary.final_return == pytest.approx(float(rows[0]["best_return"]))


def test_process_pool_gives_same_curves_as_in_process(tmp_path):
    """Two workers produce the same CSV rows (seconds aside) as one."""
    a = plan_runs(["Harvester"], [toy()], range(2), 4, str(tmp_path / "a"))
    b = plan_runs(["Harvester"], [toy()], range(2), 4, str(tmp_path / "b"))
    run_sweep(a, progress=False)
    run_sweep(b, workers=2, progress=False)
    for x, y in zip(a, b, strict=True):

        def strip(rows):
            return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]

        assert strip(read_rows(x.csv_path)) == strip(read_rows(y.csv_path))


def test_ray_executor_runs_a_sweep_on_a_two_worker_cluster(tmp_path):
    """A real two-CPU local Ray cluster runs the sweep and the files come back."""
    if os.environ.get("CI"):
        import ray  # CI installs the ray extra: a missing ray must fail, not skip
    else:
        ray = pytest.importorskip("ray")
    runs = plan_runs(["Harvester"], [toy()], range(2), 3, str(tmp_path))
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        assert ray.cluster_resources().get("CPU") == 2
        result = run_sweep(runs, executor="ray", progress=False)
    finally:
        ray.shutdown()
    assert sorted(s.seed for s in result.ran) == [0, 1]
    for r in runs:
        assert int(read_rows(r.csv_path)[-1]["evaluations"]) == 3
    assert [r.seed for r in run_sweep(runs, progress=False).skipped] == [0, 1]


def test_ray_executor_without_ray_is_a_clear_error(tmp_path, monkeypatch):
    """Without ray, asking for it names the missing package."""
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    runs = plan_runs(["Harvester"], [toy()], [0], 3, str(tmp_path))
    with pytest.raises(ValueError, match="pip install"):
        run_sweep(runs, executor="ray", progress=False)


def test_bad_sweep_arguments_raise_value_error(tmp_path):
    """Empty grids, duplicate labels and bad worker counts are ValueErrors."""
    with pytest.raises(ValueError):
        plan_runs([], [toy()], [0], 3, str(tmp_path))
    with pytest.raises(ValueError, match="distinct"):
        plan_runs(["Seeder"], [toy(), toy()], [0], 3, str(tmp_path))
    with pytest.raises(ValueError, match="workers"):
        run_sweep([], workers=0)
    from innatecoder.agents.harness import build_agent

    with pytest.raises(ValueError, match="unknown agent"):
        build_agent(AgentSpec("nope"))


def test_program_file_reader_takes_both_line_forms(tmp_path):
    """Plain lines and id,"program" lines both give the program text."""
    f = tmp_path / "p.txt"
    f.write_text(
        'DEF run m( move m)\n\n# note\n7,"DEF run m( turnLeft m)"\nrun { move(); }\n'
    )
    assert read_program_file(f) == [
        "DEF run m( move m)",
        "DEF run m( turnLeft m)",
        "run { move(); }",
    ]


def test_agent_specs_route_programs_and_params():
    """--options-file programs go to ic and fm, their count to liss-r; --param sets kwargs."""
    specs = agent_specs(["ic", "liss-r", "shc"], ["shc.k=1000"], ["a", "b"])
    assert specs[0].kwargs == {"programs": ["a", "b"]}
    assert specs[1].kwargs == {"n_programs": 2}
    assert specs[2].kwargs == {"k": 1000}
    with pytest.raises(ValueError, match="AGENT.KEY"):
        agent_specs(["ic"], ["epsilon=0.2"])


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_run_does_not_sink_the_sweep(tmp_path, workers):
    """Other runs finish; the sweep then raises SweepError naming the failed run."""
    from innatecoder.agents.harness import SweepError

    runs = plan_runs(["Harvester"], [toy("FailingAgent")], range(3), 3, str(tmp_path))
    with pytest.raises(
        SweepError, match="seed 1: ValueError: broken on purpose"
    ) as err:
        run_sweep(runs, workers=workers, progress=False)
    assert [r.seed for r, _ in err.value.failures] == [1]
    assert sorted(s.seed for s in err.value.result.ran) == [0, 2]
    assert runs[0].csv_path.is_file() and runs[2].csv_path.is_file()
    assert not runs[1].csv_path.exists()


def _cut_number(text):
    """Cut inside the last row's steps count (the row loses its last fields)."""
    head, last = text.rstrip("\r\n").rsplit("\n", 1)
    evaluations, episodes, steps = last.split(",")[:3]
    return f"{head}\n{evaluations},{episodes},{steps[:-1]}"


CUTS = {
    "inside a number": _cut_number,
    "at a row boundary": lambda t: t[: t.rstrip("\r\n").rindex("\n") + 1],
    "inside the program": lambda t: t.rstrip("\r\n")[:-5],
}


@pytest.mark.parametrize("cut", list(CUTS))
def test_damaged_csv_is_named_and_the_run_redone(tmp_path, capsys, cut):
    """A finished run's CSV cut anywhere is reported by path and run again, as before."""
    runs = plan_runs(["Harvester"], [toy()], range(2), 6, str(tmp_path))
    run_sweep(runs, progress=False)
    damaged = runs[0].csv_path
    good = read_rows(damaged)
    damaged.write_text(CUTS[cut](damaged.read_text()))
    assert read_rows(damaged) != good
    result = run_sweep(runs, progress=False)
    assert str(damaged) in capsys.readouterr().err
    assert [r.seed for r, _ in result.redone] == [0]
    assert [s.seed for s in result.ran] == [0] and len(result.skipped) == 1

    def strip(rows):
        return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]

    assert strip(read_rows(damaged)) == strip(good)
    assert not run_sweep(runs, progress=False).ran


def test_damaged_json_is_named_and_the_run_redone(tmp_path, capsys):
    """A finished run's JSON cut short is reported by path and the run done again."""
    runs = plan_runs(["Harvester"], [toy()], [0], 4, str(tmp_path))
    run_sweep(runs, progress=False)
    meta = runs[0].meta_path
    meta.write_text(meta.read_text()[:-30])
    result = run_sweep(runs, progress=False)
    assert str(meta) in capsys.readouterr().err
    assert len(result.ran) == 1 and json.loads(meta.read_text())["summary"]


def test_report_names_a_damaged_csv(tmp_path):
    """write_report on a cut CSV raises a ValueError naming the file and the line."""
    runs = plan_runs(["Harvester"], [toy()], [0], 6, str(tmp_path))
    run_sweep(runs, progress=False)
    path = runs[0].csv_path
    path.write_text(_cut_number(path.read_text()))
    with pytest.raises(ValueError, match=r"seed_0\.csv, line \d+: .* fields"):
        write_report(tmp_path)


def test_repeated_or_unknown_names_are_refused_before_any_run(tmp_path):
    """Repeats and unknown tasks or agents fail in plan_runs, naming the valid ones."""
    with pytest.raises(ValueError, match="'Harvester' is listed twice"):
        plan_runs(["Harvester", "Harvester"], [toy()], [0], 3, str(tmp_path))
    with pytest.raises(ValueError, match="seeds must be distinct"):
        plan_runs(["Harvester"], [toy()], [0, 0], 3, str(tmp_path))
    with pytest.raises(ValueError, match="unknown task 'Harvestr'.*Seeder"):
        plan_runs(["Harvestr"], [toy()], [0], 3, str(tmp_path))
    with pytest.raises(ValueError, match="unknown agent 'nope'.*shc"):
        plan_runs(["Harvester"], [AgentSpec("nope")], [0], 3, str(tmp_path))
    full = plan_runs(["innatecoder.envs:Karel-Seeder-v0"], [toy()], [0], 3, "x")
    assert full[0].env_id == "innatecoder.envs:Karel-Seeder-v0"
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("workers", [1, 2])
def test_progress_bar_counts_evaluations_during_runs(tmp_path, capsys, workers):
    """The bar counts evaluations as runs go (from pool workers too), not finished runs."""
    import re

    flag = tmp_path / "slow"
    flag.touch()
    spec = toy("SlowAgent", "slow", flag=str(flag), delay=0.06)
    runs = plan_runs(["Harvester"], [spec], range(2), 12, str(tmp_path))
    run_sweep(runs, workers=workers, progress=True)
    bar = capsys.readouterr().err
    counts = {int(n) for n in re.findall(r"\| *(\d+)/24 \[", bar)}
    assert "eval/s" in bar and counts & set(range(1, 12)), bar
    assert max(counts) == 24


def test_sigint_stops_a_pool_sweep_and_the_rerun_resumes(tmp_path):
    """One SIGINT: no run starts after it, workers end, exit 130 says rerun; rerun resumes."""
    flag = tmp_path / "slow"
    flag.touch()
    out = tmp_path / "out"
    folder = out / "runs" / "Harvester" / "SlowAgent"
    name, params = (
        f"{TOY}:SlowAgent",
        [f"SlowAgent.flag={flag}", "SlowAgent.delay=0.15"],
    )
    argv = [
        sys.executable, "-m", "innatecoder.agents", "karel", "compare",
        "--tasks", "Harvester", "--agents", name, "--param", params[0],
        "--param", params[1], "--seeds", "6", "--budget", "10", "--workers", "2",
        "--out", str(out), "--no-progress",
    ]  # fmt: skip

    def seeds(pattern):
        return {p.name.split(".")[0] for p in folder.glob(pattern)}

    proc = subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:  # interrupt with runs finished and two in flight
        while not seeds("seed_*.json") or len(seeds("seed_*.part.csv")) < 2:
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.02)
        started = seeds("seed_*.csv")
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "rerun the same sweep to resume" in err and "Traceback" not in err
    assert seeds("seed_*.csv") == started and len(started) < 6
    time.sleep(0.3)  # the ended workers write nothing more
    assert seeds("seed_*.csv") == started
    kept = seeds("seed_*.json")
    flag.unlink()
    runs = plan_runs(["Harvester"], agent_specs([name], params), range(6), 10, str(out))
    result = run_sweep(runs, progress=False)
    assert {f"seed_{r.seed}" for r in result.skipped} == kept
    assert len(result.ran) == 6 - len(kept) and seeds("seed_*.json") == seeds("*")


def test_plot_says_what_the_shaded_band_is(tmp_path):
    """The figure's caption and the PNG's description name the 95% confidence band."""
    from PIL import Image

    from innatecoder.agents.harness.report import curves_figure

    run_sweep(
        plan_runs(["Harvester"], [toy()], range(2), 3, str(tmp_path)), progress=False
    )
    fig = curves_figure(load_curves(tmp_path))
    texts = " ".join(t.get_text() for t in fig.texts)
    assert "95% confidence interval" in texts.replace("\n", " ")
    (png,) = write_report(tmp_path)[1]
    assert "95% confidence interval" in Image.open(png).text["Description"]
