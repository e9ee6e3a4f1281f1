"""Run a grid of (task, agent, seed) runs: in-process, in a process pool or on Ray.

Finished runs on disk are skipped, so an interrupted sweep resumes where it stopped; a run
that was cut off mid-way starts again from scratch (runs are deterministic per seed, so the
result is the same as if it had not been interrupted), and so does a finished run whose
files are damaged (named on stderr). Ctrl-C stops the sweep at once: no run is started
after it, the pool's workers are ended, finished runs are kept and ``SweepInterrupted``
is raised. The progress bar counts the budget spent (evaluations, by default) across the
runs in flight, as the workers report it.
"""

from __future__ import annotations

import importlib
import multiprocessing
import queue as queue_module
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Literal

from innatecoder.agents.harness.registry import AgentSpec, resolve_factory
from innatecoder.agents.harness.runs import RunSpec, RunSummary, execute_run
from innatecoder.agents.types import Budget, BudgetLike

__all__ = [
    "EXECUTORS",
    "SweepError",
    "SweepInterrupted",
    "SweepResult",
    "check_env_id",
    "plan_runs",
    "run_sweep",
]

Executor = Literal["process", "ray"]
EXECUTORS: tuple[str, ...] = ("process", "ray")


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did.

    Attributes:
        ran: Runs finished by this call.
        skipped: Runs already finished on disk.
        redone: Finished runs whose files were damaged, and why; they were run again
            (and are in ``ran`` when that succeeded).
    """

    ran: tuple[RunSummary, ...]
    skipped: tuple[RunSpec, ...]
    redone: tuple[tuple[RunSpec, str], ...] = ()


def _failure_lines(failures: Sequence[tuple[RunSpec, BaseException]]) -> str:
    lines = [
        f"{r.task}/{r.agent.label}/seed {r.seed}: {type(e).__name__}: {e}"
        for r, e in failures[:5]
    ]
    more = len(failures) - len(lines)
    return "\n  ".join(lines) + (f"\n  ... and {more} more" if more > 0 else "")


class SweepError(RuntimeError):
    """Some runs raised; the others finished and are on disk.

    Attributes:
        failures: ``(run, exception)`` pairs.
        result: What the sweep did finish.
    """

    def __init__(
        self, failures: Sequence[tuple[RunSpec, BaseException]], result: SweepResult
    ) -> None:
        self.failures = list(failures)
        self.result = result
        super().__init__(
            f"{len(self.failures)} of {len(self.failures) + len(result.ran)} runs failed "
            f"(rerun to retry them; finished runs are kept):\n  "
            + _failure_lines(self.failures)
        )


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped the sweep: nothing was started after it, finished runs are kept.

    A ``KeyboardInterrupt``, so code that does not catch it stops as on any Ctrl-C.

    Attributes:
        result: What the sweep finished before the interrupt.
        not_done: Runs neither finished nor failed (a rerun does them).
        failures: Runs that raised before the interrupt.
    """

    def __init__(
        self,
        result: SweepResult,
        not_done: int,
        failures: Sequence[tuple[RunSpec, BaseException]] = (),
    ) -> None:
        self.result = result
        self.not_done = not_done
        self.failures = list(failures)
        text = (
            f"interrupted: {len(result.ran)} runs finished and kept, {not_done} not done"
            + (f", {len(self.failures)} failed" if self.failures else "")
            + "; rerun the same sweep to resume"
        )
        if self.failures:
            text += ":\n  " + _failure_lines(self.failures)
        super().__init__(text)


def karel_env_id(task: str) -> str:
    """``"Seeder"`` -> ``"Karel-Seeder-v0"``; full ids pass through."""
    if ":" in task or task.startswith("Karel-") or "-v" in task:
        return task
    return f"Karel-{task}-v0"


def check_env_id(env_id: str, task: str | None = None) -> None:
    """Raise a ``ValueError`` listing the valid Karel tasks unless ``env_id`` is registered.

    ``"module:Env-v0"`` ids import their module first, as ``gymnasium.make`` does.
    """
    import gymnasium

    import innatecoder.envs  # noqa: F401  (registers the Karel ids)
    from innatecoder.envs.karel import TASK_NAMES

    module, _, name = env_id.rpartition(":")
    what = f"task {task!r}" if task is not None and task != env_id else "env id"
    hint = f"Karel tasks: {', '.join(TASK_NAMES)}, or a registered gymnasium id"
    if module:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise ValueError(
                f"unknown {what} {env_id!r}: cannot import {module!r} ({exc}); {hint}"
            ) from None
    try:
        gymnasium.spec(name)
    except gymnasium.error.Error:
        raise ValueError(
            f"unknown {what}: {env_id!r} is not a registered env; {hint}"
        ) from None


def _no_repeats(kind: str, items: Sequence[Any]) -> None:
    seen: set[Any] = set()
    twice = [x for x in items if x in seen or seen.add(x)]
    if twice:
        raise ValueError(
            f"{kind} must be distinct (each names its own runs and files), "
            f"but {', '.join(map(repr, dict.fromkeys(twice)))} is listed twice in "
            f"{list(items)}"
        )


def plan_runs(
    tasks: Sequence[str],
    agents: Sequence[AgentSpec],
    seeds: Iterable[int],
    budget: BudgetLike,
    out_dir: str,
    env_id_of_task: Callable[[str], str] = karel_env_id,
    check_env: Callable[[str, str], None] | None = check_env_id,
    domain: str = "karel",
) -> list[RunSpec]:
    """Every (task, agent, seed) of a sweep, tasks outermost.

    Every name is checked here, before any run starts: each task must map to a registered
    env (``check_env``; for MicroRTS ``env_id_of_task`` checks the map), each agent
    target must resolve, and tasks, agent labels and seeds must be distinct (a repeat
    would write the same files twice). ``domain`` goes into every ``RunSpec``.

    Raises:
        ValueError: An empty grid, a repeat or an unknown task or agent (the message
            lists the valid ones).
    """
    if not tasks:
        raise ValueError("a sweep needs at least one task")
    if not agents:
        raise ValueError("a sweep needs at least one agent")
    _no_repeats("tasks", list(tasks))
    _no_repeats("agent labels", [a.label for a in agents])
    seed_list = [int(s) for s in seeds]
    if not seed_list:
        raise ValueError("a sweep needs at least one seed")
    _no_repeats("seeds", seed_list)
    b = Budget.coerce(budget)
    env_ids = {t: env_id_of_task(t) for t in tasks}
    if check_env is not None:
        for t, env_id in env_ids.items():
            check_env(env_id, t)
    for a in agents:
        resolve_factory(a.target)
    return [
        RunSpec(
            task=t,
            env_id=env_ids[t],
            agent=a,
            seed=s,
            budget=b,
            out_dir=out_dir,
            domain=domain,
        )
        for t in tasks
        for a in agents
        for s in seed_list
    ]


class _SweepBar:
    """The sweep's progress bar: budget spent across runs, in the runs' budget unit.

    Runs report what they have spent as they go; a run that ends early (target reached)
    or fails counts its whole budget, so the bar reaches its total when the sweep ends.
    When the runs' units differ, each run counts 1 and moves by its spent fraction.
    """

    def __init__(self, pending: Sequence[RunSpec], show: bool) -> None:
        from tqdm.auto import tqdm

        units = {r.budget.unit for r in pending}
        self.unit = units.pop() if len(units) == 1 else None
        self.sizes = [r.budget.amount if self.unit else 1.0 for r in pending]
        self.amounts = [r.budget.amount for r in pending]
        self.spent = [0.0] * len(pending)
        self.runs = len(pending)
        self.ended = 0
        total = sum(self.sizes)
        whole = self.unit not in (None, "seconds") and float(total).is_integer()
        self.whole = whole
        label = {
            "evaluations": "eval",
            "episodes": "ep",
            "steps": "step",
            "games": "game",
        }
        self.bar = tqdm(
            total=int(total) if whole else total,
            desc="sweep",
            unit=label.get(self.unit or "", "s" if self.unit else "run"),
            disable=not show,
            dynamic_ncols=True,
        )
        self._set_postfix("")

    def _set_postfix(self, last: str) -> None:
        text = f"runs {self.ended}/{self.runs} done" + (f", {last}" if last else "")
        self.bar.set_postfix_str(text, refresh=False)

    def _move(self, index: int, spent: float) -> None:
        spent = min(max(spent, self.spent[index]), self.sizes[index])
        delta = spent - self.spent[index]
        self.spent[index] = spent
        if delta > 0:
            self.bar.update(round(delta) if self.whole else delta)

    def report(self, index: int, used: float) -> None:
        """Run ``index`` has spent ``used`` of its budget (in its unit)."""
        if self.unit is None:
            used = used / self.amounts[index]
        self._move(index, used)

    def end(self, index: int, last: str) -> None:
        """Run ``index`` ended (finished or failed)."""
        self.ended += 1
        self._move(index, self.sizes[index])
        self._set_postfix(last)

    def close(self) -> None:
        """Close the bar."""
        self.bar.close()


def _warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)


def run_sweep(
    runs: Sequence[RunSpec],
    workers: int = 1,
    executor: Executor = "process",
    address: str | None = None,
    progress: bool = True,
) -> SweepResult:
    """Execute the runs that are not finished yet.

    Args:
        runs: From ``plan_runs``.
        workers: Processes in the pool; 1 runs in this process (no pool).
        executor: ``"process"`` (local pool) or ``"ray"`` (needs ``pip install ray``).
        address: Ray cluster address (``None``: start or join a local instance).
        progress: Show a progress bar.

    Raises:
        SweepError: Some runs raised (the others are finished and kept).
        SweepInterrupted: Ctrl-C; what finished is kept and a rerun resumes.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive int, got {workers!r}")
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {EXECUTORS}, got {executor!r}")
    pending: list[RunSpec] = []
    skipped: list[RunSpec] = []
    redone: list[tuple[RunSpec, str]] = []
    for r in runs:
        damage = r.check_files()
        if damage is not None:
            _warn(f"{damage}; redoing that run")
            r.meta_path.unlink(missing_ok=True)  # no longer marked finished
            redone.append((r, damage))
            pending.append(r)
        elif r.meta_path.is_file():
            skipped.append(r)
        else:
            pending.append(r)
    bar = _SweepBar(pending, progress)
    done: list[RunSummary] = []
    failures: list[tuple[RunSpec, BaseException]] = []

    def finished(index: int, outcome: RunSummary | BaseException) -> None:
        spec = pending[index]
        if isinstance(outcome, BaseException):
            failures.append((spec, outcome))
            last = f"{spec.task}/{spec.agent.label}/seed {spec.seed}: failed"
        else:
            done.append(outcome)
            last = (
                f"{outcome.task}/{outcome.agent}/seed {outcome.seed}: "
                f"{outcome.final_return:.3f}"
            )
        bar.end(index, last)

    interrupted = False
    try:
        if executor == "ray":
            _run_ray(pending, address, finished)
        elif workers == 1 or len(pending) <= 1:
            for index, spec in enumerate(pending):

                def report(used: float, index: int = index) -> None:
                    bar.report(index, used)

                try:
                    outcome: RunSummary | BaseException = execute_run(
                        spec, progress=report, progress_interval=0.1
                    )
                except Exception as exc:  # one bad run must not sink the sweep
                    outcome = exc
                finished(index, outcome)
        else:
            _run_pool(pending, workers, bar.report, finished)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
    result = SweepResult(tuple(done), tuple(skipped), tuple(redone))
    if interrupted:
        raise SweepInterrupted(
            result, len(pending) - len(done) - len(failures), failures
        ) from None
    if failures:
        raise SweepError(failures, result)
    return result


Finished = Callable[[int, "RunSummary | BaseException"], None]

#: The pool worker's end of the progress queue. Set once per worker process by
#: ``_init_worker`` (the pool's initializer: a multiprocessing queue can only reach a
#: worker when the worker starts); always ``None`` in the main process.
_worker_progress: Any = None


def _init_worker(progress_queue: Any) -> None:
    """Pool worker set-up: Ctrl-C is the main process's to handle; keep the queue."""
    global _worker_progress
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_progress = progress_queue


def _execute_in_worker(index: int, spec: RunSpec) -> RunSummary:
    progress_queue = _worker_progress

    def report(used: float) -> None:
        if progress_queue is not None:
            progress_queue.put((index, used))

    return execute_run(spec, progress=report)


@contextmanager
def _no_sigint() -> Iterator[None]:
    """Ignore further Ctrl-C while the workers are being ended (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _end_workers(pool: ProcessPoolExecutor) -> None:
    """Terminate the pool's worker processes now, whatever they are running."""
    terminate = getattr(pool, "terminate_workers", None)  # Python 3.14+
    if terminate is not None:
        terminate()
        return
    # Before 3.14 the executor has no public way to end busy workers.
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        if process.is_alive():
            process.terminate()


def _run_pool(
    pending: Sequence[RunSpec],
    workers: int,
    report: Callable[[int, float], None],
    finished: Finished,
) -> None:
    """Keep ``workers`` runs in flight; submit the next only when one ends."""
    context = multiprocessing.get_context("forkserver")
    progress_queue = context.Queue()

    def drain() -> None:
        while True:
            try:
                index, used = progress_queue.get_nowait()
            except queue_module.Empty:
                return
            report(index, used)

    todo = list(enumerate(pending))[::-1]
    running: dict[Future[RunSummary], int] = {}
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=context,
        initializer=_init_worker,
        initargs=(progress_queue,),
    )
    try:
        while todo or running:
            while todo and len(running) < workers:
                index, spec = todo.pop()
                try:
                    running[pool.submit(_execute_in_worker, index, spec)] = index
                except BrokenProcessPool as exc:  # a worker died; the rest can't run
                    finished(index, exc)
                    for index, _ in reversed(todo):
                        finished(index, exc)
                    todo.clear()
            if not running:
                break
            ready, _ = wait(running, timeout=0.25, return_when=FIRST_COMPLETED)
            drain()
            for fut in ready:
                exc = fut.exception()
                finished(running.pop(fut), exc if exc is not None else fut.result())
    except KeyboardInterrupt:
        with _no_sigint():
            _end_workers(pool)
            pool.shutdown(wait=True, cancel_futures=True)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        progress_queue.close()
        progress_queue.cancel_join_thread()


def _execute_elsewhere(spec: RunSpec) -> tuple[RunSummary, dict[str, str]]:
    """Run in a scratch folder of the worker's machine and send the files back."""
    import dataclasses
    import tempfile

    with tempfile.TemporaryDirectory(prefix="innatecoder-run-") as tmp:
        local = dataclasses.replace(spec, out_dir=tmp)
        summary = execute_run(local)
        files = {
            p.name: p.read_text(encoding="utf-8")
            for p in (local.csv_path, local.meta_path)
        }
    return summary, files


def _run_ray(
    pending: Sequence[RunSpec], address: str | None, finished: Finished
) -> None:
    """Run on Ray; the bar moves as runs finish (Ray workers send no progress)."""
    try:
        import ray
    except ImportError:
        raise ValueError(
            "the ray executor needs ray: pip install 'innatecoder[ray]' (or pip install ray)"
        ) from None
    started_here = False
    if not ray.is_initialized():
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
        started_here = True
    waiting: list[Any] = []
    try:
        remote = ray.remote(_execute_elsewhere)
        refs = {remote.remote(s): i for i, s in enumerate(pending)}
        waiting = list(refs)
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1)
            for ref in ready:
                index = refs[ref]
                spec = pending[index]
                try:
                    summary, files = ray.get(ref)
                except (
                    Exception
                ) as exc:  # a failed task (RayTaskError) or a lost worker
                    finished(index, exc)
                    continue
                spec.folder.mkdir(parents=True, exist_ok=True)
                # The curve first, the JSON (the "finished" mark) last.
                for path in (spec.csv_path, spec.meta_path):
                    path.write_text(files[path.name], encoding="utf-8")
                finished(index, summary)
    except KeyboardInterrupt:
        with _no_sigint():
            for ref in waiting:
                ray.cancel(ref, force=True)
        raise
    finally:
        if started_here:
            ray.shutdown()
