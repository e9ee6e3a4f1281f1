r"""Record (or resume) SmolLM2-135M's answers for the ten Karel tasks, as corpus data.

Writes ``<Task>.jsonl`` files (the hand corpus's layout and format) into ``--out``,
a batch at a time, round-robin over every task and variant so that an interrupted
run leaves all of them about equally far; running it again appends the missing
answers. Batch k of a (task, variant) samples with seed ``seed + 1000·pair + k``,
so a resumed run draws fresh samples and a full run gives the same answers however
often it was interrupted (on the same torch build and thread count)::

    nice -n 10 python -m innatecoder.agents.foundation.corpus.smollm2.record \
        --n 100 --less 30 --threads 1
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from innatecoder.agents.foundation.local import LocalBackend
from innatecoder.agents.foundation.prompts import TASKS, build_prompt
from innatecoder.agents.foundation.recording import RecordingWriter, read_recording

#: Decoding settings of the bundled recording (README.md repeats them).
SETTINGS = {
    "temperature": 1.0,
    "top_p": 0.95,
    "repetition_penalty": 1.15,
    "max_new_tokens": 160,
    "close_after": 64,
    "close_slope": 0.5,
    "max_depth": 4,
    "max_sequence": 6,
}
SEED = 12


def _done(path: Path, task: str, variant: str) -> tuple[int, int]:
    """Answers and calls already recorded for ``task``/``variant`` in ``path``."""
    if not path.exists():
        return 0, 0
    records = read_recording(path).select(task=task, variant=variant)
    return len(records), len({r.call for r in records})


def main(argv: list[str] | None = None) -> int:
    """Record until every task has ``--n`` "more" and ``--less`` "less" answers."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--model", default="smollm2")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent)
    parser.add_argument("--n", type=int, default=100, help='"more" answers per task')
    parser.add_argument("--less", type=int, default=30, help='"less" answers per task')
    parser.add_argument("--batch-size", type=int, default=8)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--tasks", nargs="*", default=list(TASKS))
    parser.add_argument(
        "--minutes", type=float, default=None, help="start no batch after this long"
    )
    args = parser.parse_args(argv)
    backend = LocalBackend(
        args.model,
        batch_size=args.batch_size,
        threads=args.threads,
        seed=SEED,
        progress=False,
        **SETTINGS,  # type: ignore[arg-type]
    )
    pairs = [(t, v) for v in ("more", "less") for t in args.tasks]
    wanted = {"more": args.n, "less": args.less}
    backend.prefix_cache_size = len(pairs)
    writers = {t: RecordingWriter(args.out / f"{t}.jsonl") for t in args.tasks}
    start = time.monotonic()
    print(f"loading {backend.path} ...", flush=True)
    backend.load()
    print(f"loaded in {time.monotonic() - start:.0f} s", flush=True)
    deadline = None if args.minutes is None else start + 60 * args.minutes
    while True:
        progressed = False
        for task, variant in pairs:
            if deadline is not None and time.monotonic() > deadline:
                break
            have, calls = _done(args.out / f"{task}.jsonl", task, variant)
            if have >= wanted[variant]:
                continue
            backend.seed = SEED + 1000 * (TASKS.index(task) * 2 + (variant == "less"))
            backend.requests = calls
            backend.recorder = writers[task]
            count = min(args.batch_size, wanted[variant] - have)
            t0 = time.monotonic()
            backend.generate(
                build_prompt(task, variant), count, task=task, variant=variant
            )
            print(
                f"{task}/{variant}: {have + count} answers "
                f"({time.monotonic() - t0:.0f} s for {count}; "
                f"{backend.tokens_per_second():.1f} tok/s overall)",
                flush=True,
            )
            progressed = True
        if not progressed or (deadline is not None and time.monotonic() > deadline):
            break
    print(f"done in {time.monotonic() - start:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
