"""Karel's ``RunMonitor`` and MicroRTS's ``SelfPlayMonitor`` share one run clock."""

from __future__ import annotations

import pytest

from innatecoder.agents import callbacks
from innatecoder.agents.callbacks import CurveRecorder, RunMonitor
from innatecoder.agents.microrts.evaluation import GameCounters
from innatecoder.agents.microrts.run import SelfPlayMonitor
from innatecoder.agents.types import Budget, RunInfo

INFO = RunInfo("a", "env", 0, Budget(10, "games"))


MAKERS = {
    "RunMonitor": lambda cb: RunMonitor(INFO.budget, cb, INFO),
    "SelfPlayMonitor": lambda cb: SelfPlayMonitor(
        INFO.budget, cb, INFO, GameCounters()
    ),
}


@pytest.mark.parametrize("name", list(MAKERS))
def test_start_restarts_the_clock_and_calls_on_start(monkeypatch, name):
    """``seconds`` counts from ``start``, which passes the run's info to ``on_start``."""
    now = iter([100.0, 102.0, 105.0, 107.5])
    monkeypatch.setattr(callbacks.time, "perf_counter", lambda: next(now))
    recorder = CurveRecorder()
    monitor = MAKERS[name](recorder)
    assert monitor.seconds == 2.0
    monitor.start()
    assert monitor.seconds == 2.5
    assert recorder.info == INFO


@pytest.mark.parametrize("name", list(MAKERS))
def test_start_with_an_offset_goes_on_from_it(monkeypatch, name):
    """A resumed run's clock starts at the seconds it had spent, not at zero."""
    now = iter([100.0, 102.0, 105.0])
    monkeypatch.setattr(callbacks.time, "perf_counter", lambda: next(now))
    monitor = MAKERS[name](None)
    monitor.start(30.5)
    assert monitor.seconds == 33.5


@pytest.mark.parametrize("offset", [-1.0, float("inf"), float("nan")])
def test_a_bad_offset_is_refused_naming_it(offset):
    """A negative or non-finite offset is a ValueError naming it."""
    with pytest.raises(ValueError, match=f"got {offset!r}"):
        RunMonitor(INFO.budget, None, INFO).start(offset)


@pytest.mark.parametrize("name", list(MAKERS))
def test_a_bad_callback_is_refused_naming_it(name):
    """Both monitors refuse a callback that is not one, with ``as_callback``'s message."""
    with pytest.raises(TypeError, match="callback must be None, a BaseCallback.*got 5"):
        MAKERS[name](5)
