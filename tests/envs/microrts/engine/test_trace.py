"""Trace replay: a Java-recorded trace replays exactly; altered traces report the cycle."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import pytest

from innatecoder.envs.microrts.engine import TraceFormatError, read_trace, replay_trace

# Recorded with the Java engine (rts.Trace.toZip) from golden_skirmish_v2_attack_s8's script.
TRACE = Path(__file__).parent / "data" / "trace_skirmish_v2.zip"


def _xml() -> str:
    with zipfile.ZipFile(TRACE) as z:
        return z.read(z.namelist()[0]).decode()


def _write(tmp_path, text, name="t.zip", entries=1):
    p = tmp_path / name
    with zipfile.ZipFile(p, "w") as z:
        for i in range(entries):
            z.writestr(f"trace_{i}.xml", text)
    return p


def test_java_trace_replays_exactly():
    """Every recorded state of the Java trace is reproduced; the game ends as recorded."""
    t = read_trace(TRACE)
    assert t.utt.version == 0 and t.utt["Base"].produce_time == 200
    assert [ty.name for ty in t.utt["Barracks"].produces] == [
        "Light",
        "Heavy",
        "Ranged",
    ]
    r = replay_trace(TRACE)
    assert r.ok and r.first_divergence is None
    assert r.entries_checked == len(t.entries) and r.cycles == t.entries[-1].time == 567
    assert r.winner == 0


def test_altered_trace_reports_first_differing_cycle(tmp_path):
    """Changing one recorded bank value is reported at that entry's cycle."""
    text = _xml()
    when = read_trace(TRACE).entries[200].time
    i = text.index(f'<rts.TraceEntry time = "{when}">')
    j = text.index('<rts.Player ID="1" resources="', i) + len(
        '<rts.Player ID="1" resources="'
    )
    k = text.index('"', j)
    altered = text[:j] + str(int(text[j:k]) + 7) + text[k:]
    r = replay_trace(_write(tmp_path, altered))
    assert not r.ok and r.first_divergence == when
    assert f"cycle {when}" in r.message and "banks" in r.message
    assert r.entries_checked == 200


def test_trace_under_a_different_table_diverges(tmp_path):
    """Swapping the recorded table's Light move time changes the replay."""
    light = 'name="Light" cost="2" hp="4" minDamage="2" maxDamage="2" attackRange="1" '
    old = light + 'produceTime="80" moveTime="8"'
    assert old in _xml()
    text = _xml().replace(old, light + 'produceTime="80" moveTime="9"')
    r = replay_trace(_write(tmp_path, text))
    assert not r.ok and r.first_divergence is not None


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (
            lambda t: t.replace("<rts.Trace>", "<rts.Trace2>").replace(
                "</rts.Trace>", "</rts.Trace2>"
            ),
            "root element",
        ),
        (lambda t: '<!DOCTYPE x [<!ENTITY a "b">]>' + t, "DOCTYPE"),
        (lambda t: t[: len(t) // 2], "well-formed"),
        (lambda t: t.replace('unitType="Worker"', 'unitType="Dragon"', 1), "Dragon"),
        (
            lambda t: t.replace('<rts.TraceEntry time = "0">', "<rts.TraceEntry>", 1),
            "time",
        ),
    ],
)
def test_malformed_traces(tmp_path, mutate, message):
    """Malformed trace documents raise TraceFormatError saying why."""
    with pytest.raises(TraceFormatError, match=message):
        read_trace(_write(tmp_path, mutate(_xml())))


def test_zip_must_hold_one_entry(tmp_path):
    """A zip with two entries is refused; a missing file is FileNotFoundError."""
    with pytest.raises(TraceFormatError, match="exactly one entry"):
        read_trace(_write(tmp_path, _xml(), entries=2))
    with pytest.raises(FileNotFoundError):
        read_trace(tmp_path / "missing.zip")


def test_bare_xml_trace_is_accepted(tmp_path):
    """An unzipped rts.Trace XML file reads the same as the zip."""
    p = tmp_path / "t.xml"
    p.write_text(_xml())
    assert len(read_trace(p).entries) == len(read_trace(TRACE).entries)


MICRORTS_DIR = os.environ.get("MICRORTS_DIR")


@pytest.mark.skipif(not MICRORTS_DIR, reason="set MICRORTS_DIR to a MicroRTS checkout")
def test_official_traces_replay():
    """Every data/traces/**/trace_*.zip of a MicroRTS checkout replays with no divergence."""
    traces = sorted(Path(MICRORTS_DIR, "data", "traces").rglob("trace_*.zip"))
    assert traces, f"no traces under {MICRORTS_DIR}/data/traces"
    bad = [(str(p), r.message) for p in traces if not (r := replay_trace(p)).ok]
    assert bad == []


def test_recorded_python_game_round_trips(tmp_path):
    """A game recorded with TraceRecorder writes, reads back identically and replays."""
    import random

    from innatecoder.envs.microrts.engine import (
        GameState,
        TraceRecorder,
        make_unit_type_table,
        trace_to_xml,
        write_trace,
    )
    from innatecoder.envs.microrts.maps import load_map

    rng = random.Random(5)
    gs = GameState.from_map(
        load_map("basesWorkers8x8"), make_unit_type_table(1), max_cycles=300
    )
    rec = TraceRecorder(gs)
    while not gs.done:
        acts = [[], []]
        for u in gs.units:
            if u.player >= 0 and rng.random() < 0.8:
                acts[u.player].append(
                    (u, rng.choice(gs.legal_actions(u, rng.choice([1, 10]))))
                )
        rec.record(gs, acts[0], acts[1])
        gs.step(acts[0], acts[1])
    trace = rec.finish(gs)
    path = write_trace(trace, tmp_path / "game.zip")
    again = read_trace(path)
    assert trace_to_xml(again) == trace_to_xml(trace)
    assert again.utt["Base"].produce_time == 250
    result = replay_trace(path)
    assert (
        result.ok
        and result.cycles == 300
        and result.entries_checked == len(trace.entries)
    )


def test_written_java_trace_is_byte_compatible():
    """Re-serialising the Java-recorded trace reproduces Java's own XML text."""
    from innatecoder.envs.microrts.engine import trace_to_xml

    assert trace_to_xml(read_trace(TRACE)) == _xml()


def _with_time(text: str, k: int, time: int) -> str:
    """The trace text with entry ``k``'s time set to ``time``."""
    old = f'<rts.TraceEntry time = "{read_trace(TRACE).entries[k].time}">'
    i = text.index(old) if k else text.index('<rts.TraceEntry time = "0">')
    return text[:i] + f'<rts.TraceEntry time = "{time}">' + text[i + len(old) :]


@pytest.fixture
def cycle_budget(monkeypatch):
    """Count GameState.cycle calls and stop a replay that steps through idle cycles."""
    from innatecoder.envs.microrts.engine import GameState

    calls = [0]
    real = GameState.cycle

    def counted(self):
        calls[0] += 1
        if calls[0] > 20_000:
            raise RuntimeError("the replay stepped through idle cycles one by one")
        return real(self)

    monkeypatch.setattr(GameState, "cycle", counted)
    return calls


def test_replay_jumps_to_a_far_last_entry(tmp_path, cycle_budget):
    """A last entry at Java's largest int time replays at a cost per action, not per cycle.

    A Light still walking at the recorded end arrives long before, so the far entry
    reports the same difference as one 400 cycles on.
    """
    n = len(read_trace(TRACE).entries)
    far = replay_trace(_write(tmp_path, _with_time(_xml(), n - 1, 2**31 - 1)))
    near = replay_trace(_write(tmp_path, _with_time(_xml(), n - 1, 567 + 400), "n.zip"))
    assert cycle_budget[0] < 3_000
    assert (far.first_divergence, far.cycles, far.entries_checked) == (
        2**31 - 1,
        2**31 - 1,
        n - 1,
    )
    assert far.message.replace(str(2**31 - 1), "T") == near.message.replace("967", "T")
    assert "Light" in far.message and far.winner == 0


def test_jumping_over_idle_cycles_equals_cycling():
    """Between orders, the replay's jump lands on the state of cycling one at a time."""
    import random

    from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
    from innatecoder.envs.microrts.engine.trace import _run_until
    from innatecoder.envs.microrts.maps import load_map

    rng = random.Random(3)
    gs = GameState.from_map(load_map("basesWorkers8x8"), make_unit_type_table(2))
    for _ in range(40):
        acts = [[], []]
        for u in gs.units:
            if u.player >= 0 and gs.is_idle(u):
                acts[u.player].append((u, rng.choice(gs.legal_actions(u, 5))))
        gs.issue(acts[0], 0)
        gs.issue(acts[1], 1)
        gap = rng.choice((1, 3, 17, 60))
        stepped = gs.clone()
        for _ in range(gap):
            stepped.cycle()
        _run_until(gs, gs.time + gap)
        assert gs.time == stepped.time
        assert gs.repeat_key() == stepped.repeat_key()
        assert gs.to_map() == stepped.to_map()


def test_replay_of_a_far_middle_entry_reports_the_gap(tmp_path, cycle_budget):
    """An entry moved far ahead is compared there, quickly, and reported at that cycle."""
    r = replay_trace(_write(tmp_path, _with_time(_xml(), 10, 2**31 - 1)))
    assert (r.ok, r.first_divergence, r.entries_checked) == (False, 2**31 - 1, 10)
    assert r.message.startswith(f"cycle {2**31 - 1}: banks")
    assert cycle_budget[0] < 3_000


@pytest.mark.parametrize(
    ("time", "message"),
    [
        (10**12, "time=1000000000000 is outside the Java int range"),
        (-5, "time -5 is negative"),
    ],
)
def test_entry_times_beyond_java_int_are_refused(tmp_path, time, message):
    """Times Java's TraceEntry cannot read (past 2**31 - 1) are a TraceFormatError."""
    n = len(read_trace(TRACE).entries)
    with pytest.raises(TraceFormatError, match=message):
        read_trace(_write(tmp_path, _with_time(_xml(), n - 1, time)))


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('hp="4"', f'hp="{10**30}"', "unit type '.*': attribute hp=.*outside"),
        ('unitID="', f'unitID="{"9" * 30}', "unitID=.*outside the Java long"),
        ('hitpoints="', 'hitpoints="4294967296', "hitpoints=.*outside"),
    ],
)
def test_trace_numbers_beyond_java_fields_are_refused(tmp_path, old, new, message):
    """Unit-type fields, order unit ids and unit attributes must fit their Java fields."""
    text = _xml()
    assert old in text
    with pytest.raises(TraceFormatError, match=message):
        read_trace(_write(tmp_path, text.replace(old, new, 1)))
